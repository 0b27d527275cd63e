<?xml version="1.0"?>
<package format="2">
  <name>feature_tracker</name>
  <version>0.1.0</version>
  <description>Visual front end of VINS-Mono: KLT tracking of Shi-Tomasi corners, fundamental-matrix
    RANSAC outlier rejection, undistortion to the normalized plane and rate-limited publishing of
    /feature_tracker/feature. A ROS-free core library (feature_tracker_core) plus a thin roscpp node.
  </description>
  <maintainer email="vins@example.com">VINS reimplementation team</maintainer>
  <license>GPLv3</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>cv_bridge</depend>
  <depend>image_transport</depend>
  <depend>camera_model</depend>
  <depend>diagnostic_updater</depend>
  <build_depend>eigen</build_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosbag</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>rosunit</test_depend>
</package>
