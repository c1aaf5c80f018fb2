"""Show the Puma and the Rochester head in RViz 2, with sliders for every joint (ROS 2).

    ros2 launch puma_head display.launch.py arm:=puma761 head:=true head_config:=/path/head.yaml

The xacro is expanded here with the arguments. The sliders move the head by its *true* angles
(what a JointState carries); for a calibrated head, a true angle is the encoder reading plus its
zero (puma_head.Robot.head_zeros).
"""

from launch.actions import DeclareLaunchArgument
from launch.substitutions import Command, LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from launch_ros.substitutions import FindPackageShare

from launch import LaunchDescription


def generate_launch_description() -> LaunchDescription:
    share = FindPackageShare("puma_head")
    description = Command(
        [
            "xacro ",
            PathJoinSubstitution([share, "urdf", "puma_head.urdf.xacro"]),
            " arm:=",
            LaunchConfiguration("arm"),
            " head:=",
            LaunchConfiguration("head"),
            " head_config:=",
            LaunchConfiguration("head_config"),
        ]
    )
    return LaunchDescription(
        [
            DeclareLaunchArgument("arm", default_value="puma761", description="puma560 or puma761"),
            DeclareLaunchArgument("head", default_value="true", description="the head on FLANGE"),
            DeclareLaunchArgument(
                "head_config", default_value="", description="a calibrated head YAML"
            ),
            Node(
                package="robot_state_publisher",
                executable="robot_state_publisher",
                parameters=[{"robot_description": ParameterValue(description, value_type=str)}],
            ),
            Node(package="joint_state_publisher_gui", executable="joint_state_publisher_gui"),
            Node(
                package="rviz2",
                executable="rviz2",
                arguments=["-d", PathJoinSubstitution([share, "rviz", "puma_head.rviz"])],
            ),
        ]
    )
