<!-- Visual-inertial odometry on EuRoC data (bags or live): feature tracker + estimator + pose graph.
     roslaunch vins_estimator euroc.launch [config_path:=...] ; then rosbag play <bag> -->
<launch>
  <!-- The package vins_mono is the repository root in a source/devel space and share/vins_mono
       (config/ and support_files/ installed there) in an install space. -->
  <arg name="config_path" default="$(find vins_mono)/config/euroc/euroc_config.yaml"/>
  <!-- Folder holding config/ (fisheye mask) and support_files/ (the pose graph's vocabulary). -->
  <arg name="vins_path" default="$(find vins_mono)/"/>
  <!-- false: visual-inertial odometry only (no loop closure node). -->
  <arg name="pose_graph" default="true"/>

  <node name="feature_tracker" pkg="feature_tracker" type="feature_tracker" output="log">
    <param name="config_file" type="string" value="$(arg config_path)"/>
    <param name="vins_folder" type="string" value="$(arg vins_path)"/>
  </node>

  <node name="vins_estimator" pkg="vins_estimator" type="vins_estimator" output="screen">
    <param name="config_file" type="string" value="$(arg config_path)"/>
    <param name="vins_folder" type="string" value="$(arg vins_path)"/>
  </node>

  <!-- Loop closure and the 4-DOF pose graph (the original's parameters). -->
  <node if="$(arg pose_graph)" name="pose_graph" pkg="pose_graph" type="pose_graph_node"
        output="screen">
    <param name="config_file" type="string" value="$(arg config_path)"/>
    <param name="vins_folder" type="string" value="$(arg vins_path)"/>
    <param name="visualization_shift_x" type="int" value="0"/>
    <param name="visualization_shift_y" type="int" value="0"/>
    <param name="skip_cnt" type="int" value="0"/>
    <param name="skip_dis" type="double" value="0"/>
  </node>
</launch>
