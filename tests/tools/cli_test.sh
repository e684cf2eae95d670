#!/usr/bin/env bash
# End-to-end checks of excov-gen, excov-dump and excov-sim: outputs, and each
# class of error with its exit code (2 usage, 3 I/O, 4 invalid input) and
# its one-line message naming the file or option, expected and found.
set -u
GEN=$1 DUMP=$2 SRC=$3 SIM=${4:-} ONBOARD=${5:-}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
source "$SRC/tests/tools/checks.sh"

sed -n '/^inline const char\* kTinyYaml = R"(/,/^)";/p' "$SRC/tests/support/tiny_table.hpp" | sed '1s/.*R"(//; $d' > "$T/tiny.yaml"
[ -s "$T/tiny.yaml" ] || { echo "FAIL: could not extract the tiny config"; exit 1; }

"$GEN" --help > "$T/out" 2>&1; check "excov-gen --help" 0 $?
contains "help lists --config" "$T/out" "--config"
"$DUMP" --help > "$T/out" 2>&1; check "excov-dump --help" 0 $?
contains "help lists exit codes" "$T/out" "Exit codes"
"$GEN" > "$T/out" 2>&1; check "excov-gen without arguments is a usage error" 2 $?

sed 's/fx: 40/fx: -40/' "$T/tiny.yaml" > "$T/bad.yaml"
"$GEN" -q --config "$T/bad.yaml" --out "$T/bad.excov" 2> "$T/err"; check "bad config rejected" 4 $?
contains "error names file, line and field" "$T/err" "bad.yaml:5:7: field 'camera.fx': expected a number > 0, got '-40'"
[ ! -e "$T/bad.excov" ] && ls "$T" | grep -vq partial && echo "ok: nothing written for a bad config" || { echo "FAIL: output left behind"; fails=$((fails + 1)); }

"$GEN" --config "$T/tiny.yaml" --out "$T/a.excov" 2> "$T/err"; check "generate tiny table" 0 $?
grep -q "occlusion [0-9]*%" "$T/err" && { echo "FAIL: progress printed to a non-terminal"; fails=$((fails + 1)); }
contains "summary line on stderr" "$T/err" "excov-gen: wrote"
"$GEN" --progress --config "$T/tiny.yaml" --out "$T/p.excov" 2> "$T/err"; check "generate with --progress" 0 $?
contains "progress on request" "$T/err" "occlusion 100%"
"$GEN" -q --json --config "$T/tiny.yaml" --out "$T/j.excov" > "$T/out"; check "generate with --json" 0 $?
contains "json figures" "$T/out" '"frustums":\[{"voxels":'
"$GEN" --version > "$T/out"; check "excov-gen --version" 0 $?
contains "version names the format" "$T/out" "table format 2.0"
"$GEN" -q -j 1 --config "$T/tiny.yaml" --out "$T/b.excov"; check "generate again, one thread" 0 $?
cmp -s "$T/a.excov" "$T/b.excov"; check "byte-identical output" 0 $?
ls "$T" | grep -q partial && { echo "FAIL: temporary file left"; fails=$((fails + 1)); }

"$DUMP" --verify "$T/a.excov" > "$T/out"; check "verify good file" 0 $?
contains "verify says OK" "$T/out" "OK (format 2.0"
"$DUMP" "$T/a.excov" > "$T/out"; check "summary" 0 $?
contains "summary has yaws" "$T/out" "yaws (16; 4 stored frustums"
contains "summary has provenance" "$T/out" "name: tiny"
contains "summary lists primitives" "$T/out" "straight"
"$DUMP" --json "$T/a.excov" > "$T/out"; check "json summary" 0 $?
contains "json has sections" "$T/out" '"sections":\[{"type":"frustums"\|"sections":\[{"type":"metadata"'
"$DUMP" "$T/a.excov" --yaw 4 --voxel 0 > "$T/out"; check "one voxel" 0 $?
contains "voxel shows occlusion list" "$T/out" "occludes"
contains "voxel shows faces" "$T/out" "face "
"$DUMP" "$T/a.excov" --yaw 1 --png "$T/f.png" > /dev/null; check "png" 0 $?
head -c 8 "$T/f.png" | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a"; check "png has PNG magic" 0 $?
"$DUMP" "$T/a.excov" --yaw 99 --voxel 0 2> "$T/err"; check "yaw out of range" 2 $?
contains "yaw error names the range" "$T/err" "expected a yaw bin in \[0, 15\], got 99"

