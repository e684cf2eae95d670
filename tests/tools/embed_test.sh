#!/usr/bin/env bash
# The runtime and the planner link nothing beyond the C++ standard library:
# build the embed example with only their and the formats' headers and
# libexcov_planner.a + libexcov_runtime.a, check what the binary needs at run
# time, and run it on a generated table. The floors run one way: the
# runtime includes nothing of the planner, and a program that uses only the
# queries builds from the runtime's headers and library alone.
set -eu
CXX=$1 LIB=$2 PLANNER=$3 SRC=$4 GEN=$5 DUMP=$6
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
if grep -rEn '#include <(CGAL|boost|opencv2|Eigen|yaml-cpp|CLI)/' "$SRC/runtime" "$SRC/planner/include" "$SRC/planner/src" "$SRC/formats"; then
  echo "FAIL: runtime/, planner/ or formats/ includes a heavy dependency"; exit 1
fi
if grep -rn 'excov/planner/' "$SRC/runtime"; then
  echo "FAIL: the runtime includes the planner (the planner depends on the runtime, never the other way)"; exit 1
fi
"$CXX" -std=c++20 -O2 -I"$SRC/runtime/include" -I"$SRC/planner/include" -I"$SRC/formats/include" "$SRC/examples/embed/main.cpp" \
  "$PLANNER" "$LIB" -o "$T/embed"
# The queries alone: tests/cross/runtime_golden.cpp uses no planner header.
"$CXX" -std=c++20 -O2 -I"$SRC/runtime/include" -I"$SRC/formats/include" -fsyntax-only "$SRC/tests/cross/runtime_golden.cpp"
if ldd "$T/embed" | grep -Ev 'linux-vdso|ld-linux|libc\.so|libm\.so|libstdc\+\+|libgcc_s' | grep -q .; then
  echo "FAIL: the runtime pulled in other libraries:"; ldd "$T/embed"; exit 1
fi
sed -n '/^inline const char\* kTinyYaml = R"(/,/^)";/p' "$SRC/tests/support/tiny_table.hpp" | sed '1s/.*R"(//; $d' > "$T/tiny.yaml"
"$GEN" -q --config "$T/tiny.yaml" --out "$T/tiny.excov"
out=$("$T/embed" "$T/tiny.excov")
echo "$out"
# In an empty map I(s) is |V_psi|, as excov-dump reports it: yaw 0's voxels
# less its occluders (columns 6 and 7 of the yaw table).
voxels=$("$DUMP" "$T/tiny.excov" | awk '/^yaws/ {f=1; next} f && $1 == "0" {print $6 - $7; exit}')
get() { sed "s/.*$1=\([0-9]*\).*/\1/" <<< "$out"; }
[ "$(get I_empty)" = "$voxels" ] || { echo "FAIL: empty-map gain $(get I_empty), frustum has $voxels voxels"; exit 1; }
[ "$(get I_wall)" -lt "$voxels" ] || { echo "FAIL: a wall hid nothing"; exit 1; }
[ "$(get C)" -gt 0 ] || { echo "FAIL: a wall in view gave no coverage"; exit 1; }
[ "$(get marked)" = "$(get C)" ] || { echo "FAIL: mark_observed returned $(get marked), coverage_gain $(get C)"; exit 1; }
[ "$(get C_after)" = 0 ] || { echo "FAIL: coverage after mark_observed should be 0"; exit 1; }
[ "$(get planned)" = 1 ] || { echo "FAIL: the planner found no first move"; exit 1; }
echo "ok: embed example built against the runtime and planner alone and ran"
