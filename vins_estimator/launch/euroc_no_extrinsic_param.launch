<!-- EuRoC without a known camera-IMU extrinsic (the original's launch of the same name): the
     rotation is calibrated online from the first frames (estimate_extrinsic: 2; rotate the sensor
     about two axes to start), the translation refined with the window. The estimated extrinsic is
     written to extrinsic_parameter.csv in output_path.
     roslaunch vins_estimator euroc_no_extrinsic_param.launch ; then rosbag play <bag> -->
<launch>
  <arg name="pose_graph" default="true"/>
  <include file="$(find vins_estimator)/launch/euroc.launch">
    <arg name="config_path" value="$(find vins_mono)/config/euroc/euroc_config_no_extrinsic.yaml"/>
    <arg name="pose_graph" value="$(arg pose_graph)"/>
  </include>
</launch>