cp "$T/a.excov" "$T/c.excov"
printf '\xff' | dd of="$T/c.excov" bs=1 seek=5000 conv=notrunc 2>/dev/null
"$DUMP" --verify "$T/c.excov" 2> "$T/err"; check "corrupted file rejected" 4 $?
contains "corruption error names a section and byte" "$T/err" "invalid table file: section .* @ byte"
head -c 1000 "$T/a.excov" > "$T/d.excov"
"$DUMP" --verify "$T/d.excov" 2> "$T/err"; check "truncated file rejected" 4 $?
contains "truncation error" "$T/err" "file_size (truncated or extended file?)"
"$DUMP" --verify "$T/missing.excov" 2> "$T/err"; check "missing file is an I/O error" 3 $?

# excov-gen: each class of error.
"$GEN" -q --config "$T/nope.yaml" --out "$T/x.excov" 2> "$T/err"; check "excov-gen: a missing config is an I/O error" 3 $?
contains "it names the file" "$T/err" "nope.yaml: cannot open config file: no such file"
"$GEN" -q --config "$T" --out "$T/x.excov" 2> "$T/err"; check "excov-gen: a directory as config is an I/O error" 3 $?
contains "it says so" "$T/err" "expected a config file, got a directory"
{ cat "$T/tiny.yaml"; echo "name: twice"; } > "$T/dup.yaml"
"$GEN" -q --config "$T/dup.yaml" --out "$T/x.excov" 2> "$T/err"; check "excov-gen: a key given twice is invalid" 4 $?
contains "it names both lines" "$T/err" "field 'name': expected each field once, got a second 'name' (the first is on line 1)"
sed 's/width: 64/width: 16384/; s/height: 48/height: 16384/; s/cx: 31.5/cx: 8191.5/; s/cy: 23.5/cy: 8191.5/' "$T/tiny.yaml" > "$T/huge.yaml"
timeout 20 "$GEN" -q --config "$T/huge.yaml" --out "$T/x.excov" 2> "$T/err"; check "excov-gen: a 16384-pixel camera over the memory limit" 4 $?
contains "it names the estimate and the limit" "$T/err" "huge.yaml: the table would hold about .* over the limit of 8.0 GiB"
"$GEN" -q --config "$T/tiny.yaml" --out "$T/nodir/x.excov" 2> "$T/err"; check "excov-gen: an unwritable output is an I/O error" 3 $?
"$GEN" -q --config "$T/tiny.yaml" --out "$T/x.excov" --max-memory nan 2> "$T/err"; check "excov-gen: --max-memory nan" 2 $?
"$GEN" -q --progress --config "$T/tiny.yaml" --out "$T/x.excov" 2> "$T/err"; check "excov-gen: --progress with -q" 2 $?

# excov-dump: what is not a regular file, and options out of range.
"$DUMP" "$T" 2> "$T/err"; check "excov-dump: a directory is an I/O error" 3 $?
contains "it says so" "$T/err" "expected a table file, got a directory"
mkfifo "$T/fifo"
timeout 10 "$DUMP" "$T/fifo" 2> "$T/err"; check "excov-dump: a FIFO is an I/O error, not a hang" 3 $?
"$DUMP" "$T/a.excov" --yaw 1 --voxel -1 > "$T/out" 2> "$T/err"; check "excov-dump: --voxel -1" 2 $?
[ ! -s "$T/out" ]; check "nothing dumped for a bad --voxel" 0 $?
"$DUMP" "$T/a.excov" --voxel 3 > /dev/null 2> "$T/err"; check "excov-dump: --voxel without --yaw" 2 $?
"$DUMP" "$T/a.excov" --yaw 1 --png "$T/f.png" --wall nan 2> "$T/err"; check "excov-dump: --wall nan" 2 $?
contains "it names the value" "$T/err" "expected a finite number, got 'nan'"
"$DUMP" "$T/a.excov" --yaw 1 --png "$T/f.jpg" 2> "$T/err"; check "excov-dump: a picture not named .png" 2 $?
[ ! -e "$T/f.jpg" ]; check "no .jpg written" 0 $?
"$DUMP" --verify -q "$T/a.excov" > "$T/out"; check "excov-dump --verify -q" 0 $?
[ ! -s "$T/out" ]; check "--verify -q prints nothing" 0 $?
"$DUMP" -q "$T/a.excov" > "$T/out"; check "excov-dump -q" 0 $?
[ ! -s "$T/out" ]; check "-q prints nothing" 0 $?
"$DUMP" --verify -q "$T/c.excov" > "$T/out" 2> "$T/err"; check "excov-dump --verify -q on a corrupt file" 4 $?
[ -s "$T/err" ]; check "errors still go to stderr with -q" 0 $?

