<!-- A whole simulated flight through ROS topics: saga_sim_node (map, camera, quadrotor) and
     saga_node (the planner), optionally RViz and a bag of the flight.
       scripts/roslaunch.sh sim.launch planner:=saga speed:=2 seed:=7 rviz:=true bag:=/tmp/flight.bag -->
<launch>
  <arg name="planner" default="saga"/>          <!-- any name saga eval takes: saga, saga+check, yopo, ego-planner, ... -->
  <arg name="speed" default="2.0"/>             <!-- m/s -->
  <arg name="generator" default="pillars"/>
  <arg name="seed" default="7"/>
  <arg name="world_frame" default="enu"/>       <!-- enu, nwu or ned: the odometry's and commands' frame -->
  <arg name="depth_encoding" default="32FC1"/>  <!-- or 16UC1 (mm) -->
  <arg name="config" default=""/>               <!-- a YAML file over configs/default.yaml -->
  <arg name="ns" default="saga"/>
  <arg name="rviz" default="false"/>
  <arg name="bag" default=""/>                  <!-- an absolute path: record the flight's topics -->

  <group ns="$(arg ns)">
    <node pkg="saga_ros" type="saga_sim_node" name="sim" output="screen">
      <param name="generator" value="$(arg generator)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="max_speed" value="$(arg speed)"/>
      <param name="world_frame" value="$(arg world_frame)"/>
      <param name="depth_encoding" value="$(arg depth_encoding)"/>
      <param name="config" value="$(arg config)"/>
    </node>
    <node pkg="saga_ros" type="saga_node" name="planner" output="screen">
      <param name="planner" value="$(arg planner)"/>
      <param name="max_speed" value="$(arg speed)"/>
      <param name="world_frame" value="$(arg world_frame)"/>
      <param name="config" value="$(arg config)"/>
    </node>
    <node if="$(eval bag != '')" pkg="rosbag" type="record" name="record"
          args="-O $(arg bag) depth odom goal position_cmd path candidates status sim_status"/>
    <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find saga_ros)/rviz/saga.rviz"/>
  </group>
</launch>
