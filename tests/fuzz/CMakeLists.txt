# libFuzzer targets on the libraries' own targets: tests/fuzz/run_fuzz.sh
# configures a clang build of this tree with -DEXCOV_FUZZ=ON and the
# sanitizer flags for every file (ASan + UBSan, -fsanitize=fuzzer-no-link),
# and builds only these three.
add_executable(fuzz_table fuzz_table.cpp)
target_link_libraries(fuzz_table PRIVATE excov::runtime)
add_executable(fuzz_config fuzz_config.cpp)
target_link_libraries(fuzz_config PRIVATE excov_gen_config)
add_executable(fuzz_world fuzz_world.cpp)
target_link_libraries(fuzz_world PRIVATE excov_world_io)
foreach(t fuzz_table fuzz_config fuzz_world)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()
