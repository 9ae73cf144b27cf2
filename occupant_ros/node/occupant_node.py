"""`occupant_node`: the occupant model live on vehicle IMU (or acceleration) messages.

Thin adapter: `parameters` turns parameters into a Stepper, `conversion` and
`gate` turn messages into samples and decide what is integrated, `live` runs
the model and counts, `messages` and `diagnostics` build the outputs, and
`input_thread` serves the input topic from a thread of its own. This module
wires topics, the parameter callbacks, the reset service and the 1 Hz
diagnostics. See docs/node.md.
"""

from __future__ import annotations

import sys
import threading
import time
import traceback
from collections.abc import Callable
from typing import Any, NoReturn

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import AccelStamped, PointStamped, Vector3Stamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.exceptions import NameValidationException, ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rclpy.utilities import remove_ros_args
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Bool
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from ..errors import ConfigError, OccupantError
from ..model import Stepper
from . import conversion, diagnostics, gate, live, messages
from . import parameters as P
from .input_thread import InputThread

NODE_NAME = "occupant_node"
# Inputs: best effort like any sensor stream, but 1000 deep = 1 s at 1 kHz, so a
# burst (the input thread held up: a family change, a machine stall) is buffered, not dropped.
INPUT_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1000,
    reliability=qos_profile_sensor_data.reliability, durability=qos_profile_sensor_data.durability,
)
# Outputs: reliable, 1000 deep, so a reliable subscriber (recorder, test) gets every sample.
OUTPUT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                        reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
MARKER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5, reliability=ReliabilityPolicy.RELIABLE)
DIAGNOSTICS_PERIOD_NS = 1_000_000_000  # on the node clock


class _LaneOutputs:
    """Publishers and reused messages of one named output group (a parameter set or the top level)."""

    def __init__(self, node: Node, prefix: str, frame_id: str, belt: bool) -> None:
        self.head_pub = node.create_publisher(PointStamped, prefix + "head_displacement", OUTPUT_QOS)
        self.t1_pub = node.create_publisher(PointStamped, prefix + "t1_displacement", OUTPUT_QOS)
        self.belt_pub = node.create_publisher(Vector3Stamped, prefix + "belt_force", OUTPUT_QOS) if belt else None
        self.head = messages.PointMessage(frame_id)
        self.t1 = messages.PointMessage(frame_id)
        self.belt = messages.BeltMessage(frame_id)

    def set_frame(self, frame_id: str) -> None:
        for m in (self.head, self.t1, self.belt):
            m.msg.header.frame_id = frame_id

    def publish(self, stamp: Any, head: Any, t1: Any, belt: float | None) -> None:
        self.head_pub.publish(self.head.fill(stamp, head))
        self.t1_pub.publish(self.t1.fill(stamp, t1))
        if self.belt_pub is not None and belt is not None:
            self.belt_pub.publish(self.belt.fill(stamp, belt))

    def destroy(self, node: Node) -> None:
        for pub in (self.head_pub, self.t1_pub, self.belt_pub):
            if pub is not None:
                node.destroy_publisher(pub)