if [ -n "$SIM" ]; then
  "$SIM" --help > "$T/out" 2>&1; check "excov-sim --help" 0 $?
  "$SIM" world --out "$T/office.png" --ply "$T/office.ply" > "$T/out"; check "excov-sim world (office)" 0 $?
  contains "world summary" "$T/out" "office-seed1: 200 x 150 x 30 voxels"
  head -c 8 "$T/office.png" | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a"; check "world PNG" 0 $?
  head -1 "$T/office.ply" | grep -q '^ply$'; check "world PLY" 0 $?
  "$SIM" world --out "$T/office.png" --json > "$T/out"; check "excov-sim world --json" 0 $?
  # 116,328 with 0.9 m doors; 1.2 m doors open 8 doors x 3 voxels x 21 voxels high x 1 thick = 504 more.
  contains "world JSON" "$T/out" '"size":\[200,150,30\],"min":\[0,0,0\],"voxel_size_m":0.1,"occupied":115824'
  [ -z "$("$SIM" world --out "$T/office.png" --quiet)" ]; check "excov-sim world --quiet prints nothing" 0 $?
  "$SIM" world --rooms 6x4 --out "$T/big.png" > "$T/out"; check "excov-sim world --rooms 6x4" 0 $?
  contains "the larger office's size" "$T/out" "office-6x4-seed1: 404 x 307 x 30 voxels"
  "$SIM" world --load maze --seed 2 --out "$T/maze.png" > "$T/out"; check "excov-sim world --load maze" 0 $?
  contains "the maze's size" "$T/out" "maze-seed2: 351 x 351 x 30 voxels"
  for bad in 0x4 6 6x 6x4x2 51x1 -1x2; do
    "$SIM" world --rooms "$bad" --out "$T/big.png" 2> "$T/err"; check "--rooms $bad is a usage error" 2 $?
  done
  contains "--rooms error says what it expects" "$T/err" "expected NxM, 1 to 50 rooms along x and y"
  "$SIM" world --load maze --rooms 2x2 --out "$T/big.png" 2> "$T/err"; check "--rooms with the maze is a usage error" 2 $?
  contains "--rooms error names the world" "$T/err" "--rooms sizes the procedural office, not maze"
  "$SIM" world --world two-storey --out "$T/storeys.png" > "$T/out" 2> "$T/err"; check "world --world two-storey, as explore takes it" 0 $?
  contains "the two storeys' size" "$T/out" "two-storey-seed1: 200 x 150 x 59 voxels"
  "$SIM" world --world maze --load maze --out "$T/m.png" 2> "$T/err"; check "world: --world with --load is a usage error" 2 $?
  # One reference table for every run below (each would build it in memory otherwise).
  "$GEN" --config "$SRC/data/configs/reference.yaml" --out "$T/ref.excov" --quiet; check "reference table" 0 $?
  R=(--table "$T/ref.excov")
  if [ -n "$ONBOARD" ]; then
    "$ONBOARD" --table "$T/nope.excov" > "$T/out" 2> "$T/err"; check "bench_onboard: a missing table is an I/O error" 3 $?
    contains "bench_onboard names the table" "$T/err" "nope.excov"
    "$ONBOARD" --table "$T/ref.excov" --world two-rooms --steps 3 --depth-step 4 > "$T/out" 2> "$T/err"; check "bench_onboard, 3 frames" 0 $?
    contains "bench_onboard reports its frames" "$T/out" '"frames":3,"integrate_ms":{"n":3,'
  fi
  # --no-bound: the office's upper bound renders all 87k lattice states (test_bound covers it).
  "$SIM" run "${R[@]}" --steps 8 --snapshots 4 --no-bound --out "$T/run" > "$T/out" 2> "$T/err"; check "excov-sim run (8 moves)" 0 $?
  [ -s "$T/run/depth-00004.png" ] && [ -s "$T/run/map-00008.png" ]; check "snapshots every 4 states" 0 $?
  contains "run report: no collisions" "$T/run/report.json" '"collisions":0'
  contains "run report: states" "$T/run/report.json" '"states":9'
  grep -q '"observed_faces":0,' "$T/run/report.json" && { echo "FAIL: a run observed nothing"; fails=$((fails + 1)); }
  # Memory: no per-state figure without the bound's reachable states.
  contains "run report: no per-state memory without the bound" "$T/run/report.json" '"scratch_bytes_per_reachable_state":null,'
  [ "$(wc -l < "$T/run/steps.csv")" = 10 ]; check "steps.csv: header + 9 states" 0 $?
  # Flight time: report.json's is steps.csv's last, and 8 moves take at least
  # 8 x 0.2 s (the shortest primitive: 0.2 m at 1 m/s, or a turn of 22.5 deg at 90 deg/s: 0.25 s).
  flight=$(grep -o '"flight_s":[0-9.]*' "$T/run/report.json" | cut -d: -f2)
  check "report.json flight_s is steps.csv's last" "$(col "$T/run/steps.csv" flight_s | tail -1)" "$flight"
  awk -v f="$flight" 'BEGIN { exit !(f >= 1.6) }'; check "8 moves fly at least 1.6 s" 0 $?
  head -c 8 "$T/run/coverage.png" | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a"; check "coverage picture" 0 $?
  contains "run report: depth pixel step" "$T/run/report.json" '"depth_pixel_step":1,'
  "$SIM" run "${R[@]}" --steps 2 --no-bound --depth-step 3 --out "$T/run4" > /dev/null 2> "$T/err"; check "excov-sim run --depth-step 3" 0 $?
  contains "run report: depth pixel step 3" "$T/run4/report.json" '"depth_pixel_step":3,'
  "$SIM" run "${R[@]}" --steps 1 --no-bound --depth-step 0 --out "$T/run4" 2> "$T/err"; check "--depth-step 0 is a usage error" 2 $?
  contains "depth step error names the option" "$T/err" "depth-step"
  "$SIM" run --steps 1 --no-bound --start 0.05 7.55 1.05 --out "$T/run3" 2> "$T/err"; check "start in a wall rejected" 4 $?
  contains "start error says where and why" "$T/err" "invalid start: --start (0.05, 7.55, 1.05) m is in an occupied voxel of the world, (0, 75, 10)"
  "$SIM" run --steps 1 --no-bound --start 50 7.55 1.05 --out "$T/run3" 2> "$T/err"; check "start outside the world rejected" 4 $?
  contains "start error names the box" "$T/err" "invalid start: --start (50, 7.55, 1.05) m is outside the world's box, (0, 0, 0) to (20, 15, 3) m"
  "$SIM" run "${R[@]}" --steps 1 --no-bound --start 0.15 7.55 1.05 --out "$T/run3" 2> "$T/err"; check "start where the body does not fit rejected" 4 $?
  contains "start error names the body" "$T/err" "the body (cylinder r = 0.30 m, h = 0.20 m) does not fit"
  printf 'not a bound file' > "$T/bad.bound"
  "$SIM" run "${R[@]}" --steps 1 --bound-cache "$T/bad.bound" --out "$T/run2" 2> "$T/err"; check "damaged bound cache rejected" 4 $?
  contains "bound error names the file" "$T/err" "bad.bound: not a valid bound file"
  "$SIM" explore --help > "$T/out" 2>&1; check "excov-sim explore --help" 0 $?
  contains "explore names its planners" "$T/out" "coverage (best U1 goal, coverage path: the paper's algorithm"
  contains "explore names the tour planner" "$T/out" "tour (one tour over everything left"
  "$SIM" oracle --help > "$T/out" 2>&1; check "excov-sim oracle --help" 0 $?
  contains "oracle says it reads the truth" "$T/out" "a greedy set cover on the truth"
  "$SIM" oracle --world two-rooms --oracle-min-faces 0 --out "$T/or" 2> "$T/err"; check "--oracle-min-faces 0 is a usage error" 2 $?
  "$SIM" explore "${R[@]}" --world two-rooms --planner frontier --steps 2 --no-bound --out "$T/w2" > "$T/w2.out" 2> "$T/err"; check "explore --world two-rooms, as table takes it" 0 $?
  grep -q '"world":"two-rooms"' "$T/w2/report.json"; check "explore --world: the two rooms flown" 0 $?
  # With the bound: the planner's bytes per reachable state are scratch_bytes / reachable_states.
  "$SIM" explore "${R[@]}" --world two-rooms --planner coverage --steps 3 --out "$T/w2b" > /dev/null 2> "$T/err"; check "explore the two rooms with the bound" 0 $?
  awk -v j="$(cat "$T/w2b/report.json")" 'BEGIN {
      n = split("scratch_bytes reachable_states scratch_bytes_per_reachable_state", k, " ")
      for (i = 1; i <= n; i++) { if (!match(j, "\"" k[i] "\":[0-9.e+]+")) exit 1; v[i] = substr(j, RSTART + length(k[i]) + 3, RLENGTH - length(k[i]) - 3) + 0 }
      exit !(v[2] > 0 && v[1] > 0 && (v[3] - v[1] / v[2]) ^ 2 < (1e-3 * v[3]) ^ 2) }'
  check "run report: bytes per reachable state = scratch / reachable states" 0 $?
  scratch=$(grep -o '"scratch_bytes":[0-9]*' "$T/w2b/report.json" | cut -d: -f2)
  rss=$(grep -o '"peak_rss_bytes":[0-9]*' "$T/w2b/report.json" | cut -d: -f2)
  [ -n "$scratch" ] && [ -n "$rss" ] && [ "$scratch" -gt 0 ] && [ "$rss" -ge "$scratch" ]; check "run report: peak RSS at least the planner's scratch (both in the process)" 0 $?
  "$SIM" explore "${R[@]}" --steps 6 --no-bound --save-instances "$T/inst" --out "$T/cov" > "$T/out" 2> "$T/err"; check "explore --planner coverage (6 moves)" 0 $?
  n=$(grep -o '"replans":[0-9]*' "$T/cov/report.json" | cut -d: -f2)
  [ "$(ls "$T/inst" | wc -l)" = "$n" ]; check "one saved instance per replan ($n)" 0 $?
  head -1 "$T/inst/instance-00000.op" | grep -q '^excov-orienteering 1$'; check "saved instance format" 0 $?
  contains "coverage report: solvers" "$T/cov/report.json" '"solvers":{"heuristic":'
  contains "coverage report: plan parts" "$T/cov/report.json" '"plan_parts_ms":{"goal":{"median":'
  head -1 "$T/cov/replans.csv" | grep -q '^replan,goal_ms,sampling_ms,weights_ms,costs_ms,solve_ms,total_ms,solver,step,finish_ms,settled,candidates,gain_queries,gain_lookups,gain_skipped,far_ms,gain_floored,tour_ms,tour_goals$'; check "replans.csv header" 0 $?
  for f in path candidates coverage-path; do
    head -c 8 "$T/cov/$f.png" | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a"; check "picture $f.png" 0 $?
  done
  ls "$T/cov" | grep -q partial && { echo "FAIL: a temporary file was left behind"; fails=$((fails + 1)); }
  "$SIM" explore "${R[@]}" --steps 1 --no-bound --box 5 5 0 1 1 2 --out "$T/ex" 2> "$T/err"; check "inverted --box is a usage error" 2 $?
  contains "box error" "$T/err" "excov-sim: --box: the minimum corner must not exceed the maximum corner"
  # A flight volume that leaves out the start: the start check says so, not the body.
  "$SIM" explore "${R[@]}" --steps 1 --no-bound --box 0 0 0 2 2 2 --start 10 7.5 1.05 --out "$T/ex" 2> "$T/err"; check "start outside --box rejected" 4 $?
  contains "start error names the flight volume" "$T/err" "invalid start: the start (10.05, 7.55, 1.05) m is outside the flight volume --box 0 0 0 2 2 2"
  # An output that cannot be written is an I/O error naming the file, and no report is left half-written.
  mkdir -p "$T/io/report.json"
  "$SIM" run "${R[@]}" --steps 1 --no-bound --out "$T/io" > /dev/null 2> "$T/err"; check "unwritable report is an I/O error" 3 $?
  contains "I/O error names the file" "$T/err" "report.json"
  ls "$T/io" | grep -q partial && { echo "FAIL: a temporary file was left behind after an I/O error"; fails=$((fails + 1)); }
  "$SIM" explore --table "$T/a.excov" --steps 1 --no-bound --out "$T/ex" 2> "$T/err"; check "a table of another config rejected" 4 $?
  contains "table error names the file" "$T/err" "a.excov: the table was made from another config"
  "$SIM" explore --pilot nope --out "$T/ex" 2> "$T/err"; check "unknown pilot is a usage error" 2 $?
  printf 'FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n1 2 3\n' > "$T/bad.pcd"
  "$SIM" world --load "$T/bad.pcd" --out "$T/bad.png" 2> "$T/err"; check "truncated PCD rejected" 4 $?
  contains "PCD error names file and line" "$T/err" "bad.pcd:line 6: truncated"

  # Each class of error of excov-sim, and the world transform options.
  "$SIM" explore --config "$T/nope.yaml" --out "$T/ex" 2> "$T/err"; check "excov-sim: a missing config is an I/O error" 3 $?
  contains "it names the file" "$T/err" "nope.yaml: cannot open config file: no such file"
  "$SIM" explore --load "$T/nope.stl" --out "$T/ex" 2> "$T/err"; check "excov-sim: a missing world is an I/O error" 3 $?
  contains "it names the file" "$T/err" "nope.stl: cannot open world file: no such file"
  "$SIM" explore --table "$T/nope.excov" --out "$T/ex" 2> "$T/err"; check "excov-sim: a missing table is an I/O error" 3 $?
  "$SIM" explore --table "$T/c.excov" --out "$T/ex" 2> "$T/err"; check "excov-sim: a corrupt table is invalid input" 4 $?
  contains "it says the table is invalid" "$T/err" "invalid table file: "
  "$SIM" explore "${R[@]}" --no-bound --bound-cache "$T/b.bound" --out "$T/ex" 2> "$T/err"; check "--bound-cache with --no-bound" 2 $?
  "$SIM" explore "${R[@]}" --kappa nan --out "$T/ex" 2> "$T/err"; check "--kappa nan" 2 $?
  "$SIM" world --out "$T/w.png" --start 1 nan 1 2> "$T/err"; check "--start nan" 2 $?
  "$SIM" world --out "$T/w.jpg" 2> "$T/err"; check "a picture not named .png" 2 $?
  "$SIM" world --out "$T/w.png" --translate 5 0 0 2> "$T/err"; check "--translate with the procedural office" 2 $?
  contains "it says why" "$T/err" "--translate places a world file made by others"
  timeout 20 "$SIM" world --out "$T/w.png" --voxel 0.001 2> "$T/err"; check "the office at 1 mm is over the memory limit" 4 $?
  contains "it names the box and the limit" "$T/err" "office-seed1: its box is 20000 x 15000 x 3000 voxels of 0.001 m"
  # --translate takes three numbers (it once took nine), and moves the world.
  printf 'FIELDS x y z
