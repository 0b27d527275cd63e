<launch>
  <!-- Publishes the ground truth of a sequence in the estimator's world while a bag plays:
       roslaunch benchmark_publisher publish.launch sequence_name:=MH_01_easy -->
  <arg name="sequence_name" default="MH_01_easy" />
  <!-- EuRoC state_groundtruth CSV or TUM text; when the .csv is absent the node tries .txt.
       Default: where the original keeps it, config/<sequence_name>/data.csv of this package (copy
       the sequence's mav0/state_groundtruth_estimate0/data.csv there), or pass data_path:=. -->
  <arg name="data_path"
       default="$(find benchmark_publisher)/config/$(arg sequence_name)/data.csv" />
  <arg name="config_file" default="$(find benchmark_publisher)/config/benchmark_publisher_config.yaml" />
  <arg name="odometry_topic" default="/vins_estimator/odometry" />

  <node name="benchmark_publisher" pkg="benchmark_publisher" type="benchmark_publisher"
        output="screen">
    <param name="data_path" type="string" value="$(arg data_path)" />
    <param name="config_file" type="string" value="$(arg config_file)" />
    <remap from="~estimated_odometry" to="$(arg odometry_topic)" />
  </node>
</launch>
