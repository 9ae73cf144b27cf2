"""Message conversion and input acceptance for `occupant_node`, testable without a running node.

* Imu / AccelStamped -> vehicle-frame accelerations (REP 145 specific force -> acceleration).
* InputGate: which header stamps are integrated, dropped, or restart the model.
* LiveModel: gate + Stepper + the counters the diagnostics report.
* Builders for the output, marker and diagnostic messages.

Nothing here reads a clock: the node passes times in.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, PointStamped, Vector3Stamped
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from .errors import InputError
from .model import ModelConfig, SampleError, Stepper, StepOutput
from .model import layout as L
from .model.params import pack, unit_vector

NS_PER_S = 1_000_000_000
JOINT_NAMES = ("theta1", "phi", "theta2")

# reasons a message is dropped (diagnostics keys "rejected.<reason>")
REJECT_NON_FINITE = "non_finite"
REJECT_NO_DATA = "no_data"  # REP 145: covariance[0] == -1 means the field is not provided
REJECT_BAD_STAMP = "bad_stamp"
REJECT_NOT_INCREASING = "stamp_not_increasing"
REJECT_MODEL = "model_refused"  # Stepper raised SampleError (should not happen after the gate)
REJECT_REASONS = (REJECT_NON_FINITE, REJECT_NO_DATA, REJECT_BAD_STAMP, REJECT_NOT_INCREASING, REJECT_MODEL)

# reasons the model restarts from the initial posture (diagnostics keys "resets.<reason>")
RESTART_GAP = "input_gap"
RESTART_JUMP_BACK = "time_jump_back"
RESTART_DIVERGED = "diverged"
RESTART_SERVICE = "reset_service"
RESTART_PARAMETERS = "parameter_change"
RESTART_REASONS = (RESTART_GAP, RESTART_JUMP_BACK, RESTART_DIVERGED, RESTART_SERVICE, RESTART_PARAMETERS)


class MessageRejected(InputError):
    """An input message is not integrated; the model state is unchanged."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason


# --------------------------------------------------------------------------- conversion
def stamp_to_ns(stamp: Any) -> int:
    """builtin_interfaces/Time -> integer nanoseconds (exact)."""
    if not 0 <= stamp.nanosec < NS_PER_S:
        raise MessageRejected(REJECT_BAD_STAMP, f"nanosec {stamp.nanosec} is not below 1e9")
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def mounting_rotation(rpy: Sequence[float]) -> np.ndarray:
    """R (3, 3) taking IMU-frame vectors to the vehicle frame; rpy = fixed-axis X-Y-Z [rad]."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


class ImuConverter:
    """sensor_msgs/Imu -> (stamp ns, ax, ay, yaw_rate) in the vehicle frame.

    REP 145: linear_acceleration is specific force f = a - g. Rotated into the
    (level) vehicle frame, g = (0, 0, -G) has no x/y part, so a_x, a_y are the
    rotated f_x, f_y; the z component (carrying +G) is not used by the model.
    """

    def __init__(self, rpy: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        self.rotation = mounting_rotation(rpy)
        self.identity = all(float(v) == 0.0 for v in rpy)
        # only the rows the model needs: a_x, a_y from f; yaw rate from omega
        self._rx, self._ry, self._rz = (tuple(float(v) for v in row) for row in self.rotation)

    def convert(self, msg: Any) -> tuple[int, float, float, float]:
        t_ns = stamp_to_ns(msg.header.stamp)
        if msg.linear_acceleration_covariance[0] == -1.0:
            raise MessageRejected(REJECT_NO_DATA, "linear_acceleration not provided (covariance[0] = -1)")
        if msg.angular_velocity_covariance[0] == -1.0:
            raise MessageRejected(REJECT_NO_DATA, "angular_velocity not provided (covariance[0] = -1)")
        f, w = msg.linear_acceleration, msg.angular_velocity
        if self.identity:
            ax, ay, wz = f.x, f.y, w.z
        else:
            rx, ry, rz = self._rx, self._ry, self._rz
            fx, fy, fz = f.x, f.y, f.z
            ax = rx[0] * fx + rx[1] * fy + rx[2] * fz
            ay = ry[0] * fx + ry[1] * fy + ry[2] * fz
            wz = rz[0] * w.x + rz[1] * w.y + rz[2] * w.z
        if not (math.isfinite(ax) and math.isfinite(ay) and math.isfinite(wz)):
            raise MessageRejected(REJECT_NON_FINITE, "acceleration or yaw rate is not a finite number")
        return t_ns, ax, ay, wz


def accel_fields(msg: Any) -> tuple[int, float, float, float]:
    """geometry_msgs/AccelStamped -> (stamp ns, ax, ay, yaw_acc); accelerations as given."""
    t_ns = stamp_to_ns(msg.header.stamp)
    lin, ang = msg.accel.linear, msg.accel.angular
    ax, ay, wd = lin.x, lin.y, ang.z
    if not (math.isfinite(ax) and math.isfinite(ay) and math.isfinite(wd)):
        raise MessageRejected(REJECT_NON_FINITE, "acceleration or yaw acceleration is not a finite number")
    return t_ns, ax, ay, wd


# --------------------------------------------------------------------------- acceptance
@dataclass(frozen=True)
class Admission:
    """A stamp the gate lets through: t [s] on the model's time axis, restart reason or None."""

    t: float
    stamp_ns: int
    restart: str | None


