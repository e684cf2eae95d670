#!/usr/bin/env bash
# The ROS node end to end: a roscore on a free port of 127.0.0.1, excov_ros
# on the reference table, excov_ros_sim_bridge flying the two rooms through
# it until the node says done or the step limit. Checks the node planned
# (paths published, replans, done or steps), refused the bridge's mono8
# image once without stopping, and leaves nothing running.
# Given excov-sim, also that it flew the simulator's own run of the
# planner (the same states, faces and replans). Skipped (77) without roscore.
#   ros_two_rooms.sh NODE BRIDGE TABLE CONFIG WORKDIR [EXCOV_SIM|- [STEPS [PLANNER]]]
set -u
NODE=$1 BRIDGE=$2 TABLE=$3 CONFIG=$4 WORK=$5 SIM=${6:--} STEPS=${7:-400} PLANNER=${8:-coverage}
# Debian's ROS Python lives in /usr/bin/python3; a pyenv python3 first in PATH lacks it.
export PATH=/usr/bin:/bin:$PATH
if ! command -v roscore >/dev/null || ! command -v rostopic >/dev/null; then
  echo "SKIP: roscore or rostopic not found (Debian: ros-core python3-nav-msgs python3-visualization-msgs, in scripts/deps.sh)"
  exit 77
fi
[ -f "$TABLE" ] || { echo "FAIL: no table $TABLE"; exit 1; }
rm -rf "$WORK" && mkdir -p "$WORK/ros/log"
PORT=$(python3 -c 'import socket;s=socket.socket();s.bind(("127.0.0.1",0));print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$PORT ROS_IP=127.0.0.1 ROS_HOME=$WORK/ros ROS_LOG_DIR=$WORK/ros/log
unset ROS_HOSTNAME

pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null; done
  for _ in $(seq 50); do
    alive=0
    for p in "${pids[@]}" ${kids:-}; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && break
    sleep 0.1
  done
  for p in "${pids[@]}" ${kids:-}; do kill -TERM "$p" 2>/dev/null; done
}
trap cleanup EXIT

start=$(date +%s.%N)
roscore -p "$PORT" >"$WORK/roscore.log" 2>&1 &
CORE=$!
for _ in $(seq 150); do rosparam get /run_id >/dev/null 2>&1 && break; sleep 0.1; done
rosparam get /run_id >/dev/null 2>&1 || { echo "FAIL: roscore did not start"; cat "$WORK/roscore.log"; exit 1; }
kids=$(ps -o pid= --ppid $CORE)  # rosmaster and rosout: their own process groups

VOLUME=$("$BRIDGE" --config "$CONFIG" --print-volume) || { echo "FAIL: --print-volume"; exit 1; }
# A table that does not verify: refused, saying so, before anything runs.
head -c 65536 "$TABLE" >"$WORK/truncated.excov"
timeout 20 "$NODE" __name:=excov_ros_bad _table:="$WORK/truncated.excov" _volume:="$VOLUME" >"$WORK/bad_table.log" 2>&1
BAD_TABLE_RC=$?
stdbuf -oL "$NODE" __name:=excov_ros _table:="$TABLE" _planner:="$PLANNER" _volume:="[${VOLUME// /, }]" \
  >"$WORK/node.log" 2>&1 &
NODE_PID=$!
pids=("$NODE_PID" "$CORE")
# A path of more than one state and each marker namespace with points, recorded
# by rostopic (each a Python process, slow to start), connected before the
# bridge flies.
timeout 250 rostopic echo -n 1 --filter 'len(m.poses) > 1' /excov_ros/path >"$WORK/path.txt" 2>/dev/null &
pids=("$!" "${pids[@]}")
MARKER_NS="occupied faces_observed faces_unobserved frontier coverage_samples path"
# shellcheck disable=SC2086
timeout 250 python3 "$(dirname "$0")/marker_namespaces.py" /excov_ros/markers $MARKER_NS >"$WORK/markers.txt" 2>&1 &
pids=("$!" "${pids[@]}")
for _ in $(seq 20); do
  [ "$(rostopic info /excov_ros/markers 2>/dev/null | grep -c '^ \* /marker_namespaces')" -ge 1 ] &&
    [ "$(rostopic info /excov_ros/path 2>/dev/null | grep -c '^ \* /rostopic')" -ge 1 ] && break
  sleep 0.2
done

"$BRIDGE" --config "$CONFIG" --steps "$STEPS" --pixel-step 2 --bad-input --record "$WORK/two_rooms.bag" \
  depth:=/depth odom:=/odom camera_info:=/camera_info setpoint:=/excov_ros/setpoint status:=/excov_ros/status \
  >"$WORK/bridge.log" 2>&1
BRIDGE_RC=$?
# 16UC1 millimetres: a second node and bridge in namespace /mm, a few steps.
stdbuf -oL "$NODE" __ns:=/mm __name:=excov_ros _table:="$TABLE" _volume:="$VOLUME" >"$WORK/node_mm.log" 2>&1 &
pids=("$!" "${pids[@]}")
"$BRIDGE" --config "$CONFIG" --steps 10 --pixel-step 2 --millimetres __ns:=/mm \
  setpoint:=excov_ros/setpoint status:=excov_ros/status >"$WORK/bridge_mm.log" 2>&1
