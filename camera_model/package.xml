<?xml version="1.0"?>
<package format="2">
  <name>camera_model</name>
  <version>0.1.0</version>
  <description>Camera models (pinhole + radtan, Kannala-Brandt fisheye, MEI omnidirectional) in the
    VINS-Mono YAML format, and the typed config-file reader shared by the workspace.</description>
  <maintainer email="vins@example.com">VINS reimplementation team</maintainer>
  <license>GPLv3</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <depend>roscpp</depend>
  <test_depend>rosunit</test_depend>
</package>
