"""`occupant_lifecycle_node`: occupant_node as a managed (lifecycle) node, for orchestrated bring-up.

The same parameters, topics, services and diagnostics as `occupant_node`,
driven by the lifecycle transitions (lifecycle_msgs/srv/ChangeState on
`~/change_state`):

- configure: read and check the parameters, build the model, create the
  publishers, `err_command` and `~/reset`. A bad value fails the transition
  (the node stays unconfigured; the reason is logged on one line).
- activate: subscribe to the input and start publishing.
- deactivate: unsubscribe; nothing is published while inactive.
- cleanup (and shutdown): release the model and the publishers.
"""

from __future__ import annotations

from typing import Any

from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn

from ..errors import ConfigError, one_line
from .occupant_node import NODE_NAME, USAGE, OccupantCore, run

EXECUTABLE = "occupant_lifecycle_node"


class OccupantLifecycleNode(LifecycleNode):
    """occupant_node under lifecycle control; starts unconfigured."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self.core = OccupantCore(self, strict=False)

    @property
    def fatal_error(self) -> str | None:
        return self.core.fatal_error

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            self.core.configure()
        except ConfigError as exc:
            self.get_logger().error(f"configure refused: {one_line(exc)}")
            return TransitionCallbackReturn.FAILURE
        return super().on_configure(state)

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.core.activate()
        return super().on_activate(state)

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.core.deactivate()
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.core.cleanup()
        return super().on_cleanup(state)

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.core.cleanup()
        return super().on_shutdown(state)

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.core.cleanup()
        return TransitionCallbackReturn.SUCCESS

    def destroy_node(self) -> None:
        self.core.deactivate()  # first: the input thread publishes through this node
        super().destroy_node()


LIFECYCLE_USAGE = USAGE.replace(
    "The occupant model live", "A managed (lifecycle) node, unconfigured at start: configure, then activate.\n\n"
    "The occupant model live", 1)


def main(args: list[str] | None = None) -> None:
    run(EXECUTABLE, LIFECYCLE_USAGE, OccupantLifecycleNode, args)
