#!/usr/bin/env bash
# bench_orienteering end to end: JSON figures, exit codes for each class of
# error (usage 2, I/O 3, invalid 4, infeasible 5), the time limit on an
# instance whose setup alone runs for tens of seconds without it, and the
# Tsiligirides sets (skipped when ../shared/data is absent).
#   bench_orienteering_test.sh BENCH DATA_DIR
set -u
B=$1 DATA=$2 D=$(mktemp -d)
trap 'rm -rf "$D"' EXIT
source "$(dirname "$0")/checks.sh"

printf 'excov-orienteering 1\nsize 3\nstart 0\nend 1\nbudget 7\nscores 0 0 10\ncosts\n0 5 3\n5 0 4\n3 4 0\n' > "$D/tri.txt"
printf 'file,best_known_score\ntri.txt,10\n' > "$D/best_known.csv"
"$B" "$D/tri.txt" --json > "$D/out"; check "a small instance" 0 $?
for want in '"file":"tri.txt"' '"score":10' '"best_known":10' '"ratio":1.000000' '"valid":true' '"infeasible":false'; do
  contains "json has $want" "$D/out" "$want"
done
"$B" --help > "$D/out"; check "--help" 0 $?
contains "help lists the exit codes" "$D/out" "5 an instance is infeasible"

"$B" > "$D/out" 2>&1; check "no file is a usage error" 2 $?
"$B" "$D/tri.txt" --time-limit nan > "$D/out" 2>&1; check "--time-limit nan" 2 $?
"$B" "$D/missing.txt" 2> "$D/err"; check "a missing file is an I/O error" 3 $?
contains "it names the file" "$D/err" "missing.txt: cannot open"
"$B" "$D" 2> "$D/err"; check "a directory is an I/O error" 3 $?
contains "it says so" "$D/err" "expected a file, got a directory"
printf 'excov-orienteering 1\nsize x\n' > "$D/bad.txt"
"$B" "$D/bad.txt" 2> "$D/err"; check "an invalid file" 4 $?
contains "it names file, line and field" "$D/err" "bad.txt:2: field 'size'"
printf 'excov-orienteering 1\nsize 100000\n' > "$D/huge.txt"
"$B" "$D/huge.txt" 2> "$D/err"; check "more nodes than --max-nodes" 4 $?
contains "it names the limit" "$D/err" "expected at most 16384 nodes"

# The end beyond the budget: infeasible, not "score 0, valid".
printf 'excov-orienteering 1\nsize 3\nstart 0\nend 1\nbudget 2\nscores 0 0 10\ncosts\n0 5 3\n5 0 4\n3 4 0\n' > "$D/far.txt"
"$B" "$D/far.txt" --json > "$D/out" 2> "$D/err"; check "an unreachable end" 5 $?
contains "json says infeasible" "$D/out" '"valid":false,"infeasible":true'
contains "stderr says why" "$D/err" "far.txt: infeasible: the cheapest path from the start to the end costs 5, over the budget 2"

# 3,000 points (Tsiligirides' format, a lattice of them): without the clock
# inside the setup its cubic metric test alone runs for tens of seconds.
awk 'BEGIN { print "2000 1"; for (i = 0; i < 3000; i++) printf "%d %d %d\n", i % 60, int(i / 60), (i * 7) % 10 }' > "$D/big.txt"
t0=$(date +%s.%N)
"$B" "$D/big.txt" --time-limit 0.5 --json > "$D/out"; rc=$?
t1=$(date +%s.%N)
check "a 3,000-point instance with a time limit" 0 $rc
contains "its route is valid" "$D/out" '"valid":true'
awk -v a="$t0" -v b="$t1" 'BEGIN { exit !(b - a < 10) }' && echo "ok: it returned in $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s" ||
  { echo "FAIL: a 0.5 s limit took $(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }') s"; fails=$((fails + 1)); }

if [ -f "$DATA/best_known.csv" ]; then
  "$B" "$DATA"/tsiligirides_problem_*.txt > "$D/out"; check "the Tsiligirides sets" 0 $?
  contains "every route valid" "$D/out" "every route valid"
else
  echo "SKIP: $DATA absent: the Tsiligirides run is left out"
fi
finish bench_orienteering
