<?xml version="1.0"?>
<package format="2">
  <name>benchmark_publisher</name>
  <version>0.1.0</version>
  <description>Publishes the ground truth of a sequence (EuRoC state_groundtruth CSV or TUM text)
    in the estimator's world frame while a bag plays: aligned (yaw + translation, or full 6-DOF)
    to the first estimated poses, at the estimator's odometry stamps. A ROS-free core library
    (benchmark_publisher_core) plus a thin roscpp node.</description>
  <maintainer email="vins@example.com">VINS reimplementation team</maintainer>
  <license>GPLv3</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>camera_model</depend>
  <build_depend>eigen</build_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>rosunit</test_depend>
</package>
