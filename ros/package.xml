<?xml version="1.0"?>
<package format="2">
  <name>saga_ros</name>
  <version>0.1.0</version>
  <description>saga's planner (SAGA, SAGA w/o PPE, YOPO, Ego-planner, Fast-planner) and simulator as ROS 1 nodes.</description>
  <maintainer email="saga@localhost">saga developers</maintainer>
  <license>none chosen yet (see the README)</license>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>std_msgs</depend>
  <exec_depend>rosbag</exec_depend>
</package>
