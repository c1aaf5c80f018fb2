<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- For a ROS 2 workspace: with this checkout in src/, `colcon build` installs urdf/ so that
     $(find puma_head)/urdf/rochester_head.xacro resolves. Not tested here (no ROS on this
     machine); the Python package does not need it. -->
<package format="3">
  <name>puma_head</name>
  <version>0.2.0</version>
  <description>The Unimation Puma 560/761 and the Rochester two-camera head (TR 259): xacro, URDF, SRDF.</description>
  <maintainer email="puma-head@users.noreply.github.com">puma-head developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <exec_depend>xacro</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