class InputGate:
    """Decides per header stamp: integrate, drop, or restart the model there.

    The model's time axis is seconds since the first sample after a (re)start
    (exact integer-ns differences: epoch stamps in float64 would lose ~0.2 µs).
    """

    def __init__(self, max_gap_s: float, max_jump_back_s: float) -> None:
        self.set_limits(max_gap_s, max_jump_back_s)
        self.origin_ns: int | None = None
        self.last_ns: int | None = None

    def set_limits(self, max_gap_s: float, max_jump_back_s: float) -> None:
        self.max_gap_ns = int(round(max_gap_s * NS_PER_S))
        self.max_jump_back_ns = int(round(max_jump_back_s * NS_PER_S))

    def restart(self) -> None:
        """The next stamp starts a new time axis."""
        self.origin_ns = None
        self.last_ns = None

    def decide(self, t_ns: int) -> Admission:
        """Admission for t_ns, or MessageRejected; does not change the gate."""
        if self.last_ns is None:
            return Admission(0.0, t_ns, None)
        d = t_ns - self.last_ns
        if d > self.max_gap_ns:
            return Admission(0.0, t_ns, RESTART_GAP)
        if d > 0:
            assert self.origin_ns is not None
            return Admission((t_ns - self.origin_ns) / NS_PER_S, t_ns, None)
        if -d > self.max_jump_back_ns:
            return Admission(0.0, t_ns, RESTART_JUMP_BACK)
        raise MessageRejected(REJECT_NOT_INCREASING, f"stamp {t_ns} ns is not after the previous ({self.last_ns} ns)")

    def commit(self, adm: Admission) -> None:
        if self.last_ns is None or adm.restart is not None:
            self.origin_ns = adm.stamp_ns
        self.last_ns = adm.stamp_ns


# --------------------------------------------------------------------------- live model
@dataclass
class Window:
    """What happened since the last diagnostics report."""

    accepted: int = 0
    first_ns: int | None = None
    last_ns: int | None = None
    rejected: dict[str, int] = field(default_factory=lambda: dict.fromkeys(REJECT_REASONS, 0))
    restarts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(RESTART_REASONS, 0))
    out_of_validity: int = 0
    max_acceleration: float = 0.0
    latency_s: list[float] = field(default_factory=list)
    processing_s: list[float] = field(default_factory=list)
    messages: list[str] = field(default_factory=list)  # one-line events (restart reasons)


@dataclass(frozen=True)
class Processed:
    out: StepOutput
    stamp_ns: int
    t: float
    restart: str | None
    out_of_validity: bool