SIZE 4 4 4
TYPE F F F
POINTS 2
DATA ascii
0.05 0.05 0.05
1.05 2.05 3.05
' > "$T/two.pcd"
  "$SIM" world --load "$T/two.pcd" --out "$T/w.png" --json > "$T/out"; check "a two-point world" 0 $?
  contains "its box" "$T/out" '"size":\[13,23,33\],"min":\[-1,-1,-1\]'
  "$SIM" world --load "$T/two.pcd" --translate 5 0 0 --out "$T/w.png" --json > "$T/out"; check "--translate 5 0 0" 0 $?
  contains "the box moved 5 m in x" "$T/out" '"size":\[13,23,33\],"min":\[49,-1,-1\]'
  # A y-up copy stands up with --up y: the file's y (3.05 m here) becomes the world's height.
  printf 'FIELDS x y z
SIZE 4 4 4
TYPE F F F
POINTS 2
DATA ascii
0.05 0.05 -0.05
1.05 3.05 -2.05
' > "$T/yup.pcd"
  "$SIM" world --load "$T/yup.pcd" --up y --out "$T/w.png" --json > "$T/out"; check "--up y" 0 $?
  contains "the same box as the z-up file" "$T/out" '"size":\[13,23,33\],"min":\[-1,-1,-1\]'
  printf 'FIELDS x y z
SIZE 4 4 4
TYPE F F F
POINTS 2
DATA ascii
50 50 50
1050 2050 3050
' > "$T/mm.pcd"
  "$SIM" world --load "$T/mm.pcd" --units mm --out "$T/w.png" --json > "$T/out"; check "--units mm" 0 $?
  contains "the same box as the metre file" "$T/out" '"size":\[13,23,33\],"min":\[-1,-1,-1\]'
  printf 'FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n0 0 0\n1500 0 0\n' > "$T/mm2.pcd"
  "$SIM" world --load "$T/mm2.pcd" --out "$T/w.png" 2> "$T/err" > /dev/null; check "millimetres without --units load" 0 $?
  contains "with a warning naming the unit" "$T/err" "warning: .*mm2.pcd: the geometry spans 1500 x 0 x 0 m, over 1 km: if the file is in millimetres, add --units mm (1.5 x 0 x 0 m)"
  "$SIM" world --load "$T/mm.pcd" --units mm --scale 0.001 --out "$T/w.png" 2> "$T/err"; check "--units with --scale" 2 $?
fi

finish cli_test
