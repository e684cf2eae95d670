#!/usr/bin/env bash
# The runtime-only build, as a flight computer builds it first: configure
# this source tree with -DEXCOV_TOOLS=OFF (no CGAL, OpenCV, Boost, yaml-cpp,
# CLI11), build it and run its ctest suite: the runtime and format tests, the
# table-reading ones on tiny tables this machine's excov-gen writes.
#   runtime_only_test.sh SRC GEN CXX [GENERATOR]
set -eu
SRC=$1 GEN=$2 CXX=$3 GENERATOR=${4:-}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
G=()
[ -n "$GENERATOR" ] && G=(-G "$GENERATOR")
args=(-S "$SRC" "${G[@]}" -DCMAKE_CXX_COMPILER="$CXX" -DCMAKE_BUILD_TYPE=Release -DEXCOV_TOOLS=OFF)
# Without tables: still configures, and says which tests it leaves out.
cmake "${args[@]}" -B "$T/bare" > "$T/bare.log" 2>&1 || { cat "$T/bare.log"; echo "FAIL: runtime-only configure"; exit 1; }
grep -q 'excov: EXCOV_TOOLS=OFF' "$T/bare.log" || { cat "$T/bare.log"; echo "FAIL: no message about the tests left out"; exit 1; }
bash "$SRC/tests/tools/tiny_tables.sh" "$SRC" "$GEN" "$T/tables"
cmake "${args[@]}" -B "$T/build" -DEXCOV_TEST_TABLES="$T/tables" > "$T/configure.log" 2>&1 ||
  { cat "$T/configure.log"; echo "FAIL: runtime-only configure with tables"; exit 1; }
[ ! -e "$T/build/tools" ] || { echo "FAIL: the runtime-only build configured tools/"; exit 1; }
cmake --build "$T/build" -j 2 > "$T/build.log" 2>&1 || { tail -40 "$T/build.log"; echo "FAIL: runtime-only build"; exit 1; }
(cd "$T/build" && ctest --output-on-failure -j 2 --timeout 300 > "$T/ctest.log" 2>&1) || { tail -60 "$T/ctest.log"; exit 1; }
# The table-reading suites must have run, not just the table-free ones.
for s in Crc32c Corruption Queries Concurrency Lattice; do
  grep -Eq "Test +#[0-9]+: $s\.[A-Za-z0-9_]+ .*Passed" "$T/ctest.log" ||
    { tail -60 "$T/ctest.log"; echo "FAIL: no $s tests ran in the runtime-only build"; exit 1; }
done
tail -3 "$T/ctest.log"
echo "ok: runtime-only build configured, built and passed its tests"
