"""`occupant_node`: the occupant model live on vehicle IMU (or acceleration) messages.

Thin adapter: `parameters` turns parameters into a Stepper; `live` takes every
input message through the compiled rules of `conversion`, `loss`, `gate` and its
own, steps the model and counts, one compiled call per message;
`sample_path` fills the outputs; `messages` and `diagnostics` build the
outputs, and `input_thread` serves the input topic from a thread of its own.
`configured` holds what configure builds (the live model, `publishing`'s
outputs, the forecaster, the reset service), `entry` the command line and the
exit status. `OccupantCore`, here, holds the parameters, the input and the
1 Hz diagnostics for both the plain node here and the managed one in
`lifecycle_node`. See docs/node.md.
"""

from __future__ import annotations

import threading
import time
import traceback
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import AccelStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, qos_profile_sensor_data
from rclpy.time import Time
from sensor_msgs.msg import Imu
from std_msgs.msg import Bool
from std_srvs.srv import Trigger

import occupant_ros.topics as topics

from ..errors import ConfigError, OccupantError, one_line
from ..model import Out, Stepper
from . import _conversion as conversion
from . import _diagnostics as diagnostics
from . import _gate as gate
from . import _live as live
from . import _parameters as P
from . import _serialized as serialized
from ._configured import Configured, sets_file_text
from ._entry import COMPILING, USAGE, parse_command_line, run
from ._forecaster import Forecaster
from ._input_thread import InputThread
from ._publishing import OUTPUT_QOS

NODE_NAME = topics.NODE_NAME
# Inputs: best effort like any sensor stream, but 1000 deep = 1 s at 1 kHz, so a
# burst (the input thread held up: a family change, a machine stall) is buffered, not dropped.
INPUT_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1000,
    reliability=qos_profile_sensor_data.reliability, durability=qos_profile_sensor_data.durability,
)
DIAGNOSTICS_PERIOD_NS = 1_000_000_000  # on the node clock
# A repeated warning (a reset storm, a stream of refused changes) is logged at most this often
# per call site; every event is still counted in the diagnostics.
LOG_THROTTLE_S = 1.0
# publication_sequence_numbers from here on are not used (rmw's UINT64_MAX: the middleware numbers nothing);
# the loss count then goes by the stamps
SEQUENCE_NUMBER_LIMIT = 1 << 63


