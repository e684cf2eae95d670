#!/usr/bin/env bash
# Where a coverage exploration's replanning time goes, at its early, middle
# and late stages (thirds of its replans): goal selection, sampling (the
# budget region), weights, costs, solving and the whole replan, median and
# p95 in milliseconds, and the states settled, candidates and I(s) queries
# of goal selection, from excov-sim's replans.csv. Also the planner's
# scratch memory. Usage:
#   tools/bench/bench_replans.sh BUILD_DIR OUT_DIR [excov-sim explore options...]
# e.g. tools/bench/bench_replans.sh build out/bench-replans --table out/reference.excov --no-bound
set -eu
BUILD=$1 OUT=$2
shift 2
"$BUILD/tools/excov-sim" explore --planner coverage --out "$OUT" --quiet "$@" > "$OUT.json"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) at[$i] = i; next }
{ n++; for (i = 1; i <= NF; i++) v[n, i] = $i }
END {
  # replans.csv columns by name: the times (ms), then the work of goal selection (counts)
  nc = split("goal_ms sampling_ms weights_ms costs_ms solve_ms total_ms settled candidates gain_queries", names, " ")
  for (c = 1; c <= nc; c++) col[c] = at[names[c]]
  split("goal sampling weights costs solve total settled candidates I(s)", name, " ")
  printf "%-8s %8s", "stage", "replans"
  for (c = 1; c <= nc; c++) printf " %18s", name[c] " med/p95"
  printf "\n"
  for (st = 0; st < 3; st++) {
    lo = int(st * n / 3) + 1; hi = int((st + 1) * n / 3)
    printf "%-8s %8d", (st == 0 ? "early" : st == 1 ? "middle" : "late"), hi - lo + 1
    for (c = 1; c <= nc; c++) {
      i = col[c]; m = 0
      for (k = lo; k <= hi; k++) a[++m] = v[k, i] + 0
      # insertion sort (a few hundred values)
      for (x = 2; x <= m; x++) { t = a[x]; y = x - 1; while (y > 0 && a[y] > t) { a[y + 1] = a[y]; y-- } a[y + 1] = t }
      med = a[int((m + 1) / 2)]; p95 = a[int(0.95 * (m - 1)) + 1]
      printf " %8.1f / %7.1f", med, p95
      delete a
    }
    printf "\n"
  }
}' "$OUT/replans.csv"
grep -o '"scratch_bytes":[0-9]*' "$OUT.json" || true
