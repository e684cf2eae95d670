#!/usr/bin/env bash
# The runtime on aarch64: cross-compile it (g++-aarch64-linux-gnu), run the
# runtime-only golden check under qemu-aarch64 on a table generated on this
# x86-64 machine, and compare with the answers computed here; then run the
# format and runtime gtest suites under qemu on host-generated tables.
#   run_aarch64.sh SRC GEN HOST_GOLDEN_EXE WORK_DIR
set -eu
SRC=$1 GEN=$2 HOST=$3 W=$4
command -v aarch64-linux-gnu-g++ >/dev/null && command -v qemu-aarch64 >/dev/null ||
  { echo "SKIP: g++-aarch64-linux-gnu or qemu-user not installed"; exit 0; }
mkdir -p "$W"
bash "$SRC/tests/tools/tiny_tables.sh" "$SRC" "$GEN" "$W"
"$HOST" "$W/tiny.excov" "$W/golden.txt" --write
cmake -S "$SRC" -B "$W/build" -DCMAKE_TOOLCHAIN_FILE="$SRC/cmake/aarch64-linux-gnu.cmake" -DCMAKE_BUILD_TYPE=Release \
  -DEXCOV_TOOLS=OFF -DEXCOV_TESTS=OFF -DEXCOV_CROSS_CHECK=ON > "$W/configure.log"
cmake --build "$W/build" -j 2 > "$W/build.log" || { tail -30 "$W/build.log"; exit 1; }
# ELF e_machine (bytes 18-19) must be EM_AARCH64 = 0xb7.
[ "$(od -An -tx1 -j 18 -N 2 "$W/build/tests/cross/runtime_golden" | tr -d ' ')" = "b700" ] ||
  { echo "FAIL: runtime_golden is not an aarch64 binary"; exit 1; }
qemu-aarch64 -L /usr/aarch64-linux-gnu "$W/build/tests/cross/runtime_golden" "$W/tiny.excov" "$W/golden.txt"
# Every case runs under qemu but three: large random sweeps of logic the
# other cases of their suites also run here (the queries' literal Alg. 2,
# whole explorations replayed with and without caches, the lazy choice
# against the exhaustive one): 30-76 s each under qemu, 5-10 s on the host,
# where the suite runs them in full.
HOST_ONLY=Queries.CoverageMatchesLiteralAlg2ExactlyAndZBufferClosely:GainCache.PlannerWithTheCacheChoosesExactlyAsWithout
HOST_ONLY=$HOST_ONLY:GainBound.LazySelectionWithItChoosesAsTheExhaustiveOneWithFewerQueries
echo "host only (not under qemu): ${HOST_ONLY//:/, }"
for t in test_crc32c test_corruption test_queries test_concurrency test_lattice test_orienteering test_coverage_path test_nbv_planner test_gain_cache test_gain_bound; do
  echo "== $t on aarch64 (qemu)"
  EXCOV_TEST_TABLES="$W" qemu-aarch64 -L /usr/aarch64-linux-gnu "$W/build/tests/cross/$t" --gtest_brief=1 --gtest_filter="-$HOST_ONLY"
done
