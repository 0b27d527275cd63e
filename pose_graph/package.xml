<?xml version="1.0"?>
<package format="2">
  <name>pose_graph</name>
  <version>0.1.0</version>
  <description>Loop closure of VINS-Mono: BRIEF descriptors and a binary bag-of-words vocabulary for
    place recognition, geometric verification of loop candidates, and a 4-DOF (x, y, z, yaw) pose
    graph that removes the drift of the visual-inertial odometry. A ROS-free core library
    (pose_graph_core) plus a thin roscpp node.
  </description>
  <maintainer email="vins@example.com">VINS reimplementation team</maintainer>
  <license>GPLv3</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>tf2_ros</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>cv_bridge</depend>
  <depend>camera_model</depend>
  <!-- pose_graph_offline runs the estimator's offline bag runner -->
  <depend>vins_estimator</depend>
  <build_depend>eigen</build_depend>
  <!-- the node's map services (srv/) -->
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosbag</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>rosunit</test_depend>
</package>
