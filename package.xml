<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- A ROS 2 package (ament_cmake) - with this checkout in a workspace's src/, `colcon build`
     installs urdf/, launch/ and rviz/, and `colcon test` runs test/ (xacro and check_urdf for
     every model). Built and tested in CI with Debian's ament and colcon (tests/test_ros.py);
     the ROS 2 runtime (rviz2, launch_ros) is not on that machine. The Python package does not
     need any of it. -->
<package format="3">
  <name>puma_head</name>
  <version>0.2.0</version>
  <description>The Unimation Puma 560/761 and the Rochester two-camera head (TR 259): xacro, URDF, SRDF, launch files and an RViz view.</description>
  <maintainer email="puma-head@users.noreply.github.com">puma-head developers</maintainer>
  <license>BSD-3-Clause</license>
  <url type="website">https://pypi.org/project/puma-head/</url>
  <author>puma-head developers</author>

  <buildtool_depend>ament_cmake</buildtool_depend>

  <exec_depend>xacro</exec_depend>
  <exec_depend>urdf</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>joint_state_publisher_gui</exec_depend>
  <exec_depend condition="$ROS_VERSION == 2">launch</exec_depend>
  <exec_depend condition="$ROS_VERSION == 2">launch_ros</exec_depend>
  <exec_depend condition="$ROS_VERSION == 2">rviz2</exec_depend>
  <exec_depend condition="$ROS_VERSION == 1">rviz</exec_depend>

  <test_depend>ament_cmake_pytest</test_depend>
  <test_depend>liburdfdom-tools</test_depend>
  <test_depend>xacro</test_depend>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
