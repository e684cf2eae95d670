<?xml version="1.0"?>
<!-- The ROS 1 package of the excov_ros node (docs/ros.md): catkin's
     format 2, so rospack, rosrun and roslaunch find the installed node
     (CMake's install puts the binaries in lib/excov_ros and this file,
     launch/ and rviz/ in share/excov_ros). Built with plain CMake, not
     catkin: build_type cmake. -->
<package format="2">
  <name>excov_ros</name>
  <version>0.2.0</version>
  <description>
    ROS 1 node around excov's OnboardExplorer: depth images, camera_info and
    odometry (or TF) in; the planned exploration and coverage path, the next
    setpoint, a timed trajectory, a status line and markers out. With
    excov_ros_sim_bridge, the simulator's two rooms as a robot.
  </description>
  <maintainer email="maintainers@users.noreply.excov.example">the excov developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>cmake</buildtool_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>
  <depend>rosbag_storage</depend>

  <exec_depend>roslaunch</exec_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
