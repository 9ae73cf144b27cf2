"""The ROS 2 adapter: `occupant_node` and its managed variant, the occupant model live on vehicle IMU or acceleration."""

from ._lifecycle_node import OccupantLifecycleNode
from ._lifecycle_node import main as lifecycle_main
from ._occupant_node import OccupantCore, OccupantNode, main

__all__ = ["OccupantCore", "OccupantNode", "OccupantLifecycleNode", "main", "lifecycle_main"]
