"""The ROS 2 adapter: `occupant_node`, the occupant model live on vehicle IMU or acceleration messages."""

from .occupant_node import OccupantNode, main

__all__ = ["OccupantNode", "main"]
