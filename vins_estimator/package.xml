<?xml version="1.0"?>
<package format="2">
  <name>vins_estimator</name>
  <version>0.1.0</version>
  <description>Sliding-window monocular visual-inertial estimator of VINS-Mono: IMU preintegration,
    IMU / visual / prior factors for Ceres, marginalization (ROS-free core library
    vins_estimator_core), and the ROS node on top of it.</description>
  <maintainer email="vins@example.com">VINS reimplementation team</maintainer>
  <license>GPLv3</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>cv_bridge</depend>
  <depend>camera_model</depend>
  <depend>rosbag</depend>
  <depend>feature_tracker</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <exec_depend>rviz</exec_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>rostest</test_depend>
</package>
