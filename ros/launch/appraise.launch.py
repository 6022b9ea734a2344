"""Launch `appraise ros` as a ROS 2 node beside a robot's pipeline.

    ros2 launch ros/launch/appraise.launch.py [name:=appraise] [namespace:=]
        [profile:=DIR] [map:=FILE] [tick_rate:=10.0] [use_sim_time:=false]
        [executable:=appraise]

appraise is not an ament package, so the node is started by its executable
(`appraise` on PATH, or `executable:=/path/to/appraise`): launch_ros's
`Node` passes the name, namespace, parameters and remappings as
`--ros-args`, which appraise reads as any ROS 2 node does. Relative and
private (`~/trace`) topics of the mapping resolve in the namespace.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def _node(context):
    value = lambda name: LaunchConfiguration(name).perform(context)
    params = {
        "tick_rate": float(value("tick_rate")),
        "use_sim_time": value("use_sim_time").lower() in ("true", "1", "yes"),
    }
    # Empty: appraise's defaults (the embedded profile, the shipped map).
    for path in ("profile", "map"):
        if value(path):
            params[path] = value(path)
    return [Node(
        executable=value("executable"),
        arguments=["ros"],
        name=value("name"),
        namespace=value("namespace"),
        parameters=[params],
        output="screen",
        # A node that ends is started again, as a robot's nodes are.
        respawn=True,
        respawn_delay=2.0,
    )]


def generate_launch_description():
    defaults = {"executable": "appraise", "name": "appraise", "namespace": "", "profile": "", "map": "",
                "tick_rate": "10.0", "use_sim_time": "false"}
    return LaunchDescription(
        [DeclareLaunchArgument(k, default_value=v) for k, v in defaults.items()] + [OpaqueFunction(function=_node)])
