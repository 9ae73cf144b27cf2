"""The node's forecast: off the input path, on a thread of its own.

The input thread, holding the node's lock, offers each published sample
(`Forecaster.offer`). When a forecast is due (at most `forecast_rate_hz` on the
input time axis) and the forecast thread is idle, it copies the stepper's state
into the thread's buffers (`Stepper.copy_state`, no allocation) and wakes it;
when the thread is still busy, that forecast is skipped and counted. The input
path never waits for the forecast. The thread runs `Stepper.forecast` on the
copy (its compiled loop releases the GIL) and publishes the result; it never
touches the live state or the lock.

An optional time to collision (`sensor_msgs/TimeReference` on `time_to_collision`: header.stamp the
decision time, time_ref the predicted collision time, both on the input stamps' clock) sets the
evaluation time within the horizon; it arrives on the executor's thread (`Forecaster.on_ttc`) and
is read by the forecast thread, so neither the input path nor the live state sees it.
"""

from __future__ import annotations

import collections
import os
import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Vector3Stamped
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import TimeReference
from std_msgs.msg import Float64

from ..errors import OccupantError, one_line
from ..model import ForecastResult, Profile, Stepper, envelope
from ..model import layout as L
from ._conversion import NS_PER_S
from ._input_thread import name_os_thread
from ._parameters import NodeSettings

BODIES = ("head", "t1", "chest")
# latencies kept between two diagnostics reports: 2 s at the highest forecast rate
MAX_LATENCIES = 2000
LOG_THROTTLE_S = 1.0
# the forecast thread's nice increment (Linux: per thread): where it and the input thread want the same
# core, the input thread goes first
FORECAST_NICE = 10
# the time-to-collision input: relative (remappable, like `imu`); best effort, which publishers of
# either reliability match; 10 deep, since only the newest counts
TTC_TOPIC = "time_to_collision"
TTC_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)


@dataclass(frozen=True)
class Ttc:
    """A time to collision as received: decision and predicted collision time [ns, input stamps' clock]."""

    decision_ns: int
    collision_ns: int


def ttc_of(msg: TimeReference) -> Ttc | str:
    """The time to collision a message gives, or why it is refused (one line)."""
    for name, t in (("header.stamp", msg.header.stamp), ("time_ref", msg.time_ref)):
        if not 0 <= t.nanosec < NS_PER_S:
            return f"{name}.nanosec {t.nanosec} is not below 1e9"
    decision = msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec
    collision = msg.time_ref.sec * NS_PER_S + msg.time_ref.nanosec
    if decision <= 0:
        return "header.stamp (the decision time) is not set"
    if collision <= decision:
        return f"time_ref {collision} ns is not after header.stamp {decision} ns (the time to collision is not positive)"
    return Ttc(decision, collision)


def ttc_at(ttc: Ttc, t_ns: int, s: NodeSettings) -> float | str | None:
    """The time to collision [s] after the last sample at t_ns; None when stale (its decision stamp more
    than forecast_ttc_timeout_s before t_ns); or why it cannot be used (passed, beyond the horizon)."""
    if t_ns - ttc.decision_ns > s.forecast_ttc_timeout_s * NS_PER_S:
        return None
    rel = (ttc.collision_ns - t_ns) / NS_PER_S
    if rel <= 0.0:
        return f"the collision time {ttc.collision_ns} ns has passed (last sample {t_ns} ns)"
    if rel > s.forecast_horizon_s:
        return f"the time to collision {rel:g} s is beyond the forecast horizon ({s.forecast_horizon_s:g} s)"
    return rel


def profile_of(s: NodeSettings) -> Profile:
    """The vehicle motion the node's forecast assumes."""
    if s.forecast_profile == "ramp":
        return Profile.ramp(s.forecast_ramp_decel, s.forecast_ramp_jerk)
    return Profile.hold()


@dataclass
class _Request:
    stepper: Stepper
    x: np.ndarray
    aux: np.ndarray
    t_ns: int
    settings: NodeSettings


