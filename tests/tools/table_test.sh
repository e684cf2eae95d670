#!/usr/bin/env bash
# The experiment in small: `excov-sim table` on the two rooms, frontier and
# coverage, two seeds, from a reference table. Checks what the experiment
# must show on any world: every run ends by itself (no step limit), zero
# collisions, no face observed outside the upper bound, both planners flew
# through the door into the east room beyond the camera's reach from the
# west (x > 6 m), the coverage planner observes more faces than frontier in
# every run, frontier (no random numbers, exact depth) is flown once
# instead of once per seed, results.csv has a row per planner with the
# figures of the runs' run.csv, the report and pictures exist; then the
# table is resumed (every run kept, the same results.csv), refused with
# other settings, and one deleted run is run again; then written again
# with three.js hidden. The report is checked in headless Chromium by
# html_report_test.sh when that is available. (Every planner's whole
# exploration is the planner harness, tests/sim/test_planners_in_sim.cpp.)
# Usage: table_test.sh EXCOV_SIM REFERENCE_TABLE OUT_DIR [HTML_TEST FIXTURE THREE_DIR]
set -u
SIM=$1 REF=$2 OUT=$3
shift 3
source "$(dirname "$0")/checks.sh"
rm -rf "$OUT"
P=frontier,coverage
"$SIM" table --world two-rooms --table "$REF" --planners $P --runs 2 --jobs 2 --out "$OUT" > "$OUT.stdout" 2> "$OUT.stderr"
check "excov-sim table exit" 0 $?
cat "$OUT.stderr"
for p in frontier coverage; do
  seeds="1 2"
  case $p in frontier) seeds=1 ;; esac
  [ ! -e "$OUT/runs/$p-2" ] || [ "$seeds" != 1 ]; check "$p: flown once when no seed changes its run" 0 $?
  for s in $seeds; do
    d="$OUT/runs/$p-$s"
    [ -f "$d/run.csv" ] || { echo "FAIL: $d/run.csv missing"; fails=$((fails + 1)); continue; }
    row=$(col "$d/run.csv" stop_reason)
    check "$p-$s: collisions" 0 "$(col "$d/run.csv" collisions)"
    case "$row" in 'step limit'*) echo "FAIL: $p-$s stopped at the step limit"; fails=$((fails + 1)) ;; *) echo "ok: $p-$s ended by itself" ;; esac
    check "$p-$s: observed faces outside the bound" 0 "$(grep -o '"observed_outside_bound":[0-9]*' "$d/report.json" | cut -d: -f2)"
    far=$(col "$d/steps.csv" x | awk '$1 > 60 { n++ } END { print n + 0 }')
    if [ "$far" -gt 0 ]; then echo "ok: $p-$s reached the east room"
    else echo "FAIL: $p-$s never reached x > 6 m"; fails=$((fails + 1)); fi
  done
done
for s in 1 2; do
  f=$(col "$OUT/runs/frontier-1/run.csv" observed_faces)
  c=$(col "$OUT/runs/coverage-$s/run.csv" observed_faces)
  if [ -n "$c" ] && [ -n "$f" ] && [ "$c" -gt "$f" ]; then echo "ok: seed $s: coverage observed $c faces, frontier $f"
  else echo "FAIL: seed $s: coverage observed $c faces, frontier $f"; fails=$((fails + 1)); fi
done
check "results.csv rows" 3 "$(wc -l < "$OUT/results.csv")"
check "results.csv runs per planner" "frontier 1 coverage 2" "$(paste -d' ' <(col "$OUT/results.csv" planner) <(col "$OUT/results.csv" runs) | tr '\n' ' ' | sed 's/ $//')"
grep -q "frontier, which draws no random numbers, gives the same run for every seed: it is flown once, with seed 1" "$OUT/results.md"; check "results.md says which planners were flown once" 0 $?
# The table's observed-faces mean for coverage equals the runs' own figures.
want=$(for f in "$OUT"/runs/coverage-*/run.csv; do paste -d' ' <(col "$f" observed_in_bound) <(col "$f" observable_faces); done |
  awk '{ s += 100 * $1 / $2; n++ } END { printf "%.1f", s / n }')
check "coverage's % of observable in results.csv" "$want" \
  "$(paste -d' ' <(col "$OUT/results.csv" planner) <(col "$OUT/results.csv" observable_pct_mean) | awk '$1 == "coverage" { print $2 }')"
# Flight time: each run's run.csv figure is its steps.csv's last, and the
# table's mean is the runs' mean.
for f in "$OUT"/runs/coverage-*; do
  check "$(basename "$f"): run.csv flight_s is steps.csv's last" "$(col "$f/steps.csv" flight_s | tail -1)" "$(col "$f/run.csv" flight_s)"