class OccupantNode(Node):
    """Subscribes imu|accel and err_command, publishes displacements, belt force, joints, markers."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        try:
            self._declare()
            values = {name: self.get_parameter(name).value for name in P.SPEC_BY_NAME}
            self.settings = P.settings_from_values(values)
            stepper = P.build_stepper(self.settings)
        except (OccupantError, ParameterException, ValueError, TypeError) as exc:
            # a bad start-up parameter (file or command line): one line, then main() exits 2
            raise ConfigError(P.one_line(exc)) from None
        self._candidate: tuple[P.NodeSettings, Stepper | None, list[str]] | None = None
        # the input thread and the executor's callbacks share the model and the publishers
        self._lock = threading.Lock()
        self.fatal_error: str | None = None
        self.live = live.LiveModel(stepper, self.settings.input, self.settings.max_input_gap,
                                 self.settings.max_time_jump_back, self.settings.validity_acceleration)
        self._imu = conversion.ImuConverter(self.settings.mounting_rpy)
        self._markers = self._marker_message(stepper)
        self._outputs_for(self.settings)
        self.joint_pub = self.create_publisher(JointState, "joint_states", OUTPUT_QOS)
        self.joint_msg = messages.JointMessage(self.settings.frame_id)
        self.marker_pub = self.create_publisher(MarkerArray, "markers", MARKER_QOS)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._last_marker_ns: int | None = None
        self.create_subscription(Bool, "err_command", self._on_err, 10)
        self.create_service(Trigger, "~/reset", self._on_reset)
        self._last_report = self.get_clock().now()
        self._next_report_ns = self._last_report.nanoseconds + DIAGNOSTICS_PERIOD_NS
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        # last, so no message is handled before the node is complete
        if self.settings.input == "imu":
            self._input = InputThread(self, Imu, "imu", INPUT_QOS, self._one_imu, self._lock, self._input_failed,
                                      idle=self._between_samples)
        else:
            self._input = InputThread(self, AccelStamped, "accel", INPUT_QOS, self._one_accel, self._lock,
                                      self._input_failed, idle=self._between_samples)
        self.get_logger().info(
            f"model {self.settings.model}, sets {','.join(self.settings.set_names)}, "
            f"{self.settings.occupant}/{self.settings.drive}, belt {self.settings.belt}, input {self.settings.input}")

    # -- set-up ------------------------------------------------------------
    def _declare(self) -> None:
        # integers given for doubles become doubles, at start-up and at run time
        self.add_pre_set_parameters_callback(P.numbers_as_doubles)
        for name, default, desc in P.parameter_items():
            if name == "family":
                # an empty default cannot carry the array type; declare the type, then the value
                p = self.declare_parameter(name, Parameter.Type.STRING_ARRAY, desc)
                if p.value is None:
                    self.set_parameters([Parameter(name, Parameter.Type.STRING_ARRAY, [])])
            else:
                p = self.declare_parameter(name, default, desc)
                if P.numbers_as_doubles([p])[0] is not p:
                    self.set_parameters([p])  # the pre-set callback stores it as a double

    def _marker_message(self, stepper: Stepper) -> messages.MarkerMessage:
        s = self.settings
        return messages.MarkerMessage(s.frame_id, [messages.LaneGeometry.from_config(n, c)
                                             for n, c in zip(s.set_names, stepper.configs)])

    def _outputs_for(self, s: P.NodeSettings) -> None:
        """(Re)create the output publishers for single-set or family mode."""
        for out in getattr(self, "_lanes", []):
            out.destroy(self)
        for pub, _ in getattr(self, "_env", {}).values():
            self.destroy_publisher(pub)
        self._env: dict[tuple[str, str], tuple[Any, messages.PointMessage]] = {}
        if s.family:
            self._lanes = [_LaneOutputs(self, f"{name}/", s.frame_id, belt=False) for name in s.family]
            self._env = {
                (body, bound): (self.create_publisher(PointStamped, f"family/{body}_displacement/{bound}", OUTPUT_QOS),
                                messages.PointMessage(s.frame_id))
                for body in ("head", "t1") for bound in ("min", "max")
            }
        else:
            self._lanes = [_LaneOutputs(self, "", s.frame_id, belt=True)]

    def destroy_node(self) -> None:
        self._input.destroy()  # first: the thread publishes through this node
        super().destroy_node()

    # -- inputs (input thread, holding self._lock) ------------------------------
    def _input_failed(self, exc: BaseException) -> None:
        """An exception in the input handling is a bug: log it and stop the node (main exits 1)."""
        self.fatal_error = f"{type(exc).__name__}: {exc}"
        self.get_logger().fatal("input handling failed, stopping: " + "".join(
            traceback.format_exception(type(exc), exc, exc.__traceback__)).strip())
        self.context.try_shutdown()

    def _one_imu(self, msg: Imu) -> None:
        t0 = time.perf_counter()
        try:
            t_ns, ax, ay, third = self._imu.convert(msg)
        except conversion.MessageRejected as exc:
            self.live.reject(exc.reason)
            return
        self._integrate(msg.header.stamp, t_ns, ax, ay, third, t0)

    def _one_accel(self, msg: AccelStamped) -> None:
        t0 = time.perf_counter()
        try:
            t_ns, ax, ay, third = conversion.accel_fields(msg)
        except conversion.MessageRejected as exc:
            self.live.reject(exc.reason)
            return
        self._integrate(msg.header.stamp, t_ns, ax, ay, third, t0)

    def _on_err(self, msg: Bool) -> None:
        with self._lock:
            self.live.set_err(bool(msg.data))

    def _integrate(self, stamp: Any, t_ns: int, ax: float, ay: float, third: float, t0: float) -> None:
        try:
            done = self.live.process(t_ns, ax, ay, third)
        except conversion.MessageRejected:
            return  # counted by LiveModel, reported in diagnostics
        if done is None:
            self.get_logger().error(f"model state diverged at stamp {t_ns} ns: reset to the initial posture")
            return
        if done.restart is not None:
            self.get_logger().warning(f"{done.restart}: model reset to the initial posture at stamp {t_ns} ns")
        out = done.out
        if self._env:
            heads, t1s = out.head.tolist(), out.t1.tolist()
            for i, lane in enumerate(self._lanes):
                lane.publish(stamp, heads[i], t1s[i], None)
            for body, values in (("head", out.head), ("t1", out.t1)):
                lo, hi = messages.envelope(values)
                for bound, v in (("min", lo), ("max", hi)):
                    pub, m = self._env[(body, bound)]
                    pub.publish(m.fill(stamp, v.tolist()))
        else:
            self._lanes[0].publish(stamp, out.head[0].tolist(), out.t1[0].tolist(), float(out.belt_force[0]))
            self.joint_pub.publish(self.joint_msg.fill(stamp, out.q[0]))
        # stamp-to-publish of the displacements on the node clock (sim time when use_sim_time);
        # processing (CPU clock) also covers the markers
        w = self.live.window
        w.latency_s.append((self.get_clock().now().nanoseconds - t_ns) / conversion.NS_PER_S)
        rate = self.settings.marker_rate
        if rate > 0.0 and (self._last_marker_ns is None or t_ns - self._last_marker_ns >= conversion.NS_PER_S / rate
                           or t_ns < self._last_marker_ns):
            self._last_marker_ns = t_ns
            self.marker_pub.publish(self._markers.fill(stamp, out.q))
        w.processing_s.append(time.perf_counter() - t0)

    # -- service and diagnostics ----------------------------------------------
    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self._lock:
            self.live.restart(gate.RESTART_SERVICE)
            self.live.window.messages.append("reset service: state reset")
        self.get_logger().info("reset service: model back to the initial posture")
        response.success = True
        response.message = "model reset to the initial posture; the next sample starts a new time axis"
        return response

    def _between_samples(self) -> None:
        """Input thread, between samples: the 1 Hz diagnostics, due on the node clock (sim time with use_sim_time).

        Here rather than on an executor timer: building the report is ~0.3-1 ms of
        Python, which in another thread would share the GIL with the next sample.
        """
        n = self.get_clock().now().nanoseconds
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
        now = self.get_clock().now()
        period = (now - self._last_report).nanoseconds / conversion.NS_PER_S
        self._last_report = now
        live = self.live
        w = live.take_window()
        last = live.last
        ctx = diagnostics.ReportContext(
            name=f"{self.get_fully_qualified_name().lstrip('/')}: occupant model",
            hardware_id=self.get_fully_qualified_name(), period_s=period,
            set_names=self.settings.set_names, belt=self.settings.belt,
            diverged=live.diverged_since_report,
            locked=None if last is None else [bool(v) for v in last.locked],
            err_force=None if last is None else [float(v) for v in last.err_force],
            err_signal=live.err_signal, total_rejected=live.total_rejected,
            total_restarts=live.total_restarts, validity_acceleration=self.settings.validity_acceleration,
            input_topic=self._input.topic_name, input_publishers=self._input.publisher_count,
        )
        live.diverged_since_report = False
        arr = DiagnosticArray()
        arr.header.stamp = now.to_msg()
        arr.status = [diagnostics.diagnostic_status(w, ctx)]
        self.diag_pub.publish(arr)

    # -- parameters -------------------------------------------------------------
    def _validate_parameters(self, params: list[Parameter]) -> SetParametersResult:
        """Build the candidate settings and Stepper; refuse (nothing changes) if either fails."""
        try:
            new = P.settings_from_values({p.name: p.value for p in params}, base=self.settings)
            structural = P.structural_change(self.settings, new)
            stepper = P.build_stepper(new) if structural else None
        except (OccupantError, ValueError, TypeError) as exc:
            self._candidate = None
            reason = P.one_line(exc)
            self.get_logger().warning(f"parameter change refused: {reason}")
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
        if new.mounting_rpy != old.mounting_rpy:
            self._imu = conversion.ImuConverter(new.mounting_rpy)
        live = self.live
        live.gate.set_limits(new.max_input_gap, new.max_time_jump_back)
        live.validity_acceleration = new.validity_acceleration
        if new.family != old.family:
            self._outputs_for(new)
        elif new.frame_id != old.frame_id:
            for lane in self._lanes:
                lane.set_frame(new.frame_id)
            for _, m in self._env.values():
                m.msg.header.frame_id = new.frame_id
        self.joint_msg.msg.header.frame_id = new.frame_id
        self._markers.set_frame(new.frame_id)
        if stepper is not None:
            live.replace_stepper(stepper, ", ".join(structural))
            self._markers = self._marker_message(stepper)
            self.get_logger().info(
                f"parameter change ({', '.join(structural)}): new model sets {','.join(new.set_names)}; "
                "state reset to the initial posture")
        else:
            changed = P.changed(old, new)
            if changed:
                self.get_logger().info(f"parameters changed: {', '.join(changed)}")


USAGE = """usage: occupant_node [-h] [--ros-args ...]

