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
  src/budget_region.cpp
  src/orienteering.cpp
  src/voxel_map.cpp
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

# Optional: the orienteering MIP on COIN-OR CBC (Debian coinor-libcbc-dev),
# for the ground only: never cross-compiled, not installed with the runtime.
option(EXCOV_CBC "Build the CBC MIP orienteering solver when pkg-config finds cbc" ON)
find_package(PkgConfig QUIET)
if(EXCOV_CBC AND PKG_CONFIG_FOUND AND NOT CMAKE_CROSSCOMPILING)
  pkg_check_modules(CBC QUIET cbc)
endif()
if(EXCOV_CBC AND CBC_FOUND)  # CBC_FOUND is cached: EXCOV_CBC=OFF must win
  add_library(excov_cbc STATIC cbc/src/cbc_orienteering.cpp)
  add_library(excov::cbc ALIAS excov_cbc)
  target_include_directories(excov_cbc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cbc/include)
  target_include_directories(excov_cbc SYSTEM PRIVATE ${CBC_INCLUDE_DIRS})  # its headers are not -Wextra clean
  target_compile_options(excov_cbc PRIVATE ${CBC_CFLAGS_OTHER})
  target_link_libraries(excov_cbc PUBLIC excov::runtime PRIVATE ${CBC_LINK_LIBRARIES})
  message(STATUS "excov: CBC ${CBC_VERSION} found: the MIP orienteering solver is built (excov::cbc)")
else()
  message(STATUS "excov: CBC not found (coinor-libcbc-dev): the MIP orienteering solver is skipped")
endif()
