#!/usr/bin/env bash
# Two builds' planning time on the same coverage exploration, made
# comparable on a shared, noisy machine: the runs go one after the other on
# one core (CORE, default 1), alternating A and B for ROUNDS rounds, and
# each run's goal selection and planning time over the run is divided by
# its render time (steps.csv: the same rendering in every run of a world,
# so a gauge of how fast the core was meanwhile). The ratio varies far
# less than the raw times under other tenants' load, but enough that a
# small difference needs several rounds (docs/benchmarks.md). Also says
# whether both builds flew the same path (steps.csv's step, position, yaw,
# path length and faces observed, by name): a change meant
# to be only faster must.
#
# Usage:
#   tools/bench/ab_replans.sh BUILD_A BUILD_B OUT_DIR ROUNDS [excov-sim explore options...]
# e.g. tools/bench/ab_replans.sh /tmp/old build /tmp/ab 2 --table out/reference.excov \
#        --bound-cache out/office.bound --depth-step 2 --threads 1 --seed 1
set -eu
usage() { sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; }
case "${1:-}" in -h | --help) usage; exit 0 ;; esac
if [ $# -lt 4 ]; then
  usage >&2
  exit 2
fi
A=$1 B=$2 OUT=$3 ROUNDS=$4
shift 4
CORE=${CORE:-1}
here=$(cd "$(dirname "$0")" && pwd)
for exe in "$A/tools/excov-sim" "$B/tools/excov-sim"; do
  [ -x "$exe" ] || { echo "ab_replans: $exe: no such executable (build excov-sim first)" >&2; exit 2; }
done
mkdir -p "$OUT"
summary() {  # run directory, label
  # Columns by name (each file's header): a new column moves nothing.
  awk -F, -v label="$2" '
    FNR == 1 { file++; for (i = 1; i <= NF; i++) col[file, $i] = i; next }
    file == 1 { v = $col[1, "render_ms"]; r[++nr] = v; rs += v }
    file == 2 { g += $col[2, "goal_ms"]; t += $col[2, "total_ms"]; w += $col[2, "gain_queries"]; m[++nm] = $col[2, "total_ms"] }
    END {
      for (x = 2; x <= nm; x++) { v = m[x]; y = x - 1; while (y > 0 && m[y] > v) { m[y + 1] = m[y]; y-- } m[y + 1] = v }
      printf "%-4s goal %6.1f s  planning %6.1f s  render %6.1f s  goal/render %.3f  planning/render %.3f  replan median %6.1f ms  walks %d\n",
             label, g / 1000, t / 1000, rs / 1000, g / rs, t / rs, m[int((nm + 1) / 2)], w
    }' "$1/steps.csv" "$1/replans.csv"
}
for round in $(seq 1 "$ROUNDS"); do
  for side in A B; do
    build=$A
    [ "$side" = B ] && build=$B
    run="$OUT/$side-$round"
    taskset -c "$CORE" "$here/bench_replans.sh" "$build" "$run" "$@" > "$run.txt" 2>&1 ||
      { echo "ab_replans: the run of $build failed, see $run.txt" >&2; exit 1; }
    summary "$run" "$side$round"
  done
done
# The path: steps.csv's step, x, y, z, yaw, path_m and faces_observed, by name.
path_of() { awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { print $c["step"], $c["x"], $c["y"], $c["z"], $c["yaw"], $c["path_m"], $c["faces_observed"] }' "$1"; }
if cmp -s <(path_of "$OUT/A-1/steps.csv") <(path_of "$OUT/B-1/steps.csv"); then
  echo "same path (steps.csv: step, position, yaw, path length, faces observed)"
else
  echo "the paths differ (steps.csv: step, position, yaw, path length, faces observed)"
fi
