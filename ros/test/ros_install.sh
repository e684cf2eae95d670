#!/usr/bin/env bash
# The catkin-style install of excov_ros, without a GUI or a roscore:
# `cmake --install --component excov_ros` into a temporary prefix installs
# exactly the binaries, package.xml, the launch file, the rviz config and
# catkin's marker; package.xml parses as catkin's format 2 with the message
# packages as dependencies; rospack, rosrun and roslaunch find the
# installed package, node and launch file, and the launch file's arguments
# reach the node's parameters; the rviz config names the node's topics.
#   ros_install.sh BUILD_DIR WORKDIR VERSION
set -u
BUILD=$1 WORK=$2 VERSION=$3
export PATH=/usr/bin:/bin:$PATH  # Debian's ROS Python, not a pyenv python3 first in PATH
if ! command -v rospack >/dev/null || ! command -v roslaunch >/dev/null || ! command -v rosrun >/dev/null; then
  echo "SKIP: rospack, rosrun or roslaunch not found (Debian: ros-core)"
  exit 77
fi
rm -rf "$WORK" && mkdir -p "$WORK/ros"
P=$WORK/prefix
export ROS_HOME=$WORK/ros ROS_LOG_DIR=$WORK/ros/log ROS_PACKAGE_PATH=$P/share CMAKE_PREFIX_PATH=$P

fails=0 passes=0
check() {  # name, then a command that succeeds when the check passes
  local name=$1; shift
  if "$@"; then passes=$((passes + 1)); echo "ok   $name"; else fails=$((fails + 1)); echo "FAIL $name"; fi
}
skip() { echo "skip $1"; }

cmake --install "$BUILD" --component excov_ros --prefix "$P" >"$WORK/install.log" 2>&1
check "cmake --install --component excov_ros succeeds" test $? = 0
(cd "$P" && find . -type f | sort) >"$WORK/files.txt"
cat "$WORK/files.txt"
check "it installs exactly the binaries, package.xml, launch, rviz and .catkin" diff "$WORK/files.txt" - <<'LIST'
./.catkin
./lib/excov_ros/excov_ros
./lib/excov_ros/excov_ros_sim_bridge
./share/excov_ros/launch/excov_ros.launch
./share/excov_ros/package.xml
./share/excov_ros/rviz/excov.rviz
LIST
check "the binaries are executable" test -x "$P/lib/excov_ros/excov_ros" -a -x "$P/lib/excov_ros/excov_ros_sim_bridge"

if command -v xmllint >/dev/null; then
  check "xmllint: package.xml and the launch file are well-formed XML" \
    xmllint --noout "$P/share/excov_ros/package.xml" "$P/share/excov_ros/launch/excov_ros.launch"
else
  skip "xmllint not found (Debian: libxml2-utils): package.xml and the launch file not checked as XML"
fi
if python3 -c 'import catkin_pkg' 2>/dev/null; then
  check "catkin_pkg: format 2, excov_ros $VERSION, BSD-3-Clause, the message packages as dependencies" \
    python3 - "$P/share/excov_ros" "$VERSION" <<'PY'
import sys
from catkin_pkg.package import parse_package
p = parse_package(sys.argv[1])
p.validate()
deps = sorted(d.name for d in p.build_depends)
want = sorted(["roscpp", "std_msgs", "sensor_msgs", "nav_msgs", "geometry_msgs", "trajectory_msgs",
               "visualization_msgs", "tf2_ros", "tf2_msgs", "rosbag_storage"])
got = (p.package_format, p.name, p.version, [str(l) for l in p.licenses], deps, sorted(d.name for d in p.exec_depends))
expected = (2, "excov_ros", sys.argv[2], ["BSD-3-Clause"], want, sorted(want + ["roslaunch"]))
print(got if got != expected else "", end="")
sys.exit(got != expected)
PY
else
  skip "catkin_pkg not found (Debian: python3-catkin-pkg): package.xml not parsed"
fi

check "rospack finds the installed package" test "$(rospack find excov_ros 2>&1)" = "$P/share/excov_ros"
check "rosrun finds the installed node in lib/excov_ros" \
  test "$(rosrun --prefix echo excov_ros excov_ros 2>&1)" = "$P/lib/excov_ros/excov_ros"
ARGS=(table:=/t/ref.excov "volume:=0 0 0 10 4 2" planner:=tour use_tf:=true frame_id:=world body_frame:=body)
check "roslaunch --nodes: the node of the launch file" \
  test "$(roslaunch --nodes excov_ros excov_ros.launch "${ARGS[@]}" 2>&1)" = /excov_ros
check "roslaunch --args: the installed binary with the input remappings" \
  bash -c "roslaunch --args /excov_ros excov_ros excov_ros.launch ${ARGS[*]@Q} depth:=/cam/depth 2>&1 |
    grep -q '^ROS_MASTER_URI=[^ ]* $P/lib/excov_ros/excov_ros depth:=/cam/depth camera_info:=camera_info odom:=odom __name:=excov_ros\$'"
roslaunch --dump-params excov_ros excov_ros.launch "${ARGS[@]}" >"$WORK/params.yaml" 2>&1
check "roslaunch --dump-params: the arguments reach the node's parameters" \
  python3 - "$WORK/params.yaml" <<'PY'
import sys, yaml
p = yaml.safe_load(open(sys.argv[1]))
want = {"/excov_ros/table": "/t/ref.excov", "/excov_ros/volume": "0 0 0 10 4 2", "/excov_ros/planner": "tour",
        "/excov_ros/use_tf": True, "/excov_ros/frame_id": "world", "/excov_ros/body_frame": "body"}
sys.exit(p != want)
PY
# rviz itself need not be installed: the launch configuration, not its command line.
check "roslaunch rviz:=true: an rviz node on the installed config" \
  python3 - "$P/share/excov_ros" "${ARGS[@]}" rviz:=true <<'PY'
import sys, roslaunch.config
share = sys.argv[1]
c = roslaunch.config.load_config_default([(share + "/launch/excov_ros.launch", sys.argv[2:])], None)
nodes = sorted((n.package, n.type, n.args) for n in c.nodes)
sys.exit(nodes != [("excov_ros", "excov_ros", ""), ("rviz", "rviz", "-d " + share + "/rviz/excov.rviz")])
PY
check "roslaunch without rviz:=true: the node alone" \
  test "$(roslaunch --nodes excov_ros excov_ros.launch "${ARGS[@]}" rviz:=false 2>&1)" = /excov_ros
check "the rviz config: fixed frame map; Path, Pose and MarkerArray on the node's topics" \
  python3 - "$P/share/excov_ros/rviz/excov.rviz" <<'PY'
import sys, yaml
v = yaml.safe_load(open(sys.argv[1]))["Visualization Manager"]
shown = {(d["Class"], d.get("Topic", d.get("Marker Topic"))) for d in v["Displays"] if d["Class"] != "rviz/Grid"}
sys.exit(not (v["Global Options"]["Fixed Frame"] == "map" and shown == {
    ("rviz/Path", "/excov_ros/path"), ("rviz/Pose", "/excov_ros/setpoint"), ("rviz/MarkerArray", "/excov_ros/markers")}))
PY
echo "$passes passed, $fails failed"
[ $fails -eq 0 ]
