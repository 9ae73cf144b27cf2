"""The ROS 2 adapter: `occupant_node` and its managed variant, the occupant model live on vehicle IMU or acceleration."""

from .lifecycle_node import OccupantLifecycleNode
from .lifecycle_node import main as lifecycle_main
from .occupant_node import OccupantCore, OccupantNode, main

__all__ = ["OccupantCore", "OccupantNode", "OccupantLifecycleNode", "main", "lifecycle_main"]
