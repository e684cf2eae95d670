#!/usr/bin/env bash
# cmake --install, then build examples/embed against the installed package
# (find_package(excov), excov::planner on excov::runtime) and through
# pkg-config (excov-planner, which requires excov), and run both.
set -eu
BUILD=$1 SRC=$2 GEN=$3
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cmake --install "$BUILD" --prefix "$T/prefix" > "$T/install.log"
test -f "$T/prefix/lib/libexcov_runtime.a" -o -f "$T/prefix/lib/x86_64-linux-gnu/libexcov_runtime.a" -o -n "$(find "$T/prefix" -name libexcov_runtime.a)"
test -f "$(find "$T/prefix" -name excovConfig.cmake | head -1)"
test -n "$(find "$T/prefix" -name libexcov_planner.a)"
test -f "$T/prefix/include/excov/runtime/queries.hpp"
test -f "$T/prefix/include/excov/planner/exploration_planner.hpp"
test -f "$T/prefix/include/excov/format/verify.hpp"
cmake -S "$SRC/examples/embed" -B "$T/build" -DCMAKE_PREFIX_PATH="$T/prefix" > "$T/cfg.log"
cmake --build "$T/build" > "$T/build.log"
sed -n '/^inline const char\* kTinyYaml = R"(/,/^)";/p' "$SRC/tests/support/tiny_table.hpp" | sed '1s/.*R"(//; $d' > "$T/tiny.yaml"
"$GEN" -q --config "$T/tiny.yaml" --out "$T/tiny.excov"
a=$("$T/build/embed" "$T/tiny.excov")
pc=$(find "$T/prefix" -name excov-planner.pc | head -1)
# shellcheck disable=SC2046
g++ "$SRC/examples/embed/main.cpp" $(PKG_CONFIG_PATH=$(dirname "$pc") pkg-config --cflags --libs excov-planner) -o "$T/embed-pc"
b=$("$T/embed-pc" "$T/tiny.excov")
echo "cmake package: $a"
echo "pkg-config:    $b"
[ "$a" = "$b" ] && [ -n "$a" ] || { echo "FAIL: the two builds disagree"; exit 1; }
echo "ok: installed package builds and runs the embed example"
