#!/usr/bin/env bash
# The tiny tables that the format and runtime tests read when they are built
# without the generator (EXCOV_PREBUILT_TABLES, tests/support/tiny_table.hpp):
# a runtime-only build (-DEXCOV_TEST_TABLES=DIR) or the aarch64 one. Writes
# DIR/tiny.yaml (kTinyYaml), DIR/tiny.excov, and DIR/tiny-p30.excov
# (min_pixels 30, the one variant those tests ask for).
#   tiny_tables.sh SRC GEN DIR
set -eu
SRC=$1 GEN=$2 DIR=$3
mkdir -p "$DIR"
sed -n '/^inline const char\* kTinyYaml = R"(/,/^)";/p' "$SRC/tests/support/tiny_table.hpp" | sed '1s/.*R"(//; $d' > "$DIR/tiny.yaml"
"$GEN" -q --config "$DIR/tiny.yaml" --out "$DIR/tiny.excov"
sed 's/^  min_pixels: 4$/  min_pixels: 30/' "$DIR/tiny.yaml" > "$DIR/tiny-p30.yaml"
grep -q 'min_pixels: 30' "$DIR/tiny-p30.yaml" || { echo "FAIL: tiny.yaml has no 'min_pixels: 4' line to vary"; exit 1; }
"$GEN" -q --config "$DIR/tiny-p30.yaml" --out "$DIR/tiny-p30.excov"
