"""A configured node's state: what `OccupantCore.configure()` builds from the settings.

The live model (`live.LiveModel`, over the settings' Stepper), its outputs and
their plan (`publishing.Outputs`), the forecaster, `err_command` and
`~/reset`. A parameter change goes through `apply`; `destroy` releases it all
(the unconfigured state).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rclpy.node import Node
from std_msgs.msg import Bool
from std_srvs.srv import Trigger

import occupant_ros.topics as topics

from ..model import Stepper
from . import _live as live
from . import _parameters as P
from ._forecaster import Forecaster
from ._publishing import OUTPUT_QOS, Outputs


def sets_file_text(identity: tuple[str, str]) -> str:
    return f"parameter sets from {identity[0]} (sha256 {identity[1]})"


class Configured:
    """The model, outputs, forecaster, subscription and service of a configured node.

    on_err, on_reset: the callbacks of `err_command` and `~/reset`; now_ns: the node clock's time [ns].
    """

    def __init__(self, node: Node, s: P.NodeSettings, stepper: Stepper, on_err: Callable[[Bool], None],
                 on_reset: Callable[[Any, Any], Any], now_ns: Callable[[], int]) -> None:
        self.node = node
        self.outputs = Outputs(node, s, stepper)
        self._err_sub = node.create_subscription(Bool, "err_command", on_err, 10)
        self._reset_srv = node.create_service(Trigger, "~/reset", on_reset)
        self.live = live.LiveModel(stepper, s.input, s.max_input_gap, s.max_time_jump_back, s.validity_acceleration)
        self.live.set_mounting(s.mounting_rpy)
        self.forecaster = Forecaster(node, OUTPUT_QOS, bool(s.family), now_ns) if s.forecast_enabled else None
        self.last_forecast_ns: int | None = None
        self.outputs.bind(self.live, s)
        self.sets_file = P.sets_file_identity(s)

    def start_forecasts(self) -> None:
        if self.forecaster is not None:
            self.last_forecast_ns = None
            self.forecaster.start()

    def stop_forecasts(self) -> None:
        if self.forecaster is not None:
            self.forecaster.stop()

    def offer_forecast(self, s: P.NodeSettings, t_ns: int) -> None:
        """A forecast from the sample at t_ns when one is due: a copy of the state, or a skip, never a wait."""
        fc = self.forecaster
        if fc is not None and topics.due(s.forecast_rate_hz, self.last_forecast_ns, t_ns):
            self.last_forecast_ns = t_ns
            fc.offer(self.live.stepper, t_ns, s)

    def apply(self, new: P.NodeSettings, old: P.NodeSettings, stepper: Stepper | None, structural: list[str]) -> None:
        """A validated parameter change: stepper, the new model if a structural one (state reset), else None."""
        lm = self.live
        lm.set_mounting(new.mounting_rpy)
        lm.gate.set_limits(new.max_input_gap, new.max_time_jump_back)
        lm.loss.max_gap_ns = lm.gate.max_gap_ns
        lm.validity_acceleration = new.validity_acceleration
        self.outputs.update(new, old, stepper)
        log = self.node.get_logger()
        if stepper is not None:
            lm.replace_stepper(stepper, ", ".join(structural))
            self.sets_file = P.sets_file_identity(new)
            log.info(f"parameter change ({', '.join(structural)}): new model sets {','.join(new.set_names)} "
                     f"({sets_file_text(self.sets_file)}); state reset to the initial posture")
        else:
            changed = P.changed(old, new)
            if changed:
                log.info(f"parameters changed: {', '.join(changed)}")
        self.outputs.bind(lm, new)

    def destroy(self) -> None:
        node = self.node
        self.outputs.destroy()
        if self.forecaster is not None:
            self.forecaster.destroy()
            self.forecaster = None
        node.destroy_subscription(self._err_sub)
        node.destroy_service(self._reset_srv)
