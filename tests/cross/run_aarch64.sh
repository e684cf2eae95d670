#!/usr/bin/env bash
# The runtime-only build on aarch64, as a flight computer builds it: this
# source tree configured with -DEXCOV_TOOLS=OFF (no CGAL, OpenCV, Boost,
# yaml-cpp, CLI11) and cross-compiled (g++-aarch64-linux-gnu); its ctest
# suite, the format and runtime tests on tiny tables generated on this x86-64
# machine, runs under qemu-aarch64 (CMAKE_CROSSCOMPILING_EMULATOR); and the
# golden check compares 96 query answers there with the ones computed here.
#   run_aarch64.sh SRC GEN HOST_GOLDEN_EXE WORK_DIR [HOST_ONLY_LIST]
set -eu
SRC=$1 GEN=$2 HOST=$3 W=$4 HOST_ONLY_LIST=${5:-}
command -v aarch64-linux-gnu-g++ >/dev/null && command -v qemu-aarch64 >/dev/null ||
  { echo "SKIP: g++-aarch64-linux-gnu or qemu-user not installed"; exit 77; }
# The bare configure must start afresh (a cached EXCOV_TEST_TABLES would
# hide what it checks); the build folder is reused, every option set below.
rm -rf "$W/bare"
mkdir -p "$W"
args=(-S "$SRC" -DCMAKE_TOOLCHAIN_FILE="$SRC/cmake/aarch64-linux-gnu.cmake" -DCMAKE_BUILD_TYPE=Release
      -DEXCOV_TOOLS=OFF -DEXCOV_TESTS=ON "-DCMAKE_CROSSCOMPILING_EMULATOR=qemu-aarch64;-L;/usr/aarch64-linux-gnu")
# Without tables it still configures, and says which tests it leaves out.
cmake "${args[@]}" -B "$W/bare" > "$W/bare.log" 2>&1 || { cat "$W/bare.log"; echo "FAIL: runtime-only configure"; exit 1; }
grep -q 'excov: EXCOV_TOOLS=OFF' "$W/bare.log" || { cat "$W/bare.log"; echo "FAIL: no message about the tests left out"; exit 1; }
bash "$SRC/tests/tools/tiny_tables.sh" "$SRC" "$GEN" "$W"
"$HOST" "$W/tiny.excov" "$W/golden.txt" --write
cmake "${args[@]}" -B "$W/build" -DEXCOV_TEST_TABLES="$W" > "$W/configure.log" 2>&1 ||
  { cat "$W/configure.log"; echo "FAIL: runtime-only configure with tables"; exit 1; }
[ ! -e "$W/build/tools" ] || { echo "FAIL: the runtime-only build configured tools/"; exit 1; }
cmake --build "$W/build" -j 2 > "$W/build.log" 2>&1 || { tail -40 "$W/build.log"; echo "FAIL: runtime-only build"; exit 1; }
# ELF e_machine (bytes 18-19) must be EM_AARCH64 = 0xb7.
[ "$(od -An -tx1 -j 18 -N 2 "$W/build/tests/cross/runtime_golden" | tr -d ' ')" = "b700" ] ||
  { echo "FAIL: runtime_golden is not an aarch64 binary"; exit 1; }
qemu-aarch64 -L /usr/aarch64-linux-gnu "$W/build/tests/cross/runtime_golden" "$W/tiny.excov" "$W/golden.txt"
# Every case runs under qemu but the large random sweeps (HOST_ONLY, a
# CMake list: EXCOV_LARGE_SWEEPS in tests/CMakeLists.txt), which the host's
# suite runs in full; their suites' other cases run here.
IFS=';' read -r -a HOST_ONLY <<< "$HOST_ONLY_LIST"
echo "host only (not under qemu): ${HOST_ONLY[*]:-none}"
exclude='^$'
[ ${#HOST_ONLY[@]} -eq 0 ] || exclude=$(IFS='|'; echo "^(${HOST_ONLY[*]})\$")
(cd "$W/build" && ctest --output-on-failure -j 2 --timeout 300 -E "$exclude" > "$W/ctest.log" 2>&1) || { tail -60 "$W/ctest.log"; exit 1; }
# The table-reading suites must have run, not just the table-free ones, and
# under the emulator.
for s in Crc32c Corruption Queries Concurrency Lattice GoalSelection Orienteering CoveragePath NbvPlanner GainCache EdgeCache StateIndex GainBound Registry/Planners DepthIntegrator OnboardExplorerInABox SealedUnknown GainLabels; do
  grep -Eq "Test +#[0-9]+: $s\.[A-Za-z0-9_/]+ .*Passed" "$W/ctest.log" ||
    { tail -60 "$W/ctest.log"; echo "FAIL: no $s tests ran in the aarch64 runtime-only build"; exit 1; }
done
grep -q 'qemu-aarch64' "$W/build/tests/test_queries[1]_tests.cmake" ||
  { echo "FAIL: the tests are not run through qemu-aarch64"; exit 1; }
for t in "${HOST_ONLY[@]+"${HOST_ONLY[@]}"}"; do
  ! grep -Eq "Test +#[0-9]+: $t " "$W/ctest.log" || { echo "FAIL: $t ran under qemu"; exit 1; }
done
tail -3 "$W/ctest.log"
echo "ok: the runtime-only build cross-compiled for aarch64, configured, built and passed its tests under qemu"
