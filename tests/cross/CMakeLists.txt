add_executable(runtime_golden runtime_golden.cpp)
target_link_libraries(runtime_golden PRIVATE excov::runtime)

# When cross-compiling: the format and runtime gtest suites too, against a
# GoogleTest built from Debian's source package (googletest, a dependency of
# libgtest-dev; the installed libgtest is for the host). They read the tiny
# tables that excov-gen wrote on the host (EXCOV_PREBUILT_TABLES, see
# tests/support/tiny_table.hpp); run_aarch64.sh runs them under qemu.
if(EXCOV_CROSS_CHECK AND CMAKE_CROSSCOMPILING)
  set(EXCOV_GTEST_SOURCE /usr/src/googletest CACHE PATH "GoogleTest sources to build for the target")
  if(NOT EXISTS ${EXCOV_GTEST_SOURCE}/CMakeLists.txt)
    message(FATAL_ERROR "cross tests need GoogleTest's sources at ${EXCOV_GTEST_SOURCE} (apt: googletest)")
  endif()
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  add_subdirectory(${EXCOV_GTEST_SOURCE} ${CMAKE_CURRENT_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
  set(tests_dir ${PROJECT_SOURCE_DIR}/tests)
  foreach(t IN ITEMS format/test_crc32c format/test_corruption runtime/test_queries runtime/test_concurrency runtime/test_lattice
               runtime/test_orienteering runtime/test_coverage_path runtime/test_nbv_planner runtime/test_gain_cache runtime/test_gain_bound)
    get_filename_component(name ${t} NAME)
    add_executable(${name} ${tests_dir}/${t}.cpp)
    target_link_libraries(${name} PRIVATE excov::runtime gtest_main)
    target_include_directories(${name} PRIVATE ${tests_dir})
    target_compile_definitions(${name} PRIVATE EXCOV_PREBUILT_TABLES EXCOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
endif()
