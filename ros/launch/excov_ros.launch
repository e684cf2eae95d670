<!-- The excov_ros node (docs/ros.md, "Launch and rviz"):
       roslaunch excov_ros excov_ros.launch table:=ref.excov volume:="0 0 0 10 4 2"
     with use_tf:=true for poses from TF, rviz:=true to open
     rviz/excov.rviz, and the input topics remapped by depth:=,
     camera_info:=, odom:=. -->
<launch>
  <arg name="table" doc="the table file (excov-gen) the camera and MAV were made with"/>
  <arg name="volume" doc="the flight volume, metres: xmin ymin zmin xmax ymax zmax"/>
  <arg name="planner" default="coverage" doc="frontier, gain, coverage, nbv or tour"/>
  <arg name="use_tf" default="false" doc="body pose and camera mount from TF instead of odom and the mount parameters"/>
  <arg name="frame_id" default="map" doc="the world frame (REP 105)"/>
  <arg name="body_frame" default="base_link" doc="the body's frame, with use_tf"/>
  <arg name="depth" default="depth"/>
  <arg name="camera_info" default="camera_info"/>
  <arg name="odom" default="odom"/>
  <arg name="rviz" default="false" doc="also start rviz on rviz/excov.rviz"/>

  <node pkg="excov_ros" type="excov_ros" name="excov_ros" output="screen" required="true">
    <param name="table" value="$(arg table)"/>
    <param name="volume" type="str" value="$(arg volume)"/>
    <param name="planner" value="$(arg planner)"/>
    <param name="use_tf" value="$(arg use_tf)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <param name="body_frame" value="$(arg body_frame)"/>
    <remap from="depth" to="$(arg depth)"/>
    <remap from="camera_info" to="$(arg camera_info)"/>
    <remap from="odom" to="$(arg odom)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find excov_ros)/rviz/excov.rviz"/>
</launch>
