#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/CMakeLists.txt, on the libraries'
# own CMake targets) in a clang build of this tree with ASan + UBSan, and
# runs each for a bounded time on a seed corpus of small generated tables /
# shipped configs / world files.
#   run_fuzz.sh SRC GEN SECONDS [OUT_DIR]
# Prints executions and exits non-zero on any crash (the crashing input is
# kept in OUT_DIR: turn it into a regression test).
set -eu
SRC=$1 GEN=$2 SECS=$3 OUT=${4:-$(mktemp -d)}
CXX=${CLANGXX:-clang++}
command -v "$CXX" >/dev/null || { echo "SKIP: $CXX not installed"; exit 77; }
mkdir -p "$OUT/corpus-table" "$OUT/corpus-config" "$OUT/corpus-world" "$OUT/crashes"
# World seeds: one small file per format, the first byte picking the loader,
# the second the transform (up axis, unit, a rotation).
printf '\000\000FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n0 0 0\n1 2 3\n' > "$OUT/corpus-world/a"
printf '\001\007ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' > "$OUT/corpus-world/b"
printf '\002\201solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n' > "$OUT/corpus-world/c"
printf '\003\023v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n' > "$OUT/corpus-world/d"
# Line tables only: enough for file:line in a crash report, and a faster compile.
FLAGS="-O1 -gline-tables-only -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all"
cmake -S "$SRC" -B "$OUT/build" -DCMAKE_CXX_COMPILER="$CXX" -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="$FLAGS" \
  -DEXCOV_FUZZ=ON -DEXCOV_TESTS=OFF -DEXCOV_CBC=OFF > "$OUT/configure.log" 2>&1 || { tail -30 "$OUT/configure.log"; echo "FAIL: fuzz configure"; exit 1; }
cmake --build "$OUT/build" -j 2 --target fuzz_table fuzz_config fuzz_world > "$OUT/build.log" 2>&1 ||
  { tail -40 "$OUT/build.log"; echo "FAIL: fuzz build"; exit 1; }
for t in table config world; do cp "$OUT/build/tests/fuzz/fuzz_$t" "$OUT/fuzz_$t"; done
# Seeds: two micro tables (few voxels, so mutations hit every section).
for v in 1 2; do
  cat > "$OUT/micro$v.yaml" <<YAML
name: micro$v
camera: {width: $((8 * v)), height: $((6 * v)), fx: $((5 * v)), fy: $((5 * v)), cx: $((4 * v)).5, cy: $((3 * v)).5, depth_range: [0.1, 0.4]}
camera_to_body: {translation: [0.05, 0, 0]}
voxel_size: 0.1
lattice_spacing: 0.1
yaws: {count: $((4 * v))}
body: {shape: cylinder, radius: 0.1, height: 0.1}
motion: {speed: 1, yaw_rate_deg: 90, max_step: 1}
coverage: {theta_max_deg: 70, min_pixels: 2}
YAML
  "$GEN" -q --config "$OUT/micro$v.yaml" --out "$OUT/corpus-table/micro$v.excov"
  cp "$OUT/micro$v.yaml" "$OUT/corpus-config/"
done
cp "$SRC"/data/configs/*.yaml "$OUT/corpus-config/"
max=$(stat -c %s "$OUT"/corpus-table/* | sort -n | tail -1)
rc=0
for target in table config world; do
  secs=$SECS
  [ "$target" != table ] && secs=$(( (SECS + 1) / 2 ))
  if ! "$OUT/fuzz_$target" -max_total_time="$secs" -max_len=$((max + 256)) -print_final_stats=1 \
        -artifact_prefix="$OUT/crashes/$target-" "$OUT/corpus-$target" > "$OUT/$target.log" 2>&1; then
    echo "FAIL: fuzz_$target crashed; input kept in $OUT/crashes/"; tail -40 "$OUT/$target.log"; rc=1
  fi
  echo "fuzz_$target: $(grep -o 'stat::number_of_executed_units: *[0-9]*' "$OUT/$target.log" | grep -o '[0-9]*$') executions in ${secs} s, $(ls "$OUT/crashes" | grep -c "^$target-" || true) crashes"
done
exit $rc
