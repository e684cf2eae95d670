# The planner: the lattice and its searches, goal selection, the coverage
# path and orienteering, the caches and the planners. Standard library only,
# on top of the runtime (never the other way).
set(EXCOV_PLANNER_SOURCES src/lattice.cpp src/state_index.cpp src/edge_cache.cpp src/gain_cache.cpp src/planner_registry.cpp src/budget_region.cpp src/orienteering.cpp
  src/tour.cpp src/onboard_explorer.cpp)
add_library(excov_planner STATIC ${EXCOV_PLANNER_SOURCES})
add_library(excov::planner ALIAS excov_planner)
target_include_directories(excov_planner PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(excov_planner PUBLIC excov::runtime)
set_target_properties(excov_planner PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME planner OUTPUT_NAME excov_planner)
# The same orienteering route on every platform: no fused multiply-add
# (GCC contracts a*b+c in C++ by default, and aarch64 has fmadd).
set_source_files_properties(src/orienteering.cpp src/tour.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

foreach(variant IN LISTS EXCOV_SANITIZER_VARIANTS)
  add_library(excov_planner_${variant} STATIC ${EXCOV_PLANNER_SOURCES})
  target_include_directories(excov_planner_${variant} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(excov_planner_${variant} PUBLIC excov_runtime_${variant})
endforeach()

# Optional: the orienteering MIP on COIN-OR CBC (Debian coinor-libcbc-dev),
# for the ground only: never cross-compiled, not installed with the planner.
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
  target_link_libraries(excov_cbc PUBLIC excov::planner PRIVATE ${CBC_LINK_LIBRARIES})
  message(STATUS "excov: CBC ${CBC_VERSION} found: the MIP orienteering solver is built (excov::cbc)")
else()
  message(STATUS "excov: CBC not found (coinor-libcbc-dev): the MIP orienteering solver is skipped")
endif()