class LiveModel:
    """Input gate + Stepper + counters: one accepted message in, one StepOutput out.

    input_kind "imu": samples carry the yaw rate, yaw_acc = NaN (stepper derives it).
    input_kind "accel": samples carry the yaw acceleration; the yaw rate is its
    trapezoidal integral from 0 at each (re)start (AccelStamped has no rate).
    """

    def __init__(self, stepper: Stepper, input_kind: str, max_gap_s: float, max_jump_back_s: float,
                 validity_acceleration: float) -> None:
        self.stepper = stepper
        self.input_kind = input_kind
        self.gate = InputGate(max_gap_s, max_jump_back_s)
        self.validity_acceleration = validity_acceleration
        self.err_signal = math.nan  # latched err_command (0/1); NaN until one arrives
        self.window = Window()
        self.total_rejected = dict.fromkeys(REJECT_REASONS, 0)
        self.total_restarts = dict.fromkeys(RESTART_REASONS, 0)
        self.last: StepOutput | None = None
        self.diverged_since_report = False
        self._yaw_rate = 0.0
        self._yaw_acc_prev = 0.0
        self._t_prev = 0.0
        self._sample = np.empty(L.N_SAMPLE)

    # -- state changes ---------------------------------------------------
    def restart(self, reason: str) -> None:
        """Back to the initial posture; the next sample starts a new time axis."""
        self.stepper.reset()
        self.gate.restart()
        self._yaw_rate = 0.0
        self.last = None
        self.total_restarts[reason] += 1
        self.window.restarts[reason] += 1

    def replace_stepper(self, stepper: Stepper, what: str) -> None:
        self.stepper = stepper
        self.restart(RESTART_PARAMETERS)
        self.window.messages.append(f"parameter change ({what}): state reset")

    def set_err(self, on: bool) -> None:
        self.err_signal = 1.0 if on else 0.0

    def reject(self, reason: str) -> None:
        self.total_rejected[reason] += 1
        self.window.rejected[reason] += 1

    # -- per message -----------------------------------------------------
    def process(self, t_ns: int, ax: float, ay: float, third: float) -> Processed | None:
        """Integrate one converted message; third = yaw rate (imu) or yaw acceleration (accel).

        Returns None when the state diverged (the model is reset, nothing to
        publish). Raises MessageRejected (counted) when the message is dropped.
        """
        try:
            adm = self.gate.decide(t_ns)
        except MessageRejected as exc:
            self.reject(exc.reason)
            raise
        if adm.restart is not None:
            self.restart(adm.restart)
            self.window.messages.append(f"{adm.restart}: state reset at stamp {t_ns} ns")
        s = self._sample
        s[0], s[1], s[2] = adm.t, ax, ay
        if self.input_kind == "accel":
            first = self.gate.last_ns is None or adm.restart is not None
            yaw_rate = 0.0 if first else self._yaw_rate + 0.5 * (self._yaw_acc_prev + third) * (adm.t - self._t_prev)
            s[3], s[4] = yaw_rate, third
        else:
            s[3], s[4] = third, math.nan
        s[5] = self.err_signal
        try:
            out = self.stepper.step(s)
        except SampleError as exc:
            self.reject(REJECT_MODEL)
            raise MessageRejected(REJECT_MODEL, str(exc)) from None
        self.gate.commit(adm)
        if self.input_kind == "accel":
            self._yaw_rate, self._yaw_acc_prev, self._t_prev = s[3], third, adm.t
        if out.diverged.any() or not (np.isfinite(out.head).all() and np.isfinite(out.t1).all()
                                      and np.isfinite(out.belt_force).all() and np.isfinite(out.q).all()):
            self.diverged_since_report = True
            self.restart(RESTART_DIVERGED)
            self.window.messages.append(f"state diverged at stamp {t_ns} ns: reset, outputs not published")
            return None
        w = self.window
        w.accepted += 1
        if w.first_ns is None:
            w.first_ns = t_ns
        w.last_ns = t_ns
        a = math.hypot(ax, ay)
        outside = a > self.validity_acceleration
        if outside:
            w.out_of_validity += 1
        if a > w.max_acceleration:
            w.max_acceleration = a
        self.last = out
        return Processed(out, t_ns, adm.t, adm.restart, outside)

    def take_window(self) -> Window:
        w, self.window = self.window, Window()
        return w


