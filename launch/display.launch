<?xml version="1.0"?>
<!-- Show the Puma and the Rochester head in RViz, with sliders for every joint (ROS 1).
       roslaunch puma_head display.launch arm:=puma761 head:=true head_config:=/path/head.yaml
     The sliders move the head by its true angles (reading plus zero, for a calibrated head). -->
<launch>
  <arg name="arm" default="puma761"/>
  <arg name="head" default="true"/>
  <arg name="head_config" default=""/>
  <param name="robot_description"
         command="xacro $(find puma_head)/urdf/puma_head.urdf.xacro arm:=$(arg arm) head:=$(arg head) head_config:=$(arg head_config)"/>
  <node name="joint_state_publisher_gui" pkg="joint_state_publisher_gui" type="joint_state_publisher_gui"/>
  <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher"/>
  <node name="rviz" pkg="rviz" type="rviz" args="-d $(find puma_head)/rviz/puma_head.rviz"/>
</launch>
