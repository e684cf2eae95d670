cmake_minimum_required(VERSION 3.18)
project(excov VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

option(EXCOV_TOOLS "Build excov-gen and excov-dump (needs CGAL, OpenCV, Boost, yaml-cpp, CLI11)" ON)
option(EXCOV_TESTS "Build the tests" ON)
option(EXCOV_SANITIZE "Build the format and runtime tests under ASan+UBSan (and the runtime's under TSan) too" ON)
# The generator (CGAL) and simulator instrumented as well: about 40 % of a
# cold build's compile time and 6 minutes of tests, so off in ./scripts/test,
# where the fuzzers still run their untrusted-input code (config parser,
# world loaders) under ASan+UBSan.
option(EXCOV_SANITIZE_TOOLS "Also build the generator and simulator tests under ASan+UBSan (slow)" OFF)
option(EXCOV_CROSS_CHECK "Build the runtime-only golden check (tests/cross), e.g. when cross-compiling" OFF)
# The libFuzzer targets (tests/fuzz), in a clang build that tests/fuzz/run_fuzz.sh configures.
option(EXCOV_FUZZ "Build the libFuzzer targets (clang; the flags come from run_fuzz.sh)" OFF)

add_compile_options(-Wall -Wextra)

# formats/: header-only, standard library only.
include(GNUInstallDirs)

add_library(excov_format INTERFACE)
add_library(excov::format ALIAS excov_format)
target_include_directories(excov_format INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/formats/include>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(excov_format PROPERTIES EXPORT_NAME format)
target_compile_features(excov_format INTERFACE cxx_std_20)  # consumers need C++20 too

# Sanitizer variants of the runtime and planner libraries, for tests/ (asan:
# ASan + UBSan, tsan: TSan), built from each library's own source list.
set(EXCOV_SANITIZER_VARIANTS)
if(EXCOV_TESTS AND EXCOV_SANITIZE)
  set(EXCOV_SANITIZER_VARIANTS asan tsan)
  set(excov_sanitizer_flags address,undefined thread)
  # -g1 (line tables) is all a sanitizer report needs for file:line, and
  # compiles in 2/3 of the time of -g: these builds are the suite's largest.
  foreach(v flags IN ZIP_LISTS EXCOV_SANITIZER_VARIANTS excov_sanitizer_flags)
    add_library(excov_sanitize_${v} INTERFACE)
    target_compile_options(excov_sanitize_${v} INTERFACE -fsanitize=${flags} -fno-omit-frame-pointer -O1 -g1)
    target_link_options(excov_sanitize_${v} INTERFACE -fsanitize=${flags})
  endforeach()
  target_compile_options(excov_sanitize_asan INTERFACE -fno-sanitize-recover=all)
endif()

add_subdirectory(runtime)
add_subdirectory(planner)

# excov/config.hpp: the version and the optional parts of this build.
set(EXCOV_HAVE_CBC OFF)
set(EXCOV_HAVE_OCTOMAP OFF)
if(TARGET excov::cbc)
  set(EXCOV_HAVE_CBC ON)
endif()
if(TARGET excov::octomap)
  set(EXCOV_HAVE_OCTOMAP ON)
endif()
configure_file(cmake/config.hpp.in ${PROJECT_BINARY_DIR}/generated/excov/config.hpp)
target_include_directories(excov_format INTERFACE $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
if(EXCOV_CROSS_CHECK OR EXCOV_TESTS)
  add_subdirectory(tests/cross)
endif()

if(EXCOV_TOOLS)
  add_subdirectory(tools)
endif()
if(EXCOV_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
# Install: the runtime and the planner (libraries, headers, CMake package
# excov::runtime and excov::planner, pkg-config excov and excov-planner)
# and the tools.
include(CMakePackageConfigHelpers)
install(TARGETS excov_format excov_runtime excov_planner EXPORT excovTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY formats/include/ runtime/include/ planner/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/generated/excov/config.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/excov)
install(EXPORT excovTargets NAMESPACE excov:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/excov)
configure_package_config_file(cmake/excovConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/excovConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/excov)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/excovConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/excovConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/excovConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/excov)
# Relocatable: the prefix is found relative to the .pc file itself.
file(RELATIVE_PATH EXCOV_PC_TO_PREFIX "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "${CMAKE_INSTALL_PREFIX}")
configure_file(cmake/excov.pc.in ${CMAKE_CURRENT_BINARY_DIR}/excov.pc @ONLY)
configure_file(cmake/excov-planner.pc.in ${CMAKE_CURRENT_BINARY_DIR}/excov-planner.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/excov.pc ${CMAKE_CURRENT_BINARY_DIR}/excov-planner.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
if(EXCOV_TOOLS)
  install(TARGETS excov-gen excov-dump RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(EXCOV_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The ROS 1 node (ros/, docs/ros.md): built only where roscpp is found,
# and never in a cross build (pkg-config there describes the host's ROS).
option(EXCOV_ROS "Build the ROS 1 node excov_ros when ROS 1 is found" ON)
if(EXCOV_ROS AND NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(ros)
endif()
