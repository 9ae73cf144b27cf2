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

A request for a transition that does not start from the current state (an
unknown id or label, activate while unconfigured, configure while active) is
answered with success=false and logged on one line; the state stays as it is.
rclpy's own handler raises on such a request, which ends the node, so the
change_state service takes the request through a check first.
"""

from __future__ import annotations

from typing import Any

from lifecycle_msgs.srv import ChangeState
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn

from ..errors import ConfigError, one_line, quote
from ._entry import USAGE, run
from ._occupant_node import LOG_THROTTLE_S, NODE_NAME, OccupantCore

EXECUTABLE = "occupant_lifecycle_node"


class OccupantLifecycleNode(LifecycleNode):
    """occupant_node under lifecycle control; starts unconfigured."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self._unchecked_change_state = self._service_change_state.callback
        self._service_change_state.callback = self._change_state
        self.core = OccupantCore(self, strict=False)

    def _change_state(self, request: ChangeState.Request, response: ChangeState.Response) -> ChangeState.Response:
        """~/change_state: rclpy's handler for a transition from the current state, else success=false.

        The transition is looked up as rclpy does (by label if one is given, else by id) among
        those that start from the current state. An RCLError of rclpy's handler (a transition
        that rcl refuses after all) is answered the same way instead of ending the node.
        """
        label, tid = request.transition.label, request.transition.id
        state = self._state_machine.current_state[1]
        available = self._state_machine.available_transitions
        if not any((t[1] == label) if label else (t[0] == tid) for t in available):
            what = f"label {quote(label)}" if label else f"id {tid}"
            self._refuse(f"transition {what} does not start from state {state!r} (available: "
                         f"{', '.join(f'{t[1]} {t[0]}' for t in available) or 'none'})")
            response.success = False
            return response
        try:
            return self._unchecked_change_state(request, response)
        except _rclpy.RCLError as exc:
            self._refuse(f"transition from state {state!r} failed: {one_line(exc)}")
            response.success = False
            return response

    def _refuse(self, reason: str) -> None:
        self.get_logger().warning(f"change_state refused: {reason}", throttle_duration_sec=LOG_THROTTLE_S)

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
    # unconfigured at start either way: configure builds the model
    run(EXECUTABLE, LIFECYCLE_USAGE, lambda start: OccupantLifecycleNode(), args)
