cmake_minimum_required(VERSION 3.18)
project(excov VERSION 0.1.0 LANGUAGES CXX)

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
option(EXCOV_SANITIZE "Build formats tests with ASan+UBSan too" ON)

add_compile_options(-Wall -Wextra)

# formats/: header-only, standard library only.
add_library(excov_format INTERFACE)
add_library(excov::format ALIAS excov_format)
target_include_directories(excov_format INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/formats/include)

add_subdirectory(runtime)

if(EXCOV_TOOLS)
  add_subdirectory(tools)
endif()
if(EXCOV_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
