# The runtime-only golden check: no GoogleTest, no generator, so it runs on
# any target (tests/cross/run_aarch64.sh compares its answers under qemu with
# the host's). The cross build's gtest suites are tests/CMakeLists.txt's own
# runtime and format tests, built for the target (-DEXCOV_TOOLS=OFF).
add_executable(runtime_golden runtime_golden.cpp)
target_link_libraries(runtime_golden PRIVATE excov::runtime)
