<!-- saga_node alone, for a real vehicle: remap its topics to the vehicle's drivers.
       scripts/roslaunch.sh vehicle.launch depth:=/camera/depth/image_rect_raw odom:=/mavros/local_position/odom \
         cmd:=/planning/pos_cmd world_frame:=enu odom_twist_frame:=body camera_pitch_deg:=0
     Topics: depth (sensor_msgs/Image, 16UC1 mm or 32FC1 m, the size of section camera: 160x96
     by default), odom (nav_msgs/Odometry), goal (geometry_msgs/PoseStamped; RViz's 2D Nav Goal
     publishes /move_base_simple/goal, the default here) -> position_cmd
     (quadrotor_msgs/PositionCommand, the MD5 of Ego-planner's and Fast-planner's controllers),
     path, candidates, status. -->
<launch>
  <arg name="planner" default="saga"/>
  <arg name="speed" default="2.0"/>
  <arg name="config" default=""/>
  <arg name="depth" default="depth"/>
  <arg name="odom" default="odom"/>
  <arg name="goal" default="/move_base_simple/goal"/>
  <arg name="cmd" default="position_cmd"/>
  <arg name="world_frame" default="enu"/>        <!-- the odometry's world frame: enu, nwu or ned -->
  <arg name="odom_twist_frame" default="world"/> <!-- world (as Ego-planner reads it) or body (REP 105) -->
  <arg name="camera_pitch_deg" default="0.0"/>   <!-- nose-up positive -->
  <arg name="camera_offset" default="[0.0, 0.0, 0.0]"/>  <!-- camera centre in the body frame, m -->
  <arg name="stale_timeout" default="0.2"/>      <!-- s: older depth or odometry brakes the vehicle -->

  <node pkg="saga_ros" type="saga_node" name="saga_planner" output="screen">
    <param name="planner" value="$(arg planner)"/>
    <param name="max_speed" value="$(arg speed)"/>
    <param name="config" value="$(arg config)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="odom_twist_frame" value="$(arg odom_twist_frame)"/>
    <param name="camera_pitch_deg" value="$(arg camera_pitch_deg)"/>
    <rosparam param="camera_offset" subst_value="true">$(arg camera_offset)</rosparam>
    <param name="stale_timeout" value="$(arg stale_timeout)"/>
    <remap from="depth" to="$(arg depth)"/>
    <remap from="odom" to="$(arg odom)"/>
    <remap from="goal" to="$(arg goal)"/>
    <remap from="position_cmd" to="$(arg cmd)"/>
  </node>
</launch>
