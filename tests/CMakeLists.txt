if(CMAKE_CROSSCOMPILING)
  # The installed libgtest is for the host: build GoogleTest for the target
  # from Debian's source package (googletest, a dependency of libgtest-dev).
  # ctest runs the tests through CMAKE_CROSSCOMPILING_EMULATOR (qemu-aarch64,
  # tests/cross/run_aarch64.sh), and so does gtest_discover_tests.
  set(EXCOV_GTEST_SOURCE /usr/src/googletest CACHE PATH "GoogleTest sources to build for the target")
  if(NOT EXISTS ${EXCOV_GTEST_SOURCE}/CMakeLists.txt)
    message(FATAL_ERROR "cross-compiled tests need GoogleTest's sources at ${EXCOV_GTEST_SOURCE} (apt: googletest)")
  endif()
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  add_subdirectory(${EXCOV_GTEST_SOURCE} ${CMAKE_CURRENT_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
  if(NOT TARGET GTest::gtest_main)
    add_library(GTest::gtest_main ALIAS gtest_main)
  endif()
  # Under qemu every case costs 5-20 times more: the random sweeps run a
  # quarter of their cases (support/sweep.hpp).
  add_compile_definitions(EXCOV_REDUCED_SWEEPS)
else()
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

set(EXCOV_TEST_INCLUDES ${CMAKE_CURRENT_SOURCE_DIR})

function(excov_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE excov_gen_lib GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${EXCOV_TEST_INCLUDES})
  target_compile_definitions(${name} PRIVATE EXCOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# Tests of the runtime and formats alone: also defined in the runtime-only
# build (-DEXCOV_TOOLS=OFF). One that reads a table builds the tiny table in
# memory with the generator or, without it, reads the tiny tables that
# tests/tools/tiny_tables.sh wrote on a machine with excov-gen
# (EXCOV_PREBUILT_TABLES, tests/support/tiny_table.hpp).
set(EXCOV_TEST_TABLES "" CACHE PATH "Without excov-gen: the folder of tiny tables the table tests read (tests/tools/tiny_tables.sh)")
function(excov_runtime_test name)  # needs no table
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE excov::planner GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${EXCOV_TEST_INCLUDES})
  target_compile_definitions(${name} PRIVATE EXCOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
function(excov_table_test name)  # reads the tiny tables
  if(EXCOV_TOOLS)
    excov_test(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE excov::planner)
  elseif(EXCOV_TEST_TABLES)
    add_executable(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE excov::planner GTest::gtest_main)
    target_include_directories(${name} PRIVATE ${EXCOV_TEST_INCLUDES})
    target_compile_definitions(${name} PRIVATE EXCOV_PREBUILT_TABLES EXCOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "EXCOV_TEST_TABLES=${EXCOV_TEST_TABLES}")
  else()
    set_property(GLOBAL APPEND PROPERTY EXCOV_TABLE_TESTS_LEFT_OUT ${name})
  endif()
endfunction()

excov_runtime_test(test_crc32c format/test_crc32c.cpp)
excov_table_test(test_corruption format/test_corruption.cpp)
excov_table_test(test_queries runtime/test_queries.cpp)
excov_table_test(test_concurrency runtime/test_concurrency.cpp)
excov_runtime_test(test_voxel_map runtime/test_voxel_map.cpp)
excov_runtime_test(test_depth_integrator runtime/test_depth_integrator.cpp)
excov_table_test(test_lattice planner/test_lattice.cpp)
excov_table_test(test_goal_selection planner/test_goal_selection.cpp)
excov_table_test(test_exploration_planner planner/test_exploration_planner.cpp)
excov_table_test(test_planners planner/test_planners.cpp)
excov_runtime_test(test_orienteering planner/test_orienteering.cpp)
excov_runtime_test(test_tour planner/test_tour.cpp)
if(TARGET excov::cbc)
  excov_runtime_test(test_cbc_orienteering planner/test_cbc_orienteering.cpp)
  target_link_libraries(test_cbc_orienteering PRIVATE excov::cbc)
else()
  add_test(NAME test_cbc_orienteering COMMAND bash -c
           "echo 'SKIP: CBC not found (coinor-libcbc-dev): the MIP orienteering solver and its test are not built'; exit 77")
  set_tests_properties(test_cbc_orienteering PROPERTIES SKIP_RETURN_CODE 77)
endif()
excov_table_test(test_coverage_path planner/test_coverage_path.cpp)
excov_table_test(test_nbv_planner planner/test_nbv_planner.cpp)
excov_table_test(test_gain_cache planner/test_gain_cache.cpp)
excov_table_test(test_edge_cache planner/test_edge_cache.cpp)
excov_table_test(test_state_index planner/test_state_index.cpp)
excov_table_test(test_gain_bound planner/test_gain_bound.cpp)
excov_table_test(test_gain_view planner/test_gain_view.cpp)
excov_table_test(test_gain_labels planner/test_gain_labels.cpp)
excov_runtime_test(test_frontier_index planner/test_frontier_index.cpp)
excov_table_test(test_onboard_explorer planner/test_onboard_explorer.cpp)
excov_table_test(test_sealed_unknown planner/test_sealed_unknown.cpp)

# "Integer only": the query cores' object code has no SSE/AVX/x87 instruction.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_test(NAME query_core_is_integer_only
    COMMAND bash -c "objdump -d \"$1\" > /tmp/excov-core-$$.s && test -s /tmp/excov-core-$$.s && ! grep -Eq '%[xy]mm|%st|\\bf(ld|st|add|mul)' /tmp/excov-core-$$.s; rc=$?; rm -f /tmp/excov-core-$$.s; exit $rc"
            _ $<TARGET_OBJECTS:excov_query_core>)
endif()

# Everything below needs the generator (excov_gen_lib, excov-gen): a new
# runtime or format test goes above this line.
if(NOT EXCOV_TOOLS)
  message(STATUS "excov: EXCOV_TOOLS=OFF: only the runtime and format tests are defined (the generator, simulator, "
                 "sanitizer and end-to-end tests need excov-gen)")
  get_property(left_out GLOBAL PROPERTY EXCOV_TABLE_TESTS_LEFT_OUT)
  if(left_out)
    list(JOIN left_out ", " left_out)
    message(STATUS "excov: not defined without tables: ${left_out} (-DEXCOV_TEST_TABLES=DIR, DIR from tests/tools/tiny_tables.sh)")
  endif()
  return()
endif()

excov_test(test_config gen/test_config.cpp)
excov_test(test_bruteforce gen/test_bruteforce.cpp)
excov_test(test_roundtrip gen/test_roundtrip.cpp)

# The runtime and planner under sanitizers: the test binaries link their
# instrumented variants (excov_planner_asan, ..._tsan: runtime/ and
# planner/ build them from their own source lists) and are instrumented
# themselves (the generator that builds the test tables is not; it runs
# before any thread starts).
# Large random sweeps, run in full by the normal suite: under a sanitizer or
# qemu they would take 30-76 s each to re-run code paths the other cases of
# their suites also run there (the queries' literal Alg. 2, whole explorations
# replayed with and without caches, the lazy goal choice against the
# exhaustive one).
set(EXCOV_LARGE_SWEEPS Queries.CoverageMatchesLiteralAlg2ExactlyAndZBufferClosely
    GainBound.LazySelectionWithItChoosesAsTheExhaustiveOneWithFewerQueries)
list(JOIN EXCOV_LARGE_SWEEPS ":" EXCOV_LARGE_SWEEPS_FILTER)
function(excov_sanitized_test name variant)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE excov_planner_${variant} excov_gen_lib GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${EXCOV_TEST_INCLUDES})
  target_compile_definitions(${name} PRIVATE EXCOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_definitions(${name} PRIVATE EXCOV_REDUCED_SWEEPS)  # a quarter of each random sweep (support/sweep.hpp)
  add_test(NAME ${name} COMMAND ${name} --gtest_filter=-${EXCOV_LARGE_SWEEPS_FILTER})
endfunction()
if(EXCOV_SANITIZE_TOOLS)
  # The generator itself under ASan + UBSan (excov_gen_lib_asan, see tools/).
  add_executable(test_generator_asan gen/test_config.cpp gen/test_bruteforce.cpp gen/test_roundtrip.cpp)
  target_link_libraries(test_generator_asan PRIVATE excov_gen_lib_asan GTest::gtest_main)
  target_include_directories(test_generator_asan PRIVATE ${EXCOV_TEST_INCLUDES})
  target_compile_definitions(test_generator_asan PRIVATE EXCOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME test_generator_asan COMMAND test_generator_asan)
  set_tests_properties(test_generator_asan PROPERTIES TIMEOUT 900)
endif()
if(EXCOV_SANITIZE)
  # The runtime (queries, lattice, planner) under ASan + UBSan, and under TSan.
  excov_sanitized_test(test_runtime_asan asan
                       runtime/test_queries.cpp runtime/test_concurrency.cpp planner/test_lattice.cpp planner/test_goal_selection.cpp
                       planner/test_exploration_planner.cpp planner/test_planners.cpp planner/test_orienteering.cpp planner/test_coverage_path.cpp
                       planner/test_nbv_planner.cpp planner/test_gain_cache.cpp planner/test_edge_cache.cpp planner/test_state_index.cpp
                       planner/test_gain_bound.cpp planner/test_gain_view.cpp planner/test_frontier_index.cpp runtime/test_voxel_map.cpp
                       planner/test_tour.cpp runtime/test_depth_integrator.cpp planner/test_onboard_explorer.cpp
                       planner/test_sealed_unknown.cpp planner/test_gain_labels.cpp)
  excov_sanitized_test(test_concurrency_tsan tsan runtime/test_concurrency.cpp)
endif()

# The verifier under ASan + UBSan: formats/ is header-only, so sanitising the
# test's own translation units covers every line of it.
if(EXCOV_SANITIZE)
  add_executable(test_corruption_asan format/test_corruption.cpp format/test_crc32c.cpp)
  target_link_libraries(test_corruption_asan PRIVATE excov_gen_lib GTest::gtest_main)
  target_include_directories(test_corruption_asan PRIVATE ${EXCOV_TEST_INCLUDES})
  target_compile_options(test_corruption_asan PRIVATE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
                         -O1 -g1)
  target_link_options(test_corruption_asan PRIVATE -fsanitize=address,undefined)
  target_compile_definitions(test_corruption_asan PRIVATE EXCOV_REDUCED_SWEEPS)
  add_test(NAME corruption_under_asan_ubsan COMMAND test_corruption_asan)
endif()

# The command-line tools, end to end.
# bench_orienteering end to end (tools/bench_orienteering_test.sh): JSON
# figures worked out by hand, each class of error with its exit code, the
# time limit on a large instance, and the Tsiligirides sets when
# ../shared/data is there.
add_test(NAME bench_orienteering_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/bench_orienteering_test.sh $<TARGET_FILE:bench_orienteering>
          ${PROJECT_SOURCE_DIR}/../shared/data/orienteering)

add_test(NAME cli_end_to_end
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/cli_test.sh $<TARGET_FILE:excov-gen> $<TARGET_FILE:excov-dump>
          ${PROJECT_SOURCE_DIR} $<TARGET_FILE:excov-sim> $<TARGET_FILE:bench_onboard>)

# The runtime and the planner alone: their headers and two static
# libraries, no heavy dependency; the queries without the planner too.
add_test(NAME runtime_links_only_std
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/embed_test.sh ${CMAKE_CXX_COMPILER} $<TARGET_FILE:excov_runtime>
          $<TARGET_FILE:excov_planner> ${PROJECT_SOURCE_DIR} $<TARGET_FILE:excov-gen> $<TARGET_FILE:excov-dump>)

if(TARGET excov::octomap)
  excov_test(test_octomap runtime/test_octomap.cpp)
  target_link_libraries(test_octomap PRIVATE excov::octomap)
endif()

# cmake --install and a consumer built against the installed package.
add_test(NAME install_and_consume
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          $<TARGET_FILE:excov-gen>)


# libFuzzer (clang, ASan + UBSan): verify() + accessors + queries, and the
# config parser, for a bounded time (EXCOV_FUZZ_SECONDS, default 30: a
# smoke run inside the suite's 30 minutes; a campaign sets it to hours).
set(EXCOV_FUZZ_SECONDS 30 CACHE STRING "Seconds the fuzz test runs the table target (the config target half that)")
add_test(NAME fuzz_table_and_config
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE:excov-gen> ${EXCOV_FUZZ_SECONDS}
          ${PROJECT_BINARY_DIR}/fuzz)
set_tests_properties(fuzz_table_and_config PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)

# The runtime-only build (-DEXCOV_TOOLS=OFF), as a flight computer builds it
# first: cross-compiled for aarch64, its ctest suite (the runtime and format
# tests, on tiny tables this excov-gen writes) run under qemu, and the golden
# answers compared with this machine's.
add_test(NAME runtime_on_aarch64_under_qemu
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cross/run_aarch64.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE:excov-gen>
          $<TARGET_FILE:runtime_golden> ${PROJECT_BINARY_DIR}/aarch64 "${EXCOV_LARGE_SWEEPS}")
set_tests_properties(runtime_on_aarch64_under_qemu PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)

excov_test(test_tool_common tools/test_tool_common.cpp)
excov_test(test_worlds sim/test_worlds.cpp)
target_link_libraries(test_worlds PRIVATE excov_sim_lib)
excov_test(test_sensor sim/test_sensor.cpp)
target_link_libraries(test_sensor PRIVATE excov_sim_lib)
excov_test(test_metric sim/test_metric.cpp)
target_link_libraries(test_metric PRIVATE excov_sim_lib)
excov_test(test_results_table sim/test_results_table.cpp)
target_link_libraries(test_results_table PRIVATE excov_sim_lib)
# The simulator tests that fly the reference config map one table file,
# written once by excov-gen (support/built_tables.hpp, reference_tables()),
# instead of each test process spending ~10 s building it.
set(EXCOV_REFERENCE_TABLE ${CMAKE_CURRENT_BINARY_DIR}/reference.excov)
add_test(NAME reference_table
  COMMAND excov-gen --config ${PROJECT_SOURCE_DIR}/data/configs/reference.yaml --out ${EXCOV_REFERENCE_TABLE} --quiet)
set_tests_properties(reference_table PROPERTIES FIXTURES_SETUP reference_table)
function(excov_sim_test name)  # sources... [COST seconds] (see "Scheduling" below)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "COST" "")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE excov_sim_lib GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${EXCOV_TEST_INCLUDES})
  target_compile_definitions(${name} PRIVATE EXCOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(cost "")
  if(arg_COST)
    set(cost COST ${arg_COST})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES FIXTURES_REQUIRED reference_table ENVIRONMENT "EXCOV_REFERENCE_TABLE=${EXCOV_REFERENCE_TABLE}" ${cost})
endfunction()
excov_sim_test(test_bound sim/test_bound.cpp)
excov_sim_test(test_agreement sim/test_agreement.cpp)
excov_sim_test(test_visibility sim/test_visibility.cpp)
excov_sim_test(test_explore sim/test_explore.cpp COST 60)
excov_sim_test(test_planners_in_sim sim/test_planners_in_sim.cpp COST 150)
excov_sim_test(test_oracle sim/test_oracle.cpp COST 60)
excov_sim_test(test_onboard sim/test_onboard.cpp COST 60)

# The HTML report in headless Chromium (tools/html_report_test.sh): the page
# draws its 3D view offline with no error and its table equals results.csv.
# Skipped without chromium or the vendored three.js (EXCOV_THREE_DIR, tools/).
add_executable(html_report_fixture sim/html_report_fixture.cpp)
target_link_libraries(html_report_fixture PRIVATE excov_sim_lib)
target_include_directories(html_report_fixture PRIVATE ${EXCOV_TEST_INCLUDES})
target_compile_definitions(html_report_fixture PRIVATE EXCOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME html_report_browser
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/html_report_test.sh $<TARGET_FILE:html_report_fixture> ${EXCOV_THREE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/html_report)
set_tests_properties(html_report_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# The experiment in small (tools/table_test.sh): `excov-sim table` on the two
# rooms, two runs of each planner in two processes, resumed, and its report
# in the browser. It is the whole-exploration test of the planners.
add_test(NAME experiment_table
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/table_test.sh $<TARGET_FILE:excov-sim> ${EXCOV_REFERENCE_TABLE}
          ${CMAKE_CURRENT_BINARY_DIR}/experiment_table ${CMAKE_CURRENT_SOURCE_DIR}/tools/html_report_test.sh
          $<TARGET_FILE:html_report_fixture> ${EXCOV_THREE_DIR})
set_tests_properties(experiment_table PROPERTIES FIXTURES_REQUIRED reference_table TIMEOUT 1500 PROCESSORS 2)

# The simulator's tests under ASan + UBSan (the simulator and the generator
# instrumented; excov_sim_lib_asan in tools/).
if(EXCOV_SANITIZE_TOOLS)
  add_executable(test_sim_asan sim/test_worlds.cpp sim/test_sensor.cpp sim/test_metric.cpp sim/test_bound.cpp)
  target_link_libraries(test_sim_asan PRIVATE excov_sim_lib_asan GTest::gtest_main)
  target_include_directories(test_sim_asan PRIVATE ${EXCOV_TEST_INCLUDES})
  target_compile_definitions(test_sim_asan PRIVATE EXCOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(test_sim_asan PRIVATE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  # Less the one-thread recomputation of the whole bound (1.7 min under ASan;
  # the same code runs instrumented in the suite's two-thread set-up).
  add_test(NAME test_sim_asan COMMAND test_sim_asan --gtest_filter=-ObservableBoundTest.IsTheUnionOfWhatReachableStatesSee)
  set_tests_properties(test_sim_asan PROPERTIES TIMEOUT 900 FIXTURES_REQUIRED reference_table
                       ENVIRONMENT "EXCOV_REFERENCE_TABLE=${EXCOV_REFERENCE_TABLE}")
endif()

# Scheduling. `ctest -j` starts the tests by descending COST, and a clean
# clone (CI) has no timing history yet (Testing/Temporary/CTestCostData.txt):
# without these, the longest tests are among the last to start and finish
# alone on one core. Seconds measured on 2 shared cores (2026-12-17).
set_tests_properties(runtime_on_aarch64_under_qemu PROPERTIES COST 460)
set_tests_properties(fuzz_table_and_config PROPERTIES COST 300)
set_tests_properties(experiment_table PROPERTIES COST 250)
if(EXCOV_SANITIZE)
  set_tests_properties(test_runtime_asan PROPERTIES COST 250)
  set_tests_properties(corruption_under_asan_ubsan PROPERTIES COST 30)
endif()