class OccupantCore:
    """The occupant model on a node: parameters, input, diagnostics; `state` (configured.Configured) the rest.

    `node` is an rclpy Node (or LifecycleNode). Life cycle: construct (declares
    and checks the parameters), `configure()` (model and outputs), `activate()`
    (input thread), `deactivate()`, `cleanup()`. The plain node runs all of it
    at once; the managed node maps the lifecycle transitions onto them.
    """

    def __init__(self, node: Node, strict: bool = True) -> None:
        """strict: bad parameter values raise ConfigError; else `settings` is None until they are fixed."""
        self.node = node
        self.fatal_error: str | None = None
        # the input thread and the executor's callbacks share the model and the publishers
        self._lock = threading.Lock()
        self._candidate: tuple[P.NodeSettings, Stepper | None, list[str]] | None = None
        self.state: Configured | None = None
        self._input: InputThread | None = None
        # the node's clock lives as long as the node (destroy_node leaves it): no in-use guard per reading
        self._get_now = node.get_clock().handle.get_now
        self._drain_now_ns: int | None = None  # the last sample's clock reading, for _between_samples
        self._last_report: Time | None = None  # the diagnostics window's start
        self._next_report_ns = 0
        self.settings: P.NodeSettings | None = None
        try:
            self._declare()
            values = {name: node.get_parameter(name).value for name in P.SPEC_BY_NAME}
            self.settings = P.settings_from_values(values)
        except ConfigError as exc:
            if strict:
                raise ConfigError(one_line(exc)) from None
            node.get_logger().error(f"parameters: {one_line(exc)} (configure refuses until fixed)")
        except (OccupantError, ParameterException, ValueError, TypeError) as exc:
            # a bad start-up parameter (file or command line): one line, then main() exits 2
            raise ConfigError(one_line(exc)) from None
        node.add_on_set_parameters_callback(self._validate_parameters)
        node.add_post_set_parameters_callback(self._apply_parameters)

    # -- set-up ------------------------------------------------------------
    def _declare(self) -> None:
        node = self.node
        # integers given for doubles become doubles, at start-up and at run time
        node.add_pre_set_parameters_callback(P.numbers_as_doubles)
        for name, default, desc in P.parameter_items():
            if name == "family":
                # an empty default cannot carry the array type; declare the type, then the value
                p = node.declare_parameter(name, Parameter.Type.STRING_ARRAY, desc)
                if p.value is None:
                    node.set_parameters([Parameter(name, Parameter.Type.STRING_ARRAY, [])])
            else:
                p = node.declare_parameter(name, default, desc)
                if P.numbers_as_doubles([p])[0] is not p:
                    node.set_parameters([p])  # the pre-set callback stores it as a double

    @property
    def configured(self) -> bool:
        return self.state is not None

    @property
    def live(self) -> live.LiveModel | None:
        return None if self.state is None else self.state.live

    @property
    def _forecaster(self) -> Forecaster | None:
        return None if self.state is None else self.state.forecaster

    def configure(self) -> None:
        """Build the model and the outputs from the current parameters. Raises ConfigError (nothing kept)."""
        node, s = self.node, self.settings
        if s is None:
            values = {name: node.get_parameter(name).value for name in P.SPEC_BY_NAME}
            s = P.settings_from_values(values)
        try:
            stepper = P.build_stepper(s)
        except (OccupantError, ValueError, TypeError) as exc:
            raise ConfigError(one_line(exc)) from None
        self.settings = s
        self._drain_now_ns = None
        self.state = Configured(node, s, stepper, self._on_err, self._on_reset, self._now_ns)
        node.get_logger().info(
            f"model {s.model}, sets {','.join(s.set_names)}, {s.occupant}/{s.drive}, belt {s.belt}, input {s.input}, "
            f"{sets_file_text(self.state.sets_file)}")

    def activate(self) -> None:
        """Start taking input (and so publishing); the diagnostics window starts now."""
        if self._input is not None:
            return
        assert self.state is not None and self.settings is not None
        self._last_report = self.node.get_clock().now()
        self._next_report_ns = self._last_report.nanoseconds + DIAGNOSTICS_PERIOD_NS
        msg_type, topic = (Imu, "imu") if self.settings.input == "imu" else (AccelStamped, "accel")
        # last, so no message is handled before the node is complete
        self._input = InputThread(self.node, msg_type, topic, INPUT_QOS, self._on_input, self._lock,
                                  self._input_failed, with_info=True, idle=self._between_samples, raw=True)
        self.state.start_forecasts()

    def deactivate(self) -> None:
        """Stop taking input: nothing is published until activate()."""
        if self._input is not None:
            self._input.destroy()  # joins the thread, which publishes through this node
            self._input = None
        if self.state is not None:
            self.state.stop_forecasts()  # after the input thread: nothing offers a forecast any more

    def cleanup(self) -> None:
        """Release the model and the outputs (back to the unconfigured state)."""
        self.deactivate()
        with self._lock:
            if self.state is not None:
                self.state.destroy()
            self.state = None

    # -- inputs (input thread, holding self._lock) ------------------------------
    def _input_failed(self, exc: BaseException) -> None:
        """An exception in the input handling is a bug: log it and stop the node (main exits 1)."""
        self.fatal_error = f"{type(exc).__name__}: {exc}"
        self.node.get_logger().fatal("input handling failed, stopping: " + "".join(
            traceback.format_exception(type(exc), exc, exc.__traceback__)).strip())
        self.node.context.try_shutdown()

    def _on_input(self, msg: bytes, info: dict[str, Any]) -> None:
        """One serialized Imu or AccelStamped message (the `input` parameter says which).

        One compiled call reads, counts, gates, steps and fills the outputs (`live.sample_bytes`);
        what is not OK continues in `_settle`.
        """
        t0 = time.perf_counter()
        st = self.state
        assert st is not None
        lm = st.live
        seq = info.get("publication_sequence_number")
        if seq is None or seq >= SEQUENCE_NUMBER_LIMIT:
            seq = -1
        done = lm.from_bytes(msg, seq)
        if done == live.OK:
            self._publish(st, int(lm.ints[live.Live.STAMP_NS]), t0)
            return
        self._settle(st, done, msg, seq, t0)

    def _settle(self, st: Configured, done: int, msg: bytes, seq: int, t0: float) -> None:
        """Bytes the reader does not take go through rclpy and the same rules; restarts, rejections and
        divergence are counted (LiveModel.settle) and logged."""
        lm = st.live
        if done == live.NOT_READ:
            done = lm.decoded(msg, seq)
        done = lm.settle(done)
        t_ns = int(lm.ints[live.Live.PENDING_NS])
        if lm.restarted is not None:
            self.node.get_logger().warning(
                f"{lm.restarted}: model reset to the initial posture at stamp {t_ns} ns "
                f"(at most one such line per {LOG_THROTTLE_S:g} s; all counted in the diagnostics)",
                throttle_duration_sec=LOG_THROTTLE_S)
        if done == live.OK:
            self._publish(st, t_ns, t0)
        elif done == live.DIVERGED:
            self._log_diverged(t_ns)

    def _on_err(self, msg: Bool) -> None:
        with self._lock:
            if self.state is not None:
                self.state.live.set_err(bool(msg.data))

    def _log_diverged(self, t_ns: int) -> None:
        self.node.get_logger().error(f"model state diverged at stamp {t_ns} ns: reset to the initial posture",
                                     throttle_duration_sec=LOG_THROTTLE_S)

    def _publish(self, st: Configured, t_ns: int, t0: float) -> None:
        """Publish the filled outputs of the sample at t_ns (t0: perf_counter when its handling began)."""
        s, lm, out = self.settings, st.live, st.outputs
        assert s is not None
        out.publish_sample(s, t_ns)
        # stamp-to-publish of the displacements on the node clock (sim time when use_sim_time);
        # processing (CPU clock) also covers the markers
        w = lm.window
        now = self._drain_now_ns = self._now_ns()
        w.latency_s.append((now - t_ns) / conversion.NS_PER_S)
        out.publish_markers(s, t_ns, lm.rows)
        st.offer_forecast(s, t_ns)
        w.processing_s.append(time.perf_counter() - t0)

    def _now_ns(self) -> int:
        """The node clock's time [ns] (ROS time: /clock with use_sim_time), without a Time object."""
        return int(self._get_now().nanoseconds)

    # -- service and diagnostics ----------------------------------------------
    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self._lock:
            if self.state is not None:
                self.state.live.restart(gate.RESTART_SERVICE)
                self.state.live.window.messages.append("reset service: state reset")
        self.node.get_logger().info("reset service: model back to the initial posture",
                                    throttle_duration_sec=LOG_THROTTLE_S)
        response.success = True
        response.message = "model reset to the initial posture; the next sample starts a new time axis"
        return response

    def _between_samples(self) -> None:
        """Input thread, between samples: the 1 Hz diagnostics, due on the node clock (sim time with use_sim_time).

        Here rather than on an executor timer: building the report is ~0.3-1 ms of
        Python, which in another thread would share the GIL with the next sample.
        """
        # after every drain of the input queue: the last sample's reading, µs old, else the clock's
        n, self._drain_now_ns = self._drain_now_ns, None
        if n is None:
            n = self._now_ns()
        due = self._next_report_ns
        if n < due - DIAGNOSTICS_PERIOD_NS or n >= due + DIAGNOSTICS_PERIOD_NS:
            # the clock jumped (sim time starting, a looping recording): re-phase as an rcl timer
            # does; the window goes on and is reported a period from now
            self._next_report_ns = n + DIAGNOSTICS_PERIOD_NS
            return
        if n < due:
            return
        self._next_report_ns = due + DIAGNOSTICS_PERIOD_NS
        self._report()

    def _report(self) -> None:
        node, s, st, inp, last_report = self.node, self.settings, self.state, self._input, self._last_report
        assert s is not None and st is not None and inp is not None and last_report is not None
        lm = st.live
        now = node.get_clock().now()
        period = (now - last_report).nanoseconds / conversion.NS_PER_S
        self._last_report = now
        w = lm.take_window()
        last = lm.last
        ctx = diagnostics.ReportContext(
            name=f"{node.get_fully_qualified_name().lstrip('/')}: occupant model",
            hardware_id=node.get_fully_qualified_name(), period_s=period,
            set_names=s.set_names, belt=s.belt,
            diverged=lm.diverged_since_report,
            locked=None if last is None else [r[Out.LOCKED] != 0.0 for r in last],
            err_force=None if last is None else [r[Out.ERR_FORCE] for r in last],
            err_signal=lm.err_signal, total_rejected=lm.total_rejected,
            total_restarts=lm.total_restarts, validity_acceleration=s.validity_acceleration,
            input_topic=inp.topic_name, input_publishers=inp.publisher_count,
            total_lost=lm.total_lost, max_input_loss=s.max_input_loss, max_latency_p99=s.max_latency_p99,
            extra=() if st.forecaster is None else tuple(st.forecaster.take_window().items()),
            sets_file=st.sets_file,
        )
        lm.diverged_since_report = False
        arr = DiagnosticArray()
        arr.header.stamp = now.to_msg()
        status = diagnostics.diagnostic_status(w, ctx)
        arr.status = [status]
        st.outputs.diagnostics(serialized.serialize(arr, check=False))
        if status.level != status.OK:
            node.get_logger().warning(f"diagnostics: {status.message}", throttle_duration_sec=10 * LOG_THROTTLE_S)

    # -- parameters -------------------------------------------------------------
    def _validate_parameters(self, params: list[Parameter]) -> SetParametersResult:
        """Build the candidate settings and Stepper; refuse (nothing changes) if either fails."""
        try:
            if self.settings is None:  # unconfigured with bad start-up values: check them all
                values = {n: self.node.get_parameter(n).value for n in P.SPEC_BY_NAME}
                new = P.settings_from_values({**values, **{p.name: p.value for p in params}})
            else:
                new = P.settings_from_values({p.name: p.value for p in params}, base=self.settings)
            structural = P.structural_change(self.settings, new) if self.settings is not None else []
            stepper = P.build_stepper(new) if structural and self.configured else None
            if not self.configured:
                P.build_configs(new)  # names and values the model refuses; the Stepper waits for configure
        except (OccupantError, ValueError, TypeError) as exc:
            self._candidate = None
            reason = one_line(exc)
            self.node.get_logger().warning(f"parameter change refused: {reason}",
                                           throttle_duration_sec=LOG_THROTTLE_S)
            return SetParametersResult(successful=False, reason=reason)
        self._candidate = (new, stepper, structural)
        return SetParametersResult(successful=True)

    def _apply_parameters(self, params: list[Parameter]) -> None:
        """Called by rclpy after the values are stored: swap the validated candidate in."""
        with self._lock:
            self._swap_in_candidate()

    def _swap_in_candidate(self) -> None:
        if self._candidate is None:
            return
        new, stepper, structural = self._candidate
        self._candidate = None
        old = self.settings
        self.settings = new
        if self.state is None or old is None:
            return  # unconfigured: configure() builds from these
        self.state.apply(new, old, stepper, structural)


class OccupantNode(Node):
    """Subscribes imu|accel and err_command; publishes displacements, positions, belt force, joints, markers."""

    def __init__(self, start: bool = True, **kwargs: Any) -> None:
        """start=False: parameters declared (and answered once spinning), no model, no topics until start()."""
        super().__init__(NODE_NAME, **kwargs)
        self.core = OccupantCore(self)
        if start:
            self.start()

    def start(self) -> None:
        """Build the model and the outputs, then take input. Raises ConfigError."""
        self.core.configure()
        self.core.activate()

    @property
    def live(self) -> live.LiveModel:
        assert self.core.live is not None
        return self.core.live

    @property
    def fatal_error(self) -> str | None:
        return self.core.fatal_error

    def destroy_node(self) -> None:
        self.core.deactivate()  # first: the input thread publishes through this node
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    run(NODE_NAME, USAGE, lambda start: OccupantNode(start=start), args, start=OccupantNode.start)


# the entry point's and the outputs' names, where the node's users have found them
__all__ = ["COMPILING", "INPUT_QOS", "LOG_THROTTLE_S", "NODE_NAME", "OUTPUT_QOS", "USAGE", "OccupantCore",
           "OccupantNode", "main", "parse_command_line", "run"]
