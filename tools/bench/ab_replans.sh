#!/usr/bin/env bash
# Two builds' planning time on the same coverage exploration, made
# comparable on a shared, noisy machine: the runs go one after the other on
# one core (CORE, default 1), alternating A and B for ROUNDS rounds, and
# each run's goal selection and planning time over the run is divided by
# its render time (steps.csv: the same rendering in every run of a world,
# so a gauge of how fast the core was meanwhile). Side by side on two cores
# one binary's goal selection ranged over 28.7-47.9 s with the other
# tenants' load; its goal/render ratio over 0.557-0.619 in six runs, so a
# difference under 10 % needs several rounds (docs/benchmarks.md). Also says whether
# both builds flew the same path (steps.csv, columns 1-7): a change meant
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
  awk -F, -v label="$2" '
    FNR == 1 { file++; next }
    file == 1 { r[++nr] = $8; rs += $8 }              # steps.csv: render_ms
    file == 2 { g += $2; t += $7; w += $13; m[++nm] = $7 }  # replans.csv: goal_ms, total_ms, I(s) walks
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
if cmp -s <(cut -d, -f1-7 "$OUT/A-1/steps.csv") <(cut -d, -f1-7 "$OUT/B-1/steps.csv"); then
  echo "same path (steps.csv columns 1-7)"
else
  echo "the paths differ (steps.csv columns 1-7)"
fi