The occupant model live on vehicle IMU (sensor_msgs/Imu on 'imu') or acceleration
(geometry_msgs/AccelStamped on 'accel', with -p input:=accel) messages.

ROS arguments, for example:
  --ros-args --params-file config/occupant_node.yaml   parameters from a file
  --ros-args -p marker_rate:=10 -p family:="[DA, DD]"  single parameters
  --ros-args -r __ns:=/car -r imu:=/sensors/imu        namespace and remapping

Outputs, parameters and diagnostics: docs/node.md. Exit status: 0 on SIGINT/SIGTERM,
2 on a start-up error (one line on stderr), 1 if the input handling fails."""


def _one_line_error(exc: BaseException) -> str:
    # rcl appends ", at <source file>:<line>" for each layer: not for an operator
    text = P.one_line(exc)
    return text.split(", at /")[0]


def _startup_error(prog: str, message: str) -> NoReturn:
    print(f"{prog}: error: {message}", flush=True, file=sys.stderr)
    raise SystemExit(2)


def parse_command_line(prog: str, usage: str, args: list[str] | None) -> None:
    """--help prints usage and exits 0; an argument outside --ros-args is a start-up error."""
    argv = list(sys.argv[1:] if args is None else args)
    try:
        rest = remove_ros_args(["x", *argv])[1:]
    except Exception as exc:  # rcl's parser: unknown ROS argument, unreadable parameter file, bad remap
        text = _one_line_error(exc)
        _startup_error(prog, f"unknown ROS arguments {text}" if text.startswith("[") else text)
    if any(a in ("-h", "--help") for a in rest):
        print(usage.replace("occupant_node", prog))
        raise SystemExit(0)
    if rest:
        _startup_error(prog, f"unexpected argument {rest[0]!r} (ROS arguments go after --ros-args; see --help)")


def run(prog: str, usage: str, make_node: Callable[[], Node], args: list[str] | None) -> None:
    """rclpy.init, make the node, spin it; start-up errors are one line and exit 2."""
    parse_command_line(prog, usage, args)
    try:
        rclpy.init(args=args)
    except Exception as exc:  # bad ROS arguments or parameter file: rcl says which
        _startup_error(prog, _one_line_error(exc))
    node = None
    try:
        node = make_node()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ConfigError, NameValidationException) as exc:
        print(f"{prog}: error: {_one_line_error(exc)}", flush=True, file=sys.stderr)
        raise SystemExit(2) from None
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    if node is not None and node.fatal_error is not None:
        print(f"{prog}: error: {node.fatal_error}", flush=True, file=sys.stderr)
        raise SystemExit(1)


def main(args: list[str] | None = None) -> None:
    run(NODE_NAME, USAGE, OccupantNode, args)