done
want=$(for f in "$OUT"/runs/coverage-*/run.csv; do col "$f" flight_s; done | awk '{ s += $1; n++ } END { printf "%.1f", s / n }')
check "coverage's flight time in results.csv" "$want" \
  "$(paste -d' ' <(col "$OUT/results.csv" planner) <(col "$OUT/results.csv" flight_s_mean) | awk '$1 == "coverage" { print $2 }')"
grep -q "| flight time (s) |" "$OUT/results.md"; check "results.md has a flight time column" 0 $?
for f in results.md index.html paths.png coverage-maps.png coverage-vs-length.png coverage-vs-time.png planning-time.png; do
  [ -s "$OUT/$f" ] && echo "ok: $f" || { echo "FAIL: $f missing"; fails=$((fails + 1)); }
done
grep -q "measured on another world and simulator" "$OUT/results.md"; check "results.md shows the paper's Table I, marked" 0 $?
cp "$OUT/results.csv" "$OUT.first.csv"
# Resumed: every run kept, nothing run again, the same figures.
"$SIM" table --world two-rooms --table "$REF" --planners $P --runs 2 --jobs 2 --out "$OUT" > /dev/null 2> "$OUT.stderr2"
check "resumed table exit" 0 $?
grep -q "kept 3 finished runs" "$OUT.stderr2"; check "resume keeps all 3 runs" 0 $?
# The figures of the runs, not their times (which vary).
figures() { for c in planner runs path_m_mean path_m_std exposed_pct_mean exposed_pct_std observable_pct_mean observable_pct_std \
                     known_free_pct_mean known_free_pct_std collisions replans_mean; do col "$1" "$c"; done; }
same_figures() { cmp -s <(figures "$OUT/results.csv") <(figures "$OUT.first.csv"); }
cmp -s "$OUT/results.csv" "$OUT.first.csv"; check "resumed results.csv is the same, times included (no run was redone)" 0 $?
# Resumed with other settings: refused before any run, naming the file and the setting.
"$SIM" table --world two-rooms --table "$REF" --planners $P --runs 2 --jobs 2 --depth-step 2 --out "$OUT" > /dev/null 2> "$OUT.stderr4"
check "resumed with another depth step: invalid input" 4 $?
grep -q "table-settings.txt): they had 'depth: exact, pixel step 1', this table has 'depth: exact, pixel step 2'" "$OUT.stderr4"
check "the refusal names the file and the setting that differs" 0 $?
cmp -s "$OUT/results.csv" "$OUT.first.csv"; check "a refused table leaves results.csv alone" 0 $?
# A run deleted, one left half-written: only that one runs again.
rm -rf "$OUT/runs/coverage-2"
mkdir -p "$OUT/runs/coverage-2.partial" && echo junk > "$OUT/runs/coverage-2.partial/run.csv"
"$SIM" table --world two-rooms --table "$REF" --planners $P --runs 2 --jobs 2 --out "$OUT" > /dev/null 2> "$OUT.stderr3"
check "table after a deleted run exit" 0 $?
grep -q "kept 2 finished runs" "$OUT.stderr3"; check "only the deleted run runs again" 0 $?
[ ! -e "$OUT/runs/coverage-2.partial" ] && [ -f "$OUT/runs/coverage-2/run.csv" ]; check "the partial run was replaced" 0 $?
same_figures; check "the rerun gives the same figures in results.csv (coverage is deterministic per seed)" 0 $?
# Without three.js (hidden here): the table still writes its results,
# pictures and a page without the 3D view that says why, warns once, and
# exits 0 (a copy of the finished table: only the report is rewritten).
rm -rf "$OUT-no3d" && cp -r "$OUT" "$OUT-no3d"
EXCOV_THREE_DIR=/nonexistent "$SIM" table --world two-rooms --table "$REF" --planners $P --runs 2 --jobs 2 --out "$OUT-no3d" \
  > /dev/null 2> "$OUT.stderr5"
check "the table without three.js exit" 0 $?
check "one warning says the page has no 3D view" 1 "$(grep -c 'warning: .*index.html has no 3D view: three.js is not installed' "$OUT.stderr5")"
grep -q 'data-report-status="no-3d"' "$OUT-no3d/index.html"; check "the page is written without the 3D view" 0 $?
cmp -s "$OUT/results.csv" "$OUT-no3d/results.csv"; check "the same results.csv without three.js" 0 $?
if [ $# -ge 3 ]; then
  bash "$1" "$2" "$3" "$OUT/browser" "$OUT"
  rc=$?
  if [ "$rc" = 77 ]; then echo "skipped: the report in a browser (chromium missing)"
  else check "the table's report in headless Chromium" 0 $rc; fi
  bash "$1" "$2" /nonexistent "$OUT/browser-no3d" "$OUT-no3d"
  rc=$?
  if [ "$rc" = 77 ]; then echo "skipped: the page without three.js in a browser (chromium missing)"
  else check "the table's page without three.js in headless Chromium" 0 $rc; fi
fi
finish table_test