MM_RC=$?
# TF (REP 105): the body pose from map -> base_link and the mount from
# base_link -> camera_optical_frame instead of odometry and parameters, the
# same numbers: the first 20 states must be the odometry run's.
stdbuf -oL "$NODE" __ns:=/tf __name:=excov_ros _table:="$TABLE" _planner:="$PLANNER" _volume:="$VOLUME" _use_tf:=true \
  >"$WORK/node_tf.log" 2>&1 &
pids=("$!" "${pids[@]}")
"$BRIDGE" --config "$CONFIG" --steps 20 --pixel-step 2 --tf --record "$WORK/tf.bag" __ns:=/tf \
  setpoint:=excov_ros/setpoint status:=excov_ros/status >"$WORK/bridge_tf.log" 2>&1
TF_RC=$?
# A body frame TF does not have: every frame skipped, logged once, no plan
# (the bridge gives up after 3 unanswered frames).
stdbuf -oL "$NODE" __ns:=/tfbad __name:=excov_ros _table:="$TABLE" _volume:="$VOLUME" _use_tf:=true \
  _body_frame:=no_such_body >"$WORK/node_tfbad.log" 2>&1 &
pids=("$!" "${pids[@]}")
"$BRIDGE" --config "$CONFIG" --steps 3 --pixel-step 2 --tf --timeout 2 __ns:=/tfbad \
  setpoint:=excov_ros/setpoint status:=excov_ros/status >"$WORK/bridge_tfbad.log" 2>&1
TFBAD_RC=$?
# Bags: each recorded run replayed through a fresh node must end in the
# live run's status (the explorer is deterministic); a bag cut short and
# one that is not a bag are refused.
replay() {  # log name, then node arguments
  local log=$1; shift
  timeout 120 "$NODE" _table:="$TABLE" _planner:="$PLANNER" _volume:="$VOLUME" "$@" >"$WORK/$log.log" 2>&1
  echo $? >"$WORK/$log.rc"
}
replay replay __name:=excov_ros_replay _bag:="$WORK/two_rooms.bag"
replay replay_tf __ns:=/tf __name:=excov_ros_replay _use_tf:=true _bag:="$WORK/tf.bag"
head -c 300000 "$WORK/two_rooms.bag" >"$WORK/truncated.bag"
printf 'not a bag\n' >"$WORK/garbage.bag"
replay replay_truncated __name:=excov_ros_truncated _bag:="$WORK/truncated.bag"
replay replay_garbage __name:=excov_ros_garbage _bag:="$WORK/garbage.bag"
sleep 1
end=$(date +%s.%N)

fails=0 passes=0
check() {  # name, then a command that succeeds when the check passes
  local name=$1; shift
  if "$@"; then passes=$((passes + 1)); echo "ok   $name"; else fails=$((fails + 1)); echo "FAIL $name"; fi
}
summary=$(grep '^excov_ros_sim_bridge: steps' "$WORK/bridge.log")
echo "$summary"
steps=$(sed -n 's/.*steps \([0-9]*\),.*/\1/p' <<<"$summary")
last=$(grep -o '{"status".*}' <<<"$summary")
replans=$(sed -n 's/.*"replans": \([0-9]*\).*/\1/p' <<<"$last")
check "the bridge ran to the end (exit 0)" test "$BRIDGE_RC" = 0
check "the node is still running (no crash)" kill -0 "$NODE_PID"
check "a table that does not verify is refused (exit 1), saying so" \
  bash -c "[ $BAD_TABLE_RC = 1 ] && grep -q 'the table does not verify' '$WORK/bad_table.log'"
check "the node started its explorer" grep -q "excov_ros: started" "$WORK/node.log"
check "a path was published" grep -q "position:" "$WORK/path.txt"
for ns in $MARKER_NS; do
  check "markers: namespace $ns published with points" grep -qx "$ns" "$WORK/markers.txt"
done
check "status done, or ${STEPS} steps flown with replans" \
  bash -c "grep -q 'done yes' <<<'$summary' || [ '${steps:-0}' -ge '$STEPS' -a '${replans:-0}' -gt 0 ]"
check "at least one replan" test "${replans:-0}" -gt 0
check "the status has node_ms, the node's own CPU ms a frame, a finite number" \
  python3 -c 'import json, math, sys; v = json.loads(sys.argv[1])["node_ms"]; sys.exit(not (isinstance(v, float) and math.isfinite(v)))' "$last"
echo "node_ms $(python3 -c 'import json, sys; print(json.loads(sys.argv[1])["node_ms"])' "$last" 2>/dev/null)"
check "the camera_info of another size was refused, once, naming both sizes" \
  test "$(grep -c "camera_info is 320 x 240, the table's images 640 x 480" "$WORK/node.log")" = 1
