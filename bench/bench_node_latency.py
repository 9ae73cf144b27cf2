"""Latency, drops and CPU of `occupant_node` at 1 kHz IMU input (single set, then family of 7).

Processes, as in a vehicle: the node (python -m occupant_ros.node), a
publisher process that sends IMU messages stamped with the wall clock just
before publishing, and this process, which takes head_displacement (family
mode: family/head_displacement/max, the last message the node publishes per
sample) on a thread of its own, as the node takes its input.

The target figure is the node's stamp-to-publish latency per sample: the DDS
source timestamp of the node's output (stamped by the middleware when the node
publishes) minus the input's header stamp, both on this machine's clock.
Stamp-to-receive here adds one DDS hop and is reported beside it. CPU comes
from /proc/<pid>/stat (utime + stime), read every 20 ms, and CPU per message is
taken over the measured phase (its first message sent to its last one
received), so the idle time around it does not count; processing time comes
from /diagnostics.

The live input path alone. The node names its input thread `in:imu` and its
forecast thread `occupant_fcast` (Linux thread names); their CPU comes from
/proc/<pid>/task/<tid>/stat over the same measured phase. The summary sets the
input thread's CPU per message against the executor relay of the same round
(goal <= 0.6 x with `--node-param forecast_enabled:=true`, the forecast at
50 Hz) beside the dropped samples and the forecast's stamp-to-publish median
from /diagnostics (goal <= 20 ms).

Machine freezes. On a virtual machine the hypervisor can stop a vCPU, or all
of them; then nothing on it runs, whatever its priority. One freeze probe per
CPU, pinned and at real-time priority (SCHED_FIFO 50, so no process of ours can
delay it), sleeps 1 ms at a time and logs every gap longer than FREEZE_S. A
freeze is a time when every CPU's probe was stalled at once. The report gives
the latency over every sample and, separately, over the samples whose
stamp-to-publish interval overlaps no freeze (and, for information, no stall
of any one CPU). The catch-up after a freeze is not excluded: it counts.

Publisher pacing. By default the publisher paces like rclcpp::Rate
(rclcpp/src/rclcpp/rate.cpp): when a whole period is missed it re-phases
instead of sending the missed messages in a burst, as a ROS 2 IMU driver on
that machine would. `--after-freeze burst` sends them all at once instead (a
sensor FIFO read out late). The number of re-phased periods is reported.

    AMENT_PREFIX_PATH=.venv .venv/bin/python bench/bench_node_latency.py [--messages 10000]
        [--rounds 1] [--skip-relay] [--skip-family] [--marker-rate 30] [--joint-state-rate 0]
        [--node-prefix 'chrt -f 20'] [--after-freeze skip|burst] [--node-param NAME:=VALUE]
        [--no-freeze-probes] [--dump /tmp/latency]

The publisher starts only once this process's reader is matched with the
node's writer and the node's first diagnostics have arrived; samples are
counted by stamp from the start of the measured phase.

Baseline. Before the node, each round runs two bare rclpy relays the same
way (publisher, subscriber, CPU from /proc): one turns each Imu into one
PointStamped through rclpy's executor, as Python messages; the other does the
same with serialized messages (raw=True subscription, bytes published). The
summary prints each case's CPU per message beside the executor relay's of the
same round, so the machine's load of the moment is in both. Rounds alternate
the order (relays first, then node first) so a drift of the load shows.

Targets: p99 <= 1 ms and no message dropped, for one parameter set; CPU per
message at most 0.5 x the executor relay for one set (every output at the
input rate), at most 0.75 x in family mode.
"""

from __future__ import annotations

import argparse
import bisect
import math
import os
import shutil
import signal
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))  # occupant_ros without an install
sys.path.insert(0, str(REPO / "test"))  # ros_helpers.ExecutorThread
# DDS stays on loopback in a private domain (set before rclpy is imported).
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
if not {"--publish", "--relay"} & set(sys.argv):  # the publisher and relay processes inherit the bench's domain
    os.environ["ROS_DOMAIN_ID"] = str(101 + os.getpid() % 100)
os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)

NS = 1_000_000_000
TARGET_P99_S = 1e-3
FAMILY = ["DA", "DB", "DC", "DD", "DE", "DF", "DG"]
WARM_UP = 500  # messages before the measured ones
FREEZE_S = 3e-3  # a probe gap longer than this is a stall of its CPU (3 sleeps)
PROBE_SLEEP_S = 1e-3

Interval = tuple[float, float]  # wall-clock seconds (time.time), start < end


