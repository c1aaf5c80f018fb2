<?xml version="1.0"?>
<!-- The Rochester two-camera head alone, rooted at `flange`, for mounting on another arm.
     flange: X right, Y down, Z along the head's view (TR 259 §3.3). SI units. -->
<robot name="rochester_head" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:include filename="rochester_head.xacro"/>
  <mujoco>
    <compiler fusestatic="false" discardvisual="false" strippath="true"/>
  </mujoco>
  <link name="flange">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <xacro:rochester_head parent="flange">
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </xacro:rochester_head>
</robot>
