<!-- rviz with the estimator's displays: roslaunch vins_estimator vins_rviz.launch -->
<launch>
  <node name="rvizvisualisation" pkg="rviz" type="rviz" output="log"
        args="-d $(find vins_mono)/config/vins_rviz_config.rviz"/>
</launch>
