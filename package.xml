<?xml version="1.0"?>
<package format="2">
  <name>vins_mono</name>
  <version>0.1.0</version>
  <description>
    Monocular visual-inertial state estimator (a from-scratch reimplementation of VINS-Mono).
    This top-level package builds the nested packages camera_model, feature_tracker,
    vins_estimator, pose_graph and benchmark_publisher.
  </description>
  <maintainer email="vins@example.com">VINS reimplementation team</maintainer>
  <license>GPLv3</license>

  <buildtool_depend>catkin</buildtool_depend>

  <!-- What the nested packages need, so rosdep can install it for the whole repository. -->
  <depend>roscpp</depend>
  <depend>rospy</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>cv_bridge</depend>
  <depend>image_transport</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>rosbag</depend>
  <build_depend>eigen</build_depend>
  <build_depend>libceres-dev</build_depend>
  <build_depend>suitesparse</build_depend>
  <exec_depend>rviz</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
</package>
