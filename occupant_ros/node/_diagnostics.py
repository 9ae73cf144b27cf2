"""The node's diagnostic_msgs/DiagnosticStatus: counters, latency, restraint state, and the level they imply."""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence
from dataclasses import dataclass

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

from ._conversion import NS_PER_S, REJECT_REASONS
from ._gate import RESTART_DIVERGED, RESTART_REASONS
from ._live import Window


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
    total_lost: int = 0
    max_input_loss: float = 1.0  # share of the window's samples
    max_latency_p99: float = math.inf  # s
    extra: Sequence[tuple[str, str]] = ()  # further keys (the forecast's), reported as they are
    sets_file: tuple[str, str] = ("", "")  # the parameter-set file's path and sha256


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
    kv.append(("input.lost", str(w.lost)))
    kv.append(("input.lost_total", str(c.total_lost)))
    kv.append(("input.from_bytes", str(w.from_bytes)))
    kv.append(("input.from_rclpy", str(w.from_rclpy)))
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
    kv.append(("parameter_sets.file", c.sets_file[0]))
    kv.append(("parameter_sets.sha256", c.sets_file[1]))
    kv.append(("belt", c.belt))
    kv.append(("belt.locked", "unknown" if c.locked is None else ",".join(str(bool(v)).lower() for v in c.locked)))
    kv.append(("err.signal", "none" if math.isnan(c.err_signal) else str(int(c.err_signal))))
    kv.append(("err.force_n", "unknown" if c.err_force is None else ",".join(_fmt(v) for v in c.err_force)))
    kv.append(("err.active", "unknown" if c.err_force is None else ",".join(str(v > 0.0).lower() for v in c.err_force)))
    kv.extend(c.extra)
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
    arrived = w.accepted + dropped
    if w.lost and w.lost > c.max_input_loss * (arrived + w.lost):
        warn.append(f"{w.lost} input samples lost before the node (of {arrived + w.lost})")
    if w.latency_s and (p99 := _quantile(w.latency_s, 0.99)) > c.max_latency_p99:
        warn.append(f"latency p99 {p99 * 1e3:.3g} ms above {c.max_latency_p99 * 1e3:g} ms")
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
