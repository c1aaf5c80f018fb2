<?xml version="1.0"?>
<!-- The Rochester two-camera head alone, rooted at `flange`, for mounting on another arm.
     flange: X right, Y down, Z along the head's view (TR 259 §3.3). SI units. -->
<robot name="rochester_head" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:include filename="rochester_head.xacro"/>
  <xacro:property name="head_config" value="${xacro.load_yaml('config/rochester_head.yaml')}"/>
  <mujoco>
    <compiler fusestatic="false" discardvisual="false" strippath="true"/>
  </mujoco>
  <link name="flange"/>
  <xacro:rochester_head parent="flange" config="${head_config}"/>
</robot>