# --------------------------------------------------------------------------- freeze probes
def probe_only(cpu: int) -> None:
    """Probe process: on `cpu`, sleep PROBE_SLEEP_S at a time until SIGINT, then print each gap > FREEZE_S."""
    os.sched_setaffinity(0, {cpu})
    # a bench started in the background of a non-interactive shell inherits SIGINT ignored: stop on it anyway
    signal.signal(signal.SIGINT, signal.default_int_handler)
    gaps: list[Interval] = []
    last = time.time()
    try:
        while True:
            time.sleep(PROBE_SLEEP_S)
            now = time.time()
            if now - last > FREEZE_S:
                gaps.append((last, now))
            last = now
    except KeyboardInterrupt:
        pass
    for a, b in gaps:
        print(f"{a:.6f} {b:.6f}")


def start_probes(enabled: bool) -> tuple[list[subprocess.Popen[str]], str]:
    """One probe per CPU, SCHED_FIFO 50 where allowed (root); returns the processes and how they run."""
    if not enabled:
        return [], "no probes"
    cpus = sorted(os.sched_getaffinity(0))
    rt = shutil.which("chrt") is not None and os.geteuid() == 0
    prefix = ["chrt", "-f", "50"] if rt else []
    procs = [subprocess.Popen([*prefix, sys.executable, __file__, "--probe", str(c)], stdout=subprocess.PIPE,
                              text=True) for c in cpus]
    return procs, f"{len(cpus)} probes, {'SCHED_FIFO 50' if rt else 'normal priority (not root: weaker evidence)'}"


def stop_probes(procs: list[subprocess.Popen[str]]) -> list[list[Interval]]:
    out = []
    for p in procs:
        p.send_signal(signal.SIGINT)
    for p in procs:
        try:
            text, _ = p.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            # a probe that does not answer its SIGINT gives no gaps: no freeze can be proven for the
            # round, so its "outside freezes" figures equal the all-samples ones (the stricter reading)
            p.kill()
            p.communicate()
            print("bench: a freeze probe did not stop on SIGINT; this round counts no freezes", file=sys.stderr)
            text = ""
        out.append([(float(a), float(b)) for a, b in (line.split() for line in text.splitlines() if line.strip())])
    return out


def intersect(a: list[Interval], b: list[Interval]) -> list[Interval]:
    """Intersection of two sorted lists of disjoint intervals."""
    out, i, j = [], 0, 0
    while i < len(a) and j < len(b):
        lo, hi = max(a[i][0], b[j][0]), min(a[i][1], b[j][1])
        if lo < hi:
            out.append((lo, hi))
        if a[i][1] < b[j][1]:
            i += 1
        else:
            j += 1
    return out


def union(a: list[Interval], b: list[Interval]) -> list[Interval]:
    """Union of two sorted lists of disjoint intervals, sorted and disjoint."""
    out: list[Interval] = []
    for lo, hi in sorted(a + b):
        if out and lo <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


def any_cpu_stalls(per_cpu: list[list[Interval]]) -> list[Interval]:
    """Times when at least one CPU's probe was stalled."""
    out: list[Interval] = []
    for gaps in per_cpu:
        out = union(out, gaps)
    return out


def machine_freezes(per_cpu: list[list[Interval]]) -> list[Interval]:
    """Times when every CPU's probe was stalled at once."""
    if not per_cpu:
        return []
    frozen = per_cpu[0]
    for gaps in per_cpu[1:]:
        frozen = intersect(frozen, gaps)
    return frozen


def overlaps(freezes: list[Interval], starts: list[float], a: float, b: float) -> bool:
    """Does [a, b] overlap a freeze? Freezes are sorted and disjoint, so their ends are sorted too."""
    k = bisect.bisect_left(starts, b)  # freezes[:k] start before b
    return k > 0 and freezes[k - 1][1] > a