# the columns of the table `summary` reduces over the sets: per body (BODIES) its displacement without the
# ERR; the head's with the ERR fired now; the head-excursion reduction; per body its peak excursion and time
_DISPLACEMENT, _ERR_HEAD, _BENEFIT, _PEAK, _PEAK_TIME, _N_COLUMNS = 0, 9, 12, 13, 16, 19


def summary(res: ForecastResult) -> dict[str, np.ndarray]:
    """What the node publishes of one forecast (one profile): per body the median, min and max over the
    sets (per component) of the displacement at the evaluation time without the ERR, the head's median
    with the ERR fired now, the median over the sets of the head-excursion reduction [m]; and per body
    the median, min and max over the sets of the peak horizontal excursion over the horizon [m] and the
    median of its time [s, the stepper's time axis]. Medians are numpy's, each column on its own; min and
    max the family envelope's one rule (model.envelope: NaN in any set gives NaN), as the live outputs'."""
    table = np.empty((res.head.shape[0], _N_COLUMNS))
    for k, body in enumerate(BODIES):
        table[:, _DISPLACEMENT + 3 * k:_DISPLACEMENT + 3 * k + 3] = getattr(res, body)[:, 0, 0, :]  # no_err
        table[:, _PEAK + k] = getattr(res, f"{body}_peak")[:, 0, 0]
        at = getattr(res, f"{body}_peak_time")[:, 0, 0]
        # a lane whose excursion stays 0 has no peak time: the last sample's
        table[:, _PEAK_TIME + k] = np.where(np.isnan(at), res.t0, at)
    table[:, _ERR_HEAD:_ERR_HEAD + 3] = res.head[:, 0, 1, :]
    table[:, _BENEFIT] = res.err_benefit()[:, 0]
    median = np.median(table, axis=0)
    out: dict[str, np.ndarray] = {"err/head": median[_ERR_HEAD:_ERR_HEAD + 3], "err_benefit": median[_BENEFIT]}
    peak_min, peak_max = envelope(table, _PEAK, False), envelope(table, _PEAK, True)
    for k, body in enumerate(BODIES):
        c = _DISPLACEMENT + 3 * k
        out[body] = median[c:c + 3]
        out[f"{body}/min"], out[f"{body}/max"] = np.array(envelope(table, c, False)), np.array(envelope(table, c, True))
        out[f"peak/{body}"], out[f"peak/{body}/time"] = median[_PEAK + k], median[_PEAK_TIME + k]
        out[f"peak/{body}/min"], out[f"peak/{body}/max"] = np.float64(peak_min[k]), np.float64(peak_max[k])
    return out


