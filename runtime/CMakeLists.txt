# The on-board library: standard library only (plus formats/, header-only).
add_library(excov_query_core OBJECT src/query_core.cpp)
target_link_libraries(excov_query_core PUBLIC excov::format)
target_include_directories(excov_query_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  # No SSE/x87 registers in the query cores: "integer only" is enforced by the compiler.
  target_compile_options(excov_query_core PRIVATE -mgeneral-regs-only)
endif()
set_target_properties(excov_query_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(excov_runtime STATIC
  src/mapped_file.cpp
  src/tables.cpp
  src/lattice.cpp
  src/voxel_map.cpp
  src/orienteering.cpp
  $<TARGET_OBJECTS:excov_query_core>)
add_library(excov::runtime ALIAS excov_runtime)
target_include_directories(excov_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(excov_runtime PUBLIC excov::format)
set_target_properties(excov_runtime PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME runtime OUTPUT_NAME excov_runtime)
# The same orienteering route on every platform: no fused multiply-add
# (GCC contracts a*b+c in C++ by default, and aarch64 has fmadd).
set_source_files_properties(src/orienteering.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# Optional: queries on an octomap::OcTree (Debian liboctomap-dev).
find_package(octomap QUIET)
if(octomap_FOUND)
  add_library(excov_octomap INTERFACE)
  add_library(excov::octomap ALIAS excov_octomap)
  target_include_directories(excov_octomap INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/octomap/include ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(excov_octomap INTERFACE excov::runtime ${OCTOMAP_LIBRARIES})
  message(STATUS "excov: OctoMap adapter enabled")
endif()
