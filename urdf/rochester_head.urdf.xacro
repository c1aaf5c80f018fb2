<?xml version="1.0"?>
<!-- The Rochester two-camera head alone, rooted at `flange`, for mounting on another arm.
     flange - X right, Y down, Z along the head's view (TR 259 §3.3). SI units. -->
<robot name="rochester_head" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:include filename="rochester_head.xacro"/>
  <mujoco>
    <compiler fusestatic="false" discardvisual="false" strippath="true"/>
  </mujoco>
  <!-- the root, so no inertial (KDL refuses to give a root link an inertia) -->
  <link name="flange"/>
  <xacro:rochester_head parent="flange">
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </xacro:rochester_head>
</robot>