check "the NaN odometry was refused, once" test "$(grep -c "odometry pose that is not finite" "$WORK/node.log")" = 1
check "done: most faces observed (90 %)" \
  bash -c "! grep -q 'done yes' <<<'$summary' || awk '{for (i = 1; i < NF; i++) if (\$i == \"observed\") exit !(\$(i+1) >= 0.9 * \$(i+3))}' <<<'$summary'"
check "the mono8 image was refused, once" test "$(grep -c "refusing depth encoding 'mono8'" "$WORK/node.log")" = 1
if [ "$SIM" != - ] && grep -q 'done yes' <<<"$summary"; then
  "$SIM" explore --config "$CONFIG" --world two-rooms --planner "$PLANNER" --table "$TABLE" --depth-step 2 --threads 1 \
    --no-bound --out "$WORK/sim" --quiet >"$WORK/sim.log" 2>&1
  states=$(grep -o '"states":[0-9]*' "$WORK/sim/report.json" | cut -d: -f2)
  sim_faces=$(grep -o '"observed_faces":[0-9]*' "$WORK/sim/report.json" | cut -d: -f2)
  sim_replans=$(grep -o '"replans":[0-9]*' "$WORK/sim/report.json" | cut -d: -f2)
  faces=$(sed -n 's/.*faces observed \([0-9]*\) of.*/\1/p' <<<"$summary")
  echo "excov-sim explore: $states states, $sim_faces faces, $sim_replans replans"
  check "the simulator's own run: the same states, faces and replans" \
    test "$((steps + 1)) $faces $replans" = "${states:-x} ${sim_faces:-x} ${sim_replans:-x}"
fi
check "16UC1 millimetres: 10 steps flown" bash -c "[ $MM_RC = 0 ] && grep -q 'steps 10, done no' '$WORK/bridge_mm.log'"
check "TF: 20 steps flown, the odometry run's first 20 states and faces" \
  bash -c "[ $TF_RC = 0 ] && grep -q 'steps 20, done no' '$WORK/bridge_tf.log' &&
    diff <(grep '^state' '$WORK/bridge_tf.log') <(grep '^state' '$WORK/bridge.log' | head -21)"
check "TF: no lookup failed on the good tree" bash -c "! grep -q 'no TF' '$WORK/node_tf.log'"
check "TF: a body frame TF lacks is logged once, naming the frames" \
  test "$(grep -c "no TF from 'map' to 'no_such_body'" "$WORK/node_tfbad.log")" = 1
check "TF: no plan on a failed lookup (no status, the bridge gave up)" \
  bash -c "[ $TFBAD_RC = 1 ] && grep -q 'steps 0, done no, .* 0 statuses' '$WORK/bridge_tfbad.log'"
# Two statuses (JSON) equal but for their timings (the *_ms fields).
same_status() {
  python3 -c 'import json, sys
a, b = ({k: v for k, v in json.loads(x).items() if not k.endswith("_ms")} for x in sys.argv[1:])
sys.exit(a != b)' "$1" "$2" 2>/dev/null
}
final() { sed -n 's/^excov_ros: bag .*: final status //p' "$WORK/$1.log"; }
tf_last=$(grep '^excov_ros_sim_bridge: steps' "$WORK/bridge_tf.log" | grep -o '{"status".*}')
echo "replayed: $(final replay)"
check "bag: the replay exits 0 with the live run's final status (frames, replans, stop, stamp)" \
  bash -c "[ \$(cat '$WORK/replay.rc') = 0 ] && $(declare -f same_status); same_status '$last' '$(final replay)'"
check "bag: the replay refused the bad inputs recorded, each once" \
  bash -c "[ \$(grep -c \"refusing depth encoding 'mono8'\" '$WORK/replay.log') = 1 ] &&
    [ \$(grep -c 'odometry pose that is not finite' '$WORK/replay.log') = 1 ]"
check "bag: the TF run (/tf, /tf_static) replayed with ~use_tf: the live final status" \
  bash -c "[ \$(cat '$WORK/replay_tf.rc') = 0 ] && $(declare -f same_status); same_status '$tf_last' '$(final replay_tf)'"
for b in truncated garbage; do
  check "bag: a $b bag is refused (exit 1), naming the file and rosbag's error" \
    bash -c "[ \$(cat '$WORK/replay_$b.rc') = 1 ] && grep -q 'cannot read the bag $WORK/$b.bag: .' '$WORK/replay_$b.log'"
done
check "no error in the node's log" bash -c "! grep -q 'ERROR\|FATAL' '$WORK/node.log'"
echo "test $(awk -v a="$start" -v b="$end" 'BEGIN {printf "%.0f", b - a}') s"
if [ $fails -ne 0 ]; then
  for f in node bridge node_mm bridge_mm node_tf bridge_tf node_tfbad bridge_tfbad; do echo "--- $f.log"; tail -30 "$WORK/$f.log"; done
fi
echo "$passes passed, $fails failed"
[ $fails -eq 0 ]
