# The on-board queries and maps: tables, I(s) and C(s|S), VoxelMap and the
# map concept. Standard library only (plus formats/, header-only).
add_library(excov_query_core OBJECT src/query_core.cpp)
target_link_libraries(excov_query_core PUBLIC excov::format)
target_include_directories(excov_query_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # No SSE/x87 registers in the query cores: "integer only" is enforced by
  # the compiler (GCC's; clang's flag refuses the standard headers' long
  # double, and the fuzz build's clang needs none of it).
  target_compile_options(excov_query_core PRIVATE -mgeneral-regs-only)
endif()
set_target_properties(excov_query_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The runtime's sources: this list is their one owner (the sanitizer
# variants below and the fuzz build use these targets).
set(EXCOV_RUNTIME_SOURCES src/depth_integrator.cpp src/mapped_file.cpp src/tables.cpp src/voxel_map.cpp)
add_library(excov_runtime STATIC ${EXCOV_RUNTIME_SOURCES} $<TARGET_OBJECTS:excov_query_core>)
add_library(excov::runtime ALIAS excov_runtime)
target_include_directories(excov_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(excov_runtime PUBLIC excov::format)
set_target_properties(excov_runtime PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME runtime OUTPUT_NAME excov_runtime)

# The same under sanitizers, for tests/ (EXCOV_SANITIZE): one library per set
# of flags, from the same list.
foreach(variant IN LISTS EXCOV_SANITIZER_VARIANTS)
  add_library(excov_runtime_${variant} STATIC ${EXCOV_RUNTIME_SOURCES} src/query_core.cpp)
  target_include_directories(excov_runtime_${variant} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(excov_runtime_${variant} PUBLIC excov::format excov_sanitize_${variant})
endforeach()

# Optional: queries on an octomap::OcTree (Debian liboctomap-dev).
find_package(octomap QUIET)
if(octomap_FOUND)
  add_library(excov_octomap INTERFACE)
  add_library(excov::octomap ALIAS excov_octomap)
  target_include_directories(excov_octomap INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/octomap/include ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(excov_octomap INTERFACE excov::runtime ${OCTOMAP_LIBRARIES})
  message(STATUS "excov: OctoMap adapter enabled")
endif()