# --------------------------------------------------------------------------- outputs
def envelope(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Component-wise (min, max) over lanes of (N, 3)."""
    return values.min(axis=0), values.max(axis=0)


class PointMessage:
    """A reused PointStamped (publish serialises at once, so reuse is safe and saves allocations)."""

    def __init__(self, frame_id: str) -> None:
        self.msg = PointStamped()
        self.msg.header.frame_id = frame_id

    def fill(self, stamp: Time, xyz: Sequence[float]) -> PointStamped:
        """xyz: three Python floats (ndarray.tolist() is cheaper than float() per element)."""
        m = self.msg
        m.header.stamp = stamp
        p = m.point
        p.x, p.y, p.z = xyz
        return m


class BeltMessage:
    """Vector3Stamped: x = belt tension [N]; y, z = 0 (ERR part on its own in diagnostics)."""

    def __init__(self, frame_id: str) -> None:
        self.msg = Vector3Stamped()
        self.msg.header.frame_id = frame_id

    def fill(self, stamp: Time, tension: float) -> Vector3Stamped:
        self.msg.header.stamp = stamp
        self.msg.vector.x = float(tension)
        return self.msg


class JointMessage:
    def __init__(self, frame_id: str) -> None:
        self.msg = JointState()
        self.msg.header.frame_id = frame_id
        self.msg.name = list(JOINT_NAMES)

    def fill(self, stamp: Time, q: np.ndarray) -> JointState:
        self.msg.header.stamp = stamp
        self.msg.position = [float(q[0]), float(q[1]), float(q[2])]
        return self.msg


@dataclass(frozen=True)
class LaneGeometry:
    """Fixed points of one lane for drawing [m], frame = vehicle frame with the sensor at the origin."""

    name: str
    hip: np.ndarray
    a_sternum: float
    a_t1: float
    a_head: float  # head = a_head e1 + b_head e2
    b_head: float
    d_ring: np.ndarray
    buckle: np.ndarray

    @classmethod
    def from_config(cls, name: str, cfg: ModelConfig) -> "LaneGeometry":
        p = pack(cfg)
        hip = np.array([cfg.sensor_to_hip[0], cfg.sensor_to_hip[1], 0.0])
        return cls(name, hip, p[L.P_A_S], p[L.P_A_T1], p[L.P_A_H], p[L.P_B_H],
                   hip + p[L.P_DRING_X:L.P_DRING_X + 3], hip + p[L.P_BUCKLE_X:L.P_BUCKLE_X + 3])


def _set(p: Point, v: np.ndarray) -> None:
    p.x, p.y, p.z = v.tolist()


class MarkerMessage:
    """A reused MarkerArray: rods (hip-T1-head), head sphere, belt (D-ring-sternum-buckle) per lane; ns = set name.

    Built once per geometry; `fill` moves the points in place. Constructing
    Marker messages costs a few hundred µs, which at 30 Hz would delay the
    following input samples.
    """

    def __init__(self, frame_id: str, lanes: Sequence[LaneGeometry]) -> None:
        self.lanes = list(lanes)
        self.msg = MarkerArray()
        for g in self.lanes:
            base = dict(ns=g.name, action=Marker.ADD)
            rods = Marker(id=0, type=Marker.LINE_STRIP, **base)
            rods.scale.x = 0.02
            rods.color = ColorRGBA(r=0.2, g=0.4, b=1.0, a=1.0)
            rods.points = [Point(), Point(), Point()]
            _set(rods.points[0], g.hip)
            sphere = Marker(id=1, type=Marker.SPHERE, **base)
            sphere.scale.x = sphere.scale.y = sphere.scale.z = 0.16  # assumed head size [m]
            sphere.color = ColorRGBA(r=1.0, g=0.8, b=0.6, a=0.8)
            belt = Marker(id=2, type=Marker.LINE_STRIP, **base)
            belt.scale.x = 0.01
            belt.color = ColorRGBA(r=0.1, g=0.1, b=0.1, a=1.0)
            belt.points = [Point(), Point(), Point()]
            _set(belt.points[0], g.d_ring)
            _set(belt.points[2], g.buckle)
            for m in (rods, sphere, belt):
                m.header.frame_id = frame_id
                m.pose.orientation.w = 1.0
                self.msg.markers.append(m)

    def set_frame(self, frame_id: str) -> None:
        for m in self.msg.markers:
            m.header.frame_id = frame_id

    def fill(self, stamp: Time, q: np.ndarray) -> MarkerArray:
        """q: (lanes, 3) generalized coordinates [rad], lanes in the order of the geometry."""
        ms = self.msg.markers
        for i, g in enumerate(self.lanes):
            e1 = unit_vector(q[i, 0], q[i, 1])
            e2 = unit_vector(q[i, 2], q[i, 1])
            head = g.hip + g.a_head * e1 + g.b_head * e2
            rods, sphere, belt = ms[3 * i], ms[3 * i + 1], ms[3 * i + 2]
            _set(rods.points[1], g.hip + g.a_t1 * e1)
            _set(rods.points[2], head)
            _set(sphere.pose.position, head)
            _set(belt.points[1], g.hip + g.a_sternum * e1)
            for m in (rods, sphere, belt):
                m.header.stamp = stamp
        return self.msg


# --------------------------------------------------------------------------- diagnostics
@dataclass(frozen=True)
class ReportContext:
    """What the diagnostics report needs besides the window."""

    name: str
    hardware_id: str
    period_s: float  # node-clock time since the last report
    set_names: Sequence[str]
    belt: str
    diverged: bool
    locked: Sequence[bool] | None  # per lane, None before the first output
    err_force: Sequence[float] | None
    err_signal: float
    total_rejected: dict[str, int]
    total_restarts: dict[str, int]
    validity_acceleration: float
    input_topic: str = ""  # fully qualified, after remapping
    input_publishers: int = -1  # matched with the input subscription; -1 = not known


def _quantile(values: list[float], q: float) -> float:
    """Nearest-rank quantile (q in [0, 1])."""
    s = sorted(values)
    return s[min(len(s) - 1, max(0, math.ceil(q * len(s)) - 1))]


def _fmt(v: float) -> str:
    return f"{v:.6g}"


def diagnostic_status(w: Window, c: ReportContext) -> DiagnosticStatus:
    """One DiagnosticStatus: OK, WARN (drops, restarts, out of validity, no input), ERROR (diverged)."""
    kv: list[tuple[str, str]] = []
    stamp_span = (w.last_ns - w.first_ns) / NS_PER_S if w.first_ns is not None and w.last_ns is not None else 0.0
    kv.append(("input.accepted", str(w.accepted)))
    kv.append(("input.topic", c.input_topic))
    kv.append(("input.publishers", str(c.input_publishers)))
    kv.append(("input.rate_hz", _fmt(w.accepted / c.period_s if c.period_s > 0 else 0.0)))
    kv.append(("input.stamp_rate_hz", _fmt((w.accepted - 1) / stamp_span if stamp_span > 0 else 0.0)))
    for name, vals in (("latency", w.latency_s), ("processing", w.processing_s)):
        kv.append((f"{name}.median_s", _fmt(statistics.median(vals)) if vals else "nan"))
        kv.append((f"{name}.p99_s", _fmt(_quantile(vals, 0.99)) if vals else "nan"))
        kv.append((f"{name}.max_s", _fmt(max(vals)) if vals else "nan"))
    for r in REJECT_REASONS:
        kv.append((f"rejected.{r}", str(w.rejected[r])))
        kv.append((f"rejected_total.{r}", str(c.total_rejected[r])))
    for r in RESTART_REASONS:
        kv.append((f"resets.{r}", str(w.restarts[r])))
        kv.append((f"resets_total.{r}", str(c.total_restarts[r])))
    kv.append(("validity.limit_mps2", _fmt(c.validity_acceleration)))
    kv.append(("validity.max_acceleration_mps2", _fmt(w.max_acceleration)))
    kv.append(("validity.samples_outside", str(w.out_of_validity)))
    kv.append(("parameter_sets", ",".join(c.set_names)))
    kv.append(("belt", c.belt))
    kv.append(("belt.locked", "unknown" if c.locked is None else ",".join(str(bool(v)).lower() for v in c.locked)))
    kv.append(("err.signal", "none" if math.isnan(c.err_signal) else str(int(c.err_signal))))
    kv.append(("err.force_n", "unknown" if c.err_force is None else ",".join(_fmt(v) for v in c.err_force)))
    kv.append(("err.active", "unknown" if c.err_force is None else ",".join(str(v > 0.0).lower() for v in c.err_force)))
    kv.append(("events", " | ".join(w.messages[-5:])))

    problems: list[str] = []
    level = DiagnosticStatus.OK
    if c.diverged:
        level = DiagnosticStatus.ERROR
        problems.append("model state diverged (reset)")
    warn = []
    if w.accepted == 0:
        # no matched publisher points at a remapping or QoS mistake rather than a silent sensor
        warn.append(f"no input: no publisher matched on {c.input_topic}" if c.input_publishers == 0 else "no input")
    dropped = sum(w.rejected.values())
    if dropped:
        warn.append(f"{dropped} input messages dropped")
    restarts = {k: v for k, v in w.restarts.items() if v and k != RESTART_DIVERGED}
    if restarts:
        warn.append("reset: " + ", ".join(f"{k} x{v}" for k, v in restarts.items()))
    if w.out_of_validity:
        warn.append(f"{w.out_of_validity} samples beyond the validity limit {c.validity_acceleration:g} m/s^2")
    if warn and level == DiagnosticStatus.OK:
        level = DiagnosticStatus.WARN
    problems.extend(warn)
    st = DiagnosticStatus(level=level, name=c.name, hardware_id=c.hardware_id,
                          message="; ".join(problems) if problems else "ok")
    st.values = [KeyValue(key=k, value=v) for k, v in kv]
    return st
