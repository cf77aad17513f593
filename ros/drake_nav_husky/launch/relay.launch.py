"""ros2 launch drake_nav_husky relay.launch.py [namespace:=a200_0000] [params:=FILE]"""

from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    default_params = str(Path(get_package_share_directory("drake_nav_husky")) / "config"
                         / "relay.yaml")
    return LaunchDescription([
        DeclareLaunchArgument("namespace", default_value="a200_0000",
                              description="the robot's namespace (Clearpath: a200_<serial>)"),
        DeclareLaunchArgument("params", default_value=default_params),
        Node(package="drake_nav_husky", executable="relay", name="drake_nav_husky_relay",
             namespace=LaunchConfiguration("namespace"),
             parameters=[LaunchConfiguration("params")], output="screen"),
    ])