# --------------------------------------------------------------------------- publisher
def publish_only(ns: str, warm_up: int, n_msgs: int, rate_hz: float, burst: bool) -> None:
    """Publisher process: wait for the node, send warm_up + n_msgs Imu at rate_hz, print wall time and re-phases."""
    import rclpy
    from builtin_interfaces.msg import Time
    from sensor_msgs.msg import Imu

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("bench_publisher", context=ctx, namespace=ns)
    pub = node.create_publisher(Imu, "imu", reliable_qos())
    t_up = time.monotonic()
    while not pub.get_subscription_count() and time.monotonic() - t_up < 30:
        time.sleep(0.05)
    time.sleep(0.5)
    msg = Imu()
    msg.linear_acceleration.z = 9.81
    msg.angular_velocity.z = 0.1
    period = 1.0 / rate_hz
    wall, rephased, t_measured = 0.0, 0, 0.0
    sent_ns: list[int] = []  # stamp to publish() returned, per measured message
    for count in (warm_up, n_msgs):
        start = time.monotonic()
        t_measured = time.time()
        sent_ns.clear()
        due = start
        rephased = 0
        for k in range(count):
            now = time.monotonic()
            if now < due:
                time.sleep(due - now)
            elif not burst and now > due + period:
                # rclcpp::Rate: a whole cycle missed -> re-phase, do not catch up
                rephased += int((now - due) / period)
                due = now
            s = time.time_ns()
            msg.header.stamp = Time(sec=s // NS, nanosec=s % NS)
            msg.linear_acceleration.x = -6.0 if (k // 2000) % 2 else -1.0  # braking pulses
            pub.publish(msg)
            sent_ns.append(time.time_ns() - s)
            due += period
        wall = time.monotonic() - start
        time.sleep(0.5)
    node.destroy_node()
    rclpy.shutdown(context=ctx)
    sent_ns.sort()
    print(sent_ns[len(sent_ns) // 2], sent_ns[int(0.99 * (len(sent_ns) - 1))], sent_ns[-1])
    print(wall, rephased, t_measured)


def relay_only(mode: str, ns: str) -> None:
    """Relay process, the baseline: each Imu on `imu` becomes one PointStamped on `relay`, through rclpy's executor.

    mode "executor": messages as rclpy's Python objects. mode "raw": the same
    subscription with raw=True, the stamp and the acceleration read from the
    serialized Imu and packed into a serialized PointStamped made once, which
    is published as bytes. The input QoS is the node's; the output is reliable.
    """
    import struct

    import rclpy
    from geometry_msgs.msg import PointStamped
    from rclpy.executors import ExternalShutdownException
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import Imu

    from occupant_ros.node._occupant_node import INPUT_QOS, OUTPUT_QOS

    rclpy.init()
    node = rclpy.create_node("bench_relay", namespace=ns)
    pub = node.create_publisher(PointStamped, "relay", OUTPUT_QOS)
    if mode == "raw":
        template = PointStamped()
        template.header.frame_id = "base_link"
        out = bytearray(serialize_message(template))
        at = len(out) - 24  # point x, y, z: the last 24 bytes

        def on_raw(data: bytes) -> None:
            n = struct.unpack_from("<I", data, 12)[0]  # frame_id length, after the 4-byte encapsulation
            o = 4 + ((8 + 4 + n + 7) & ~7)  # orientation, 8-aligned relative to the payload start
            out[4:12] = data[4:12]  # stamp
            out[at:at + 24] = data[o + 200:o + 224]  # linear_acceleration
            pub.publish(bytes(out))

        node.create_subscription(Imu, "imu", on_raw, INPUT_QOS, raw=True)
    else:
        msg = PointStamped()
        msg.header.frame_id = "base_link"

        def on_msg(imu: Imu) -> None:
            msg.header.stamp = imu.header.stamp
            a = imu.linear_acceleration
            msg.point.x, msg.point.y, msg.point.z = a.x, a.y, a.z
            pub.publish(msg)

        node.create_subscription(Imu, "imu", on_msg, INPUT_QOS)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def reliable_qos():
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=20000, reliability=ReliabilityPolicy.RELIABLE)


# --------------------------------------------------------------------------- one case
def cpu_seconds(pid: int, tid: int | None = None) -> float:
    """utime + stime of a process [s] from /proc/<pid>/stat, or of one of its threads (/proc/<pid>/task/<tid>/stat)."""
    with open(f"/proc/{pid}/stat" if tid is None else f"/proc/{pid}/task/{tid}/stat") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class CpuTrack:
    """utime + stime of a process, read every PERIOD_S in a thread, so CPU over any interval can be taken."""

    PERIOD_S = 0.02

    def __init__(self, pid: int, tid: int | None = None) -> None:
        self.pid, self.tid = pid, tid
        self.readings: list[tuple[float, float]] = []  # (time.time(), CPU seconds)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                self.readings.append((time.time(), cpu_seconds(self.pid, self.tid)))
            except OSError:  # the thread or process has ended: its CPU stays where it was
                return
            self._stop.wait(self.PERIOD_S)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join()

    def at(self, t: float) -> float:
        """CPU seconds at wall time t, linear between readings (the kernel counts in 10 ms ticks)."""
        times = [a for a, _ in self.readings]
        k = min(max(bisect.bisect_left(times, t), 1), len(times) - 1)
        (t0, c0), (t1, c1) = self.readings[k - 1], self.readings[k]
        return c0 + (c1 - c0) * (min(max(t, t0), t1) - t0) / (t1 - t0) if t1 > t0 else c1

    def between(self, t0: float, t1: float) -> float:
        return self.at(t1) - self.at(t0)


def thread_id(pid: int, name: str) -> int | None:
    """The id of pid's thread named `name` (Linux: /proc/<pid>/task/<tid>/comm), or None."""
    try:
        for tid in os.listdir(f"/proc/{pid}/task"):
            with open(f"/proc/{pid}/task/{tid}/comm") as fh:
                if fh.read().strip() == name:
                    return int(tid)
    except OSError:
        pass
    return None


# the node's threads named by occupant_ros (input_thread.name_os_thread): the input path and the forecast
INPUT_THREAD = "in:imu"
FORECAST_THREAD = "occupant_fcast"


def pct(values: list[float], q: float) -> float:
    s = sorted(values)
    return s[min(len(s) - 1, int(round(q / 100.0 * (len(s) - 1))))]


RELAYS = ("executor", "raw")


def run_case(label: str, family: list[str], n_msgs: int, rate_hz: float, marker_rate: float = 30.0,
             joint_state_rate: float = 0.0,
             node_prefix: tuple[str, ...] = (), burst: bool = False, probes: bool = True,
             dump: Path | None = None, relay: str | None = None, repo: Path = REPO,
             node_params: tuple[str, ...] = ()) -> dict[str, float]:
    """One process under test (the node from `repo`, or with `relay` a bare relay): its figures, printed and returned."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PointStamped, Vector3Stamped
    from rclpy.executors import SingleThreadedExecutor
    from ros_helpers import ExecutorThread

    from occupant_ros.node._input_thread import InputThread

    ns = "bench_" + (f"relay_{relay}" if relay else "family" if family else "single")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(repo), os.environ.get("PYTHONPATH", "")]))
    if relay:
        cmd = [sys.executable, __file__, "--relay", relay, ns]
    else:
        args = ["-r", f"__ns:=/{ns}", "-p", f"marker_rate:={marker_rate!r}"]
        if joint_state_rate:  # the node's default is every sample; older trees lack the parameter
            args += ["-p", f"joint_state_rate:={joint_state_rate!r}"]
        if family:
            args += ["-p", f"family:=[{','.join(family)}]"]
        for p in node_params:
            args += ["-p", p]
        cmd = [sys.executable, "-m", "occupant_ros.node", "--ros-args", *args]
    # cwd: `python -m` puts the working directory first on sys.path, before PYTHONPATH
    proc = subprocess.Popen([*node_prefix, *cmd], env=env, cwd=repo,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("bench_client", context=ctx, namespace=ns)
    topic = "relay" if relay else "family/head_displacement/max" if family else "head_displacement"
    out_type = PointStamped if relay else Vector3Stamped
    # (stamp, node publish = DDS source timestamp, receive) wall-clock seconds
    samples: list[tuple[float, float, float]] = []
    measuring = threading.Event()

    def on_out(msg: Vector3Stamped | PointStamped, info: dict[str, int]) -> None:
        now = time.time_ns()
        samples.append(((msg.header.stamp.sec * NS + msg.header.stamp.nanosec) / NS, info["source_timestamp"] / NS,
                        now / NS))

    diag: list[dict[str, str]] = []

    diag_seen = threading.Event()

    def on_diag(arr: DiagnosticArray) -> None:
        for st in arr.status:
            if st.hardware_id == f"/{ns}/occupant_node":
                diag_seen.set()
                if measuring.is_set():
                    diag.append({kv.key: kv.value for kv in st.values})

    # the outputs are taken as the node takes its input (own thread and wait set):
    # rclpy's executor would add its own per-message cost to the figure
    errors: list[BaseException] = []
    outputs = InputThread(node, out_type, topic, reliable_qos(), on_out, threading.Lock(), errors.append,
                          with_info=True)
    node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 100)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    spinner = ExecutorThread(ex)
    probe_procs, probe_kind = start_probes(probes)
    publisher: subprocess.Popen[str] | None = None
    try:
        t_up = time.monotonic()
        # every sample must reach this process: wait until its reader is matched with
        # the node's writer and the first diagnostics have arrived (a relay has none)
        while not (outputs.publisher_count and (relay or diag_seen.is_set())):
            if proc.poll() is not None or time.monotonic() - t_up > 30:
                raise SystemExit(f"{label}: node did not start")
            time.sleep(0.05)
        measuring.set()
        # the publisher runs in a process of its own: in this one it would share the
        # GIL with the subscriber's threads and stamp messages it then sends late
        publisher = subprocess.Popen([sys.executable, __file__, "--publish", ns, str(WARM_UP), str(n_msgs),
                                      str(rate_hz), "burst" if burst else "skip"],
                                     env=env, stdout=subprocess.PIPE, text=True)
        cpu0, w0 = cpu_seconds(proc.pid), time.monotonic()
        cpu_track = CpuTrack(proc.pid)
        # the node's live input path alone, and its forecast thread (none for a relay or an older tree)
        thread_tracks = {} if relay else {
            k: CpuTrack(proc.pid, tid) for k, name in (("input", INPUT_THREAD), ("forecast", FORECAST_THREAD))
            if (tid := thread_id(proc.pid, name)) is not None}
        out, _ = publisher.communicate(timeout=120 + 2 * n_msgs / rate_hz)
        lines = out.split("\n")
        sent = [int(v) / NS for v in lines[-3].split()]  # publisher: stamp to publish() returned
        wall, rephased, t_measured = float(lines[-2].split()[0]), int(lines[-2].split()[1]), float(lines[-2].split()[2])
        deadline = time.monotonic() + 5.0
        while sum(s >= t_measured for s, _, _ in samples[-n_msgs:]) < n_msgs and time.monotonic() < deadline:
            time.sleep(0.05)
        cpu1, w1 = cpu_seconds(proc.pid), time.monotonic()
        cpu_track.stop()
        for track in thread_tracks.values():
            track.stop()
        if not relay:
            time.sleep(1.2)  # one more diagnostics report
        measuring.clear()
    finally:
        if publisher is not None and publisher.poll() is None:
            publisher.kill()
        per_cpu = stop_probes(probe_procs)
        outputs.destroy()
        spinner.stop()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
        proc.send_signal(signal.SIGINT)
        try:
            _, err = proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            _, err = proc.communicate()
        if proc.returncode not in (0, -signal.SIGINT):
            print(f"{label}: the node exited with {proc.returncode}:\n{err}", file=sys.stderr)

    if errors:
        raise SystemExit(f"{label}: the bench's output thread failed: {errors[0]!r}")
    measured = [x for x in samples if x[0] >= t_measured]  # the warm-up is not counted
    rejected = sum(int(v) for d in diag for k, v in d.items() if k.startswith("rejected."))
    accepted = sum(int(d["input.accepted"]) for d in diag) if diag else -1  # includes the warm-up messages
    proc_med = [float(d["processing.median_s"]) for d in diag if d["processing.median_s"] != "nan"]
    print(f"\n== {label}: {n_msgs} Imu messages at {rate_hz:g} Hz (achieved {n_msgs / wall:.0f} Hz; "
          f"{rephased} periods re-phased after freezes, pacing '{'burst' if burst else 'skip'}') ==")
    print(f"publisher, stamp to publish() returned: median {sent[0] * 1e3:.3f} ms, p99 {sent[1] * 1e3:.3f} ms, "
          f"max {sent[2] * 1e3:.3f} ms (counted in the node's latency)")
    verdict = summarise(measured, per_cpu, probe_kind)
    if dump is not None:
        write_dump(dump, measured, per_cpu)
    if proc_med:
        proc_p99 = [float(d["processing.p99_s"]) for d in diag if d["processing.p99_s"] != "nan"]
        proc_max = [float(d["processing.max_s"]) for d in diag if d["processing.max_s"] != "nan"]
        print(f"node processing per sample (diagnostics, 1 s windows): median of medians "
              f"{statistics.median(proc_med) * 1e6:.0f} us, median p99 {statistics.median(proc_p99) * 1e6:.0f} us, "
              f"window maxima {' '.join(f'{m * 1e3:.1f}' for m in proc_max)} ms")
    fc_med = [float(d["forecast.latency.median_s"]) for d in diag if d.get("forecast.latency.median_s", "nan") != "nan"]
    if fc_med:
        print(f"forecast (diagnostics, 1 s windows): published {sum(int(d['forecast.published']) for d in diag)}, "
              f"skipped {sum(int(d['forecast.skipped']) for d in diag)}, stamp to publish median of medians "
              f"{statistics.median(fc_med) * 1e3:.2f} ms")
    dropped = n_msgs - len(measured)
    print(f"dropped: {dropped} of {n_msgs} ({dropped / n_msgs:.2%}); node integrated {accepted} of "
          f"{WARM_UP + n_msgs} (warm-up included), rejected {rejected}; "
          f"target 0 -> {'met' if dropped == 0 else 'MISSED'}")
    # the measured phase only: from the publisher's first measured message to the last one's arrival here
    t_end = max((r for _, _, r in measured), default=t_measured)
    cpu_per_msg = cpu_track.between(t_measured, t_end) / len(measured) if measured else math.nan
    print(f"{'relay' if relay else 'node'} CPU: {cpu_per_msg * 1e6:.0f} us per message over the measured phase "
          f"({cpu_track.between(t_measured, t_end) / (t_end - t_measured):.0%} of one core); "
          f"{(cpu1 - cpu0) / n_msgs * 1e6:.0f} us per message counting the warm-up and the idle time around it "
          f"({(cpu1 - cpu0) / (w1 - w0):.0%} of one core)")
    threads: dict[str, float] = {}
    for k, track in thread_tracks.items():
        threads[f"{k}_cpu_per_msg_s"] = track.between(t_measured, t_end) / len(measured) if measured else math.nan
        print(f"node {k} thread alone ({INPUT_THREAD if k == 'input' else FORECAST_THREAD}, /proc task stat): "
              f"{threads[f'{k}_cpu_per_msg_s'] * 1e6:.0f} us per message over the measured phase "
              f"({track.between(t_measured, t_end) / (t_end - t_measured):.0%} of one core)")
    fc_p50 = statistics.median(fc_med) if fc_med else math.nan
    print(verdict[0])
    return {"cpu_per_msg_s": cpu_per_msg, "dropped": dropped, "forecast_p50_s": fc_p50, **threads, **verdict[1]}


def write_dump(path: Path, measured: list[tuple[float, float, float]], per_cpu: list[list[Interval]]) -> None:
    """CSV for a closer look: one row per sample, then one per probe gap (kind = cpu<N>)."""
    with open(path, "w") as fh:
        fh.write("kind,t0_s,t1_s,t2_s\n")
        for s, p, r in measured:
            fh.write(f"sample,{s:.6f},{p:.6f},{r:.6f}\n")
        for cpu, gaps in enumerate(per_cpu):
            for a, b in gaps:
                fh.write(f"cpu{cpu},{a:.6f},{b:.6f},\n")
    print(f"samples and probe gaps written to {path}")


def _stats(values: list[float]) -> str:
    if not values:
        return "no samples"
    return (f"median {statistics.median(values) * 1e3:.3f} ms, p99 {pct(values, 99.0) * 1e3:.3f} ms, "
            f"max {max(values) * 1e3:.3f} ms")


def late_samples_by_stall(measured: list[tuple[float, float, float]], stalls: list[Interval]) -> dict[str, int]:
    """Samples over the target, by where they are relative to the CPU stalls the probes saw."""
    ends = [b for _, b in stalls]
    starts = [a for a, _ in stalls]
    out = {"overlapping a CPU stall": 0, "within 20 ms after one": 0, "20-100 ms after one": 0, "elsewhere": 0}
    for s, p, _ in measured:
        if p - s <= TARGET_P99_S:
            continue
        if overlaps(stalls, starts, s, p):
            out["overlapping a CPU stall"] += 1
            continue
        k = bisect.bisect_right(ends, s) - 1
        since = s - ends[k] if k >= 0 else math.inf
        key = "within 20 ms after one" if since < 0.02 else "20-100 ms after one" if since < 0.1 else "elsewhere"
        out[key] += 1
    return out


def summarise(measured: list[tuple[float, float, float]], per_cpu: list[list[Interval]],
              probe_kind: str) -> tuple[str, dict[str, float]]:
    """Print the latency figures, all samples and outside freezes; return the verdict line and the figures.

    measured: (stamp, node publish, receive) per sample [s, wall clock]. The
    node's stamp-to-publish is the target figure: publish is the DDS source
    timestamp of the node's head_displacement message.
    """
    t_lo, t_hi = measured[0][0], measured[-1][2]
    freezes = [f for f in machine_freezes(per_cpu) if f[1] > t_lo and f[0] < t_hi]
    stalls = [f for f in any_cpu_stalls(per_cpu) if f[1] > t_lo and f[0] < t_hi]
    print(f"machine freezes ({probe_kind}; every CPU stalled > {FREEZE_S * 1e3:g} ms at once): {len(freezes)}, "
          f"{sum(b - a for a, b in freezes) * 1e3:.0f} ms in {t_hi - t_lo:.1f} s, largest "
          f"{max((b - a for a, b in freezes), default=0.0) * 1e3:.0f} ms; some CPU stalled: "
          f"{sum(b - a for a, b in stalls) * 1e3:.0f} ms")
    node = [p - s for s, p, _ in measured]
    f_starts, s_starts = [f[0] for f in freezes], [f[0] for f in stalls]
    node_clear = [p - s for s, p, _ in measured if not overlaps(freezes, f_starts, s, p)]
    node_no_stall = [p - s for s, p, _ in measured if not overlaps(stalls, s_starts, s, p)]
    recv = [r - s for s, _, r in measured]
    recv_clear = [r - s for s, _, r in measured if not overlaps(freezes, f_starts, s, r)]
    print(f"node stamp-to-publish, all {len(node)} samples: {_stats(node)}")
    print(f"  the {len(node_clear)} not overlapping a freeze: {_stats(node_clear)}")
    print(f"  the {len(node_no_stall)} not overlapping a stall of any CPU: {_stats(node_no_stall)}")
    print(f"  where the {sum(p - s > TARGET_P99_S for s, p, _ in measured)} samples over {TARGET_P99_S * 1e3:g} ms are: "
          + ", ".join(f"{n} {what}" for what, n in late_samples_by_stall(measured, stalls).items()))
    print(f"stamp-to-receive at this subscriber (one DDS hop more), all: {_stats(recv)}; "
          f"outside freezes: {_stats(recv_clear)}")
    p99, p99_clear = pct(node, 99.0), pct(node_clear, 99.0)
    figures = {"median_s": statistics.median(node), "p99_s": p99, "p99_clear_s": p99_clear,
               "p99_no_stall_s": pct(node_no_stall, 99.0) if node_no_stall else math.nan}
    return (f"target p99 <= {TARGET_P99_S * 1e3:g} ms (node stamp-to-publish): all samples "
            f"{'met' if p99 <= TARGET_P99_S else 'MISSED'} ({p99 / TARGET_P99_S:.2f} x target), outside machine freezes "
            f"{'met' if p99_clear <= TARGET_P99_S else 'MISSED'} ({p99_clear / TARGET_P99_S:.2f} x target)"), figures


def machine_only(seconds: float) -> int:
    """The freeze probes alone: how often this machine stops, with none of our processes running."""
    procs, kind = start_probes(True)
    time.sleep(seconds)
    per_cpu = stop_probes(procs)
    freezes, stalls = machine_freezes(per_cpu), any_cpu_stalls(per_cpu)
    print(f"idle machine, {seconds:g} s, {kind}: {len(freezes)} freezes (every CPU stalled > {FREEZE_S * 1e3:g} ms at "
          f"once) totalling {sum(b - a for a, b in freezes) * 1e3:.0f} ms, largest "
          f"{max((b - a for a, b in freezes), default=0.0) * 1e3:.0f} ms; some CPU stalled for "
          f"{sum(b - a for a, b in stalls) * 1e3:.0f} ms, longest {max((b - a for a, b in stalls), default=0.0) * 1e3:.0f} ms")
    # at 1 kHz, p99 <= 1 ms over 10 s allows 100 late samples: one 100 ms freeze alone spends that
    print(f"freezes of 100 ms or more per 10 s: {10.0 * sum(b - a >= 0.1 for a, b in freezes) / seconds:.1f}")
    return 0


# CPU per message against the executor relay of the same round (the goal)
GOAL_SINGLE_RATIO = 0.5
GOAL_FAMILY_RATIO = 0.75
# the input thread alone (live path) against the executor relay, with the forecast at 50 Hz; and the
# forecast's stamp-to-publish median
GOAL_INPUT_THREAD_RATIO = 0.6
GOAL_FORECAST_P50_S = 0.020


def print_summary(rounds: list[dict[str, dict[str, float]]]) -> None:
    """One line per case and round: CPU per message, its ratio to the executor relay, p99s; then the verdicts."""
    goals = {"single": GOAL_SINGLE_RATIO, "family": GOAL_FAMILY_RATIO}
    print("\n== summary: CPU per message against the bare executor relay of the same round ==")
    print(f"{'round':>5} {'case':<16} {'CPU/msg':>9} {'x relay':>8} {'goal':>6} {'median':>8} {'p99':>8} "
          f"{'p99 clear':>9} {'dropped':>7}")
    ratios: dict[str, list[float]] = {}
    clear_met: dict[str, list[bool]] = {}
    for k, cases in enumerate(rounds, 1):
        base = cases.get("relay executor", {}).get("cpu_per_msg_s", math.nan)
        for name, f in cases.items():
            ratio = f["cpu_per_msg_s"] / base
            goal = goals.get(name.split(" @")[0])
            ratios.setdefault(name, []).append(ratio)
            clear_met.setdefault(name, []).append(f["p99_clear_s"] <= TARGET_P99_S)
            verdict = "" if goal is None else ("met" if ratio <= goal else "MISSED")
            print(f"{k:>5} {name:<16} {f['cpu_per_msg_s'] * 1e6:>6.0f} us {ratio:>8.2f} {verdict:>6} "
                  f"{f['median_s'] * 1e3:>5.2f} ms {f['p99_s'] * 1e3:>5.2f} ms {f['p99_clear_s'] * 1e3:>6.2f} ms "
                  f"{f['dropped']:>7.0f}")
    for k, cases in enumerate(rounds, 1):
        base = cases.get("relay executor", {}).get("cpu_per_msg_s", math.nan)
        for name, f in cases.items():
            if "input_cpu_per_msg_s" in f:
                r = f["input_cpu_per_msg_s"] / base
                fc = f.get("forecast_p50_s", math.nan)
                fc_text = "" if math.isnan(fc) else (
                    f"; forecast p50 {fc * 1e3:.1f} ms (goal <= {GOAL_FORECAST_P50_S * 1e3:g} ms with the forecast "
                    f"on: {'met' if fc <= GOAL_FORECAST_P50_S else 'MISSED'})")
                print(f"round {k} {name}: live input thread alone {f['input_cpu_per_msg_s'] * 1e6:.0f} us per message, "
                      f"{r:.2f} x relay (goal <= {GOAL_INPUT_THREAD_RATIO:g} with the forecast at 50 Hz: "
                      f"{'met' if r <= GOAL_INPUT_THREAD_RATIO else 'MISSED'}); dropped {f['dropped']:.0f}{fc_text}")
    for name, rs in ratios.items():
        goal = goals.get(name.split(" @")[0])
        tail = "" if goal is None else f" (goal <= {goal:g}: met in {sum(r <= goal for r in rs)} of {len(rs)})"
        print(f"{name}: CPU x relay, median over {len(rs)} rounds {statistics.median(rs):.2f}{tail}; "
              f"p99 outside freezes <= {TARGET_P99_S * 1e3:g} ms in {sum(clear_met[name])} of {len(rs)}")


def main() -> int:
    if len(sys.argv) > 1 and sys.argv[1] == "--publish":
        publish_only(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5]), sys.argv[6] == "burst")
        return 0
    if len(sys.argv) > 1 and sys.argv[1] == "--probe":
        probe_only(int(sys.argv[2]))
        return 0
    if len(sys.argv) > 1 and sys.argv[1] == "--relay":
        relay_only(sys.argv[2], sys.argv[3])
        return 0
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--messages", type=int, default=10000)
    ap.add_argument("--rate", type=float, default=1000.0)
    ap.add_argument("--rounds", type=int, default=1,
                    help="repeat every case this often, in alternating order (relays, node / node, relays)")
    ap.add_argument("--skip-family", action="store_true")
    ap.add_argument("--skip-relay", action="store_true", help="no bare-relay baseline (no ratios)")
    ap.add_argument("--compare-repo", type=Path, metavar="DIR",
                    help="also run the node from this source tree (e.g. an export of another commit) in every round")
    ap.add_argument("--marker-rate", type=float, default=30.0, help="node marker rate [Hz] (0 = none)")
    ap.add_argument("--joint-state-rate", type=float, default=0.0,
                    help="node joint_states rate [Hz] (0 = every sample, the default; the goal is for every output at "
                         "the input rate)")
    ap.add_argument("--node-prefix", default="", help="command prefix for the node, e.g. 'chrt -f 20'")
    ap.add_argument("--after-freeze", choices=("skip", "burst"), default="skip",
                    help="publisher pacing after a missed period: re-phase like rclcpp::Rate, or send the backlog")
    ap.add_argument("--no-freeze-probes", action="store_true", help="run without the freeze probes")
    ap.add_argument("--node-param", action="append", default=[], metavar="NAME:=VALUE",
                    help="a further node parameter, e.g. forecast_enabled:=true (repeatable)")
    ap.add_argument("--dump", type=Path, help="write samples and probe gaps to <DUMP>-single.csv / -family.csv")
    ap.add_argument("--machine-only", type=float, metavar="SECONDS",
                    help="only run the freeze probes for SECONDS on the otherwise idle machine, and report")
    a = ap.parse_args()
    if a.machine_only is not None:
        return machine_only(a.machine_only)
    extra = dict(marker_rate=a.marker_rate, joint_state_rate=a.joint_state_rate,
                 node_prefix=tuple(a.node_prefix.split()), burst=a.after_freeze == "burst",
                 probes=not a.no_freeze_probes, node_params=tuple(a.node_param))
    print(f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, cores: {os.cpu_count()}, "
          f"FASTDDS_BUILTIN_TRANSPORTS={os.environ.get('FASTDDS_BUILTIN_TRANSPORTS', '(unset: SHM + UDPv4)')}")

    def dump(case: str) -> Path | None:
        return None if a.dump is None else a.dump.with_name(f"{a.dump.stem}-{case}.csv")

    cases: list[tuple[str, Any]] = []
    if not a.skip_relay:
        for relay in RELAYS:
            cases.append((f"relay {relay}", lambda r=relay: run_case(
                f"bare rclpy relay ({r}: Imu -> PointStamped)", [], a.messages, a.rate, **extra, relay=r)))
    cases.append(("single", lambda: run_case("single parameter set (DD)", [], a.messages, a.rate, **extra,
                                             dump=dump("single"))))
    if not a.skip_family:
        cases.append(("family", lambda: run_case(f"family mode ({len(FAMILY)} sets)", FAMILY, a.messages, a.rate,
                                                 **extra, dump=dump("family"))))
    if a.compare_repo is not None:  # each right after its counterpart from this tree
        other = a.compare_repo.resolve()
        for at, (name, family) in ((3, ("single", [])), (5, ("family", FAMILY))):
            if family and a.skip_family:
                continue
            label = f"{'family mode (7 sets)' if family else 'single parameter set (DD)'}, node from {other}"
            cases.insert(at if not a.skip_relay else at - 2, (f"{name} @{other.name}", lambda lb=label, f=family: run_case(
                lb, f, a.messages, a.rate, **extra, repo=other)))
    rounds: list[dict[str, dict[str, float]]] = []
    for k in range(a.rounds):
        order = cases if k % 2 == 0 else cases[::-1]
        rounds.append({name: case() for name, case in order})
    if not a.skip_relay:
        print_summary(rounds)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
