<!-- EuRoC as part of a robot's REP 105 tf tree: map -> odom -> base_link -> vins_camera.
     The estimator sends odom -> base_link (and its odometry: frame odom, child base_link, twist
     in base_link), the pose graph sends map -> odom (the loop closure's drift correction) and its
     loop-corrected outputs in map. Frames come from the config's *_frame_id keys
     (config/euroc/euroc_rep105_config.yaml); base_link is the IMU's frame.
     roslaunch vins_estimator euroc_rep105.launch ; then rosbag play <bag> -->
<launch>
  <arg name="config_path" default="$(find vins_mono)/config/euroc/euroc_rep105_config.yaml"/>
  <arg name="pose_graph" default="true"/>
  <include file="$(find vins_estimator)/launch/euroc.launch">
    <arg name="config_path" value="$(arg config_path)"/>
    <arg name="pose_graph" value="$(arg pose_graph)"/>
  </include>
</launch>
