<!-- EuRoC as part of a robot's REP 105 tf tree: map -> odom -> imu_link -> base_link.
     The estimator sends odom -> imu_link (and its odometry: frame odom, child imu_link, twist in
     imu_link) and imu_link -> vins_camera; a static transform places base_link on the IMU; the
     pose graph sends map -> odom (the loop closure's drift correction) and its loop-corrected
     outputs in map. Frames come from the config's *_frame_id keys
     (config/euroc/euroc_rep105_config.yaml).
     roslaunch vins_estimator euroc_rep105.launch [base_link_in_imu:="x y z qx qy qz qw"] ;
     then rosbag play <bag> -->
<launch>
  <arg name="config_path" default="$(find vins_mono)/config/euroc/euroc_rep105_config.yaml"/>
  <arg name="pose_graph" default="true"/>
  <!-- The pose of base_link in the IMU frame (m, quaternion): the vehicle's own geometry. EuRoC's
       MAV body frame is its IMU, hence the identity. -->
  <arg name="base_link_in_imu" default="0 0 0 0 0 0 1"/>
  <!-- The config's body_frame_id. -->
  <arg name="imu_frame" default="imu_link"/>
  <include file="$(find vins_estimator)/launch/euroc.launch">
    <arg name="config_path" value="$(arg config_path)"/>
    <arg name="pose_graph" value="$(arg pose_graph)"/>
  </include>
  <node pkg="tf2_ros" type="static_transform_publisher" name="imu_link_to_base_link"
        args="$(arg base_link_in_imu) $(arg imu_frame) base_link"/>
</launch>