class Forecaster:
    """The forecast thread and its outputs on `node` (publishers made here, destroyed by `destroy`)."""

    def __init__(self, node: Any, qos: Any, family: bool, now_ns: Callable[[], int]) -> None:
        self.node, self.family, self._now_ns = node, family, now_ns
        names = [*BODIES, "err/head"] + ([f"{b}/{m}" for b in BODIES for m in ("min", "max")] if family else [])
        topic = {b: f"~/forecast/{b}_displacement" for b in BODIES}
        topic["err/head"] = "~/forecast/err/head_displacement"
        for b in BODIES:
            for m in ("min", "max"):
                topic[f"{b}/{m}"] = f"~/forecast/family/{b}_displacement/{m}"
        self._vector_pubs = {n: node.create_publisher(Vector3Stamped, topic[n], qos) for n in names}
        # the peak over the horizon: per body its excursion (Float64) and time (Time), then the envelope
        peaks = [f"peak/{b}" for b in BODIES] + ([f"peak/{b}/{m}" for b in BODIES for m in ("min", "max")]
                                                 if family else [])
        self._peak_pubs = {n: node.create_publisher(Float64, _peak_topic(n), qos) for n in peaks}
        self._peak_time_pubs = {b: node.create_publisher(Time, f"~/forecast/peak/{b}_excursion_time", qos)
                                for b in BODIES}
        self._benefit_pub = node.create_publisher(Float64, "~/forecast/err_benefit", qos)
        self._ttc_sub = node.create_subscription(TimeReference, TTC_TOPIC, self.on_ttc, TTC_QOS)
        self._ttc: Ttc | None = None  # the newest accepted time to collision, until used up or stale
        self._ttc_lock = threading.Lock()  # between the executor's thread and the forecast thread
        self._x = self._aux = np.empty((0, 0))
        self._request: _Request | None = None
        self._busy = False
        self._stop = False
        self._wake = threading.Event()
        self.latency_s: collections.deque[float] = collections.deque(maxlen=MAX_LATENCIES)
        self.skipped = self.skipped_total = 0  # counted by the input thread only
        self.published_total = self.failed = 0  # counted by the forecast thread only
        self.ttc_received = self.ttc_refused = 0  # counted by the executor's thread only
        self.ttc_used_total = self.ttc_unusable = self.ttc_stale = 0  # counted by the forecast thread only
        self._reported = self._ttc_used_reported = 0  # totals at the last take_window (input thread)
        self._thread: threading.Thread | None = None

    # -- executor thread ------------------------------------------------------------------
    def on_ttc(self, msg: TimeReference) -> None:
        """A time to collision: kept as the newest if it is well-formed, else counted and logged (throttled)."""
        ttc = ttc_of(msg)
        self.ttc_received += 1
        if isinstance(ttc, str):
            self.ttc_refused += 1
            self.node.get_logger().warning(
                f"time to collision refused: {ttc} (at most one such line per {LOG_THROTTLE_S:g} s; "
                "all counted in the diagnostics)", throttle_duration_sec=LOG_THROTTLE_S)
            return
        with self._ttc_lock:
            self._ttc = ttc

    # -- input thread, holding the node's lock ---------------------------------------
    def offer(self, stepper: Stepper, t_ns: int, s: NodeSettings) -> None:
        """The sample at t_ns was published and a forecast is due: hand a copy of the state over, or count
        the forecast skipped while the thread is still busy."""
        if self._busy:
            self.skipped += 1
            self.skipped_total += 1
            return
        shape = (stepper.n, L.N_STATE)
        if self._x.shape != shape:  # a new stepper with another number of lanes
            self._x, self._aux = np.empty(shape), np.empty((stepper.n, L.N_AUX))
        stepper.copy_state(self._x, self._aux)
        self._request = _Request(stepper, self._x, self._aux, t_ns, s)
        self._busy = True
        self._wake.set()

    def take_window(self) -> dict[str, str]:
        """Diagnostics keys of the forecast since the last call."""
        lat = sorted(self.latency_s.popleft() for _ in range(len(self.latency_s)))
        total = self.published_total
        kv = {
            "forecast.published": str(total - self._reported),
            "forecast.skipped": str(self.skipped),
            "forecast.skipped_total": str(self.skipped_total),
            "forecast.failed_total": str(self.failed),
            "forecast.latency.median_s": f"{lat[(len(lat) - 1) // 2]:.6g}" if lat else "nan",
            "forecast.latency.max_s": f"{lat[-1]:.6g}" if lat else "nan",
            "forecast.ttc.used": str(self.ttc_used_total - self._ttc_used_reported),
            "forecast.ttc.received_total": str(self.ttc_received),
            "forecast.ttc.bad_total": str(self.ttc_refused + self.ttc_unusable),
            "forecast.ttc.stale_total": str(self.ttc_stale),
        }
        self.skipped = 0
        self._reported = total
        self._ttc_used_reported += int(kv["forecast.ttc.used"])
        return kv

    # -- life cycle -----------------------------------------------------------------------
    def start(self) -> None:
        if self._thread is None:
            self._stop = False
            self._thread = threading.Thread(target=self._run, name="occupant_forecast", daemon=True)
            self._thread.start()

    def stop(self) -> None:
        """Join the thread (a forecast under way finishes first); never called holding the node's lock."""
        if self._thread is not None:
            self._stop = True
            self._wake.set()
            self._thread.join()
            self._thread = None
            self._busy = False

    def destroy(self) -> None:
        self.stop()
        for pub in [*self._vector_pubs.values(), *self._peak_pubs.values(), *self._peak_time_pubs.values(),
                    self._benefit_pub]:
            self.node.destroy_publisher(pub)
        self.node.destroy_subscription(self._ttc_sub)

    # -- the forecast thread ---------------------------------------------------------------
    def _run(self) -> None:
        name_os_thread("occupant_fcast")
        try:
            os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), FORECAST_NICE)
        except OSError:  # not Linux, or refused: the thread runs at the node's priority
            pass
        while True:
            self._wake.wait()
            self._wake.clear()
            if self._stop:
                return
            req, self._request = self._request, None
            if req is None:
                continue
            try:
                self._forecast(req)
            except (OccupantError, ValueError) as exc:
                self.failed += 1
                self.node.get_logger().warning(f"forecast failed: {one_line(exc)}",
                                               throttle_duration_sec=LOG_THROTTLE_S)
            finally:
                self._busy = False

    def _ttc_for(self, t_ns: int, s: NodeSettings) -> tuple[float | None, int | None]:
        """(time to collision [s] after the sample at t_ns, collision time [ns]), or (None, None): no time to
        collision, a stale one, or one that has passed or lies beyond the horizon (counted, logged, dropped)."""
        with self._ttc_lock:
            ttc = self._ttc
            if ttc is None:
                return None, None
            rel = ttc_at(ttc, t_ns, s)
            if isinstance(rel, float):
                return rel, ttc.collision_ns
            self._ttc = None  # used up: it stays stale or passed
        if rel is None:
            self.ttc_stale += 1
        else:
            self.ttc_unusable += 1
            self.node.get_logger().warning(
                f"time to collision not used: {rel}; the forecast predicts the horizon's end (at most one such "
                f"line per {LOG_THROTTLE_S:g} s; all counted in the diagnostics)", throttle_duration_sec=LOG_THROTTLE_S)
        return None, None

    def _forecast(self, req: _Request) -> None:
        s = req.settings
        ttc_s, collision_ns = self._ttc_for(req.t_ns, s)
        res = req.stepper.forecast([profile_of(s)], s.forecast_horizon_s, ttc_s=ttc_s, state=(req.x, req.aux))
        values = summary(res)
        stamp_ns = collision_ns if collision_ns is not None else req.t_ns + _ns(res.t_eval - res.t0)
        msg = Vector3Stamped()
        msg.header.stamp = _time(stamp_ns)
        msg.header.frame_id = s.frame_id
        for name, pub in self._vector_pubs.items():
            msg.vector.x, msg.vector.y, msg.vector.z = (float(v) for v in values[name])
            pub.publish(msg)
        for name, pub in self._peak_pubs.items():
            pub.publish(Float64(data=float(values[name])))
        for body, pub in self._peak_time_pubs.items():
            pub.publish(_time(req.t_ns + _ns(float(values[f"peak/{body}/time"]) - res.t0)))
        self._benefit_pub.publish(Float64(data=float(values["err_benefit"])))
        self.latency_s.append((self._now_ns() - req.t_ns) / NS_PER_S)
        if ttc_s is not None:
            self.ttc_used_total += 1
        self.published_total += 1


def _peak_topic(name: str) -> str:
    """peak/<body> -> ~/forecast/peak/<body>_excursion; peak/<body>/<min|max> -> the family envelope's."""
    parts = name.split("/")
    if len(parts) == 2:
        return f"~/forecast/peak/{parts[1]}_excursion"
    return f"~/forecast/family/peak/{parts[1]}_excursion/{parts[2]}"


def _ns(seconds: float) -> int:
    return round(seconds * NS_PER_S)


def _time(t_ns: int) -> Time:
    sec, nanosec = divmod(t_ns, NS_PER_S)
    return Time(sec=int(sec), nanosec=int(nanosec))
