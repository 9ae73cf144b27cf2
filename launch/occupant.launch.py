"""occupant_node with the package's parameters file; namespace, parameters file and input remaps as arguments.

ros2 launch occupant_ros occupant.launch.py namespace:=car imu_topic:=/sensors/imu
ros2 launch occupant_ros occupant.launch.py managed:=true   # occupant_lifecycle_node, unconfigured
"""

from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition, UnlessCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import LifecycleNode, Node
from launch_ros.substitutions import FindPackageShare

from launch import LaunchDescription

PACKAGE = "occupant_ros"
EXECUTABLES = ("occupant_node", "occupant_lifecycle_node")
PARAMS_FILE = "config/occupant_node.yaml"  # relative to the package's share directory


def generate_launch_description() -> LaunchDescription:
    share = FindPackageShare(PACKAGE)
    args = [
        DeclareLaunchArgument("namespace", default_value="", description="namespace of the node and its topics"),
        DeclareLaunchArgument("params_file", default_value=[share, "/" + PARAMS_FILE],
                              description="parameters file (keyed /**)"),
        DeclareLaunchArgument("imu_topic", default_value="imu", description="sensor_msgs/Imu input topic"),
        DeclareLaunchArgument("accel_topic", default_value="accel", description="AccelStamped input (input:=accel)"),
        DeclareLaunchArgument("err_command_topic", default_value="err_command", description="std_msgs/Bool ERR trigger"),
        DeclareLaunchArgument("use_sim_time", default_value="false", description="follow /clock"),
        DeclareLaunchArgument("managed", default_value="false",
                              description="true: occupant_lifecycle_node (configure and activate it yourself)"),
    ]
    common = dict(
        package=PACKAGE, name="occupant_node", namespace=LaunchConfiguration("namespace"), output="screen",
        parameters=[LaunchConfiguration("params_file"), {"use_sim_time": LaunchConfiguration("use_sim_time")}],
        remappings=[("imu", LaunchConfiguration("imu_topic")), ("accel", LaunchConfiguration("accel_topic")),
                    ("err_command", LaunchConfiguration("err_command_topic"))],
    )
    plain = Node(executable=EXECUTABLES[0], condition=UnlessCondition(LaunchConfiguration("managed")), **common)
    managed = LifecycleNode(executable=EXECUTABLES[1], condition=IfCondition(LaunchConfiguration("managed")),
                            **common)
    return LaunchDescription([*args, plain, managed])

