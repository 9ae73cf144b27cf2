"""Latency, drops and CPU of `occupant_node` at 1 kHz IMU input (single set, then family of 7).

Three processes, as in a vehicle: the node (python -m occupant_ros.node), a
publisher process that sends IMU messages stamped with the wall clock just
before publishing, and this process, which subscribes to head_displacement
(family mode: family/head_displacement/max, the last message the node
publishes per sample) and measures receive time - header stamp. That figure
includes both DDS hops and this process's own rclpy executor, so it bounds the
node's latency from above. The node's own stamp-to-publish latency (median and
p99 per 1 s window) and processing time come from its /diagnostics; CPU from
/proc/<pid>/stat (utime + stime).

    AMENT_PREFIX_PATH=.venv .venv/bin/python bench/bench_node_latency.py [--messages 10000]
        [--skip-family] [--marker-rate 30] [--node-prefix 'chrt -f 20']

Target (issue 3): p99 <= 1 ms and no message dropped, for one parameter set.
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
# DDS stays on loopback in a private domain (set before rclpy is imported).
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
if "--publish" not in sys.argv:  # the publisher process inherits the bench's domain
    os.environ["ROS_DOMAIN_ID"] = str(101 + os.getpid() % 100)
os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)

import rclpy  # noqa: E402
from builtin_interfaces.msg import Time  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import PointStamped  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402

NS = 1_000_000_000
TARGET_P99_S = 1e-3
RELIABLE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=20000, reliability=ReliabilityPolicy.RELIABLE)
FAMILY = ["DA", "DB", "DC", "DD", "DE", "DF", "DG"]
WARM_UP = 500  # messages before the measured ones


def publish_only(ns: str, warm_up: int, n_msgs: int, rate_hz: float) -> None:
    """Publisher process: wait for the node, send warm_up + n_msgs Imu at rate_hz, print the wall time."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("bench_publisher", context=ctx, namespace=ns)
    pub = node.create_publisher(Imu, "imu", RELIABLE)
    t_up = time.monotonic()
    while not pub.get_subscription_count() and time.monotonic() - t_up < 30:
        time.sleep(0.05)
    time.sleep(0.5)
    msg = Imu()
    msg.linear_acceleration.z = 9.81
    msg.angular_velocity.z = 0.1
    period = 1.0 / rate_hz
    wall = 0.0
    for count in (warm_up, n_msgs):
        start = time.monotonic()
        for k in range(count):
            delay = start + k * period - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            s = time.time_ns()
            msg.header.stamp = Time(sec=s // NS, nanosec=s % NS)
            msg.linear_acceleration.x = -6.0 if (k // 2000) % 2 else -1.0  # braking pulses
            pub.publish(msg)
        wall = time.monotonic() - start
        time.sleep(0.5)
    node.destroy_node()
    rclpy.shutdown(context=ctx)
    print(wall)


def cpu_seconds(pid: int) -> float:
    """utime + stime of a process [s] from /proc/<pid>/stat."""
    with open(f"/proc/{pid}/stat") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def pct(values: list[float], q: float) -> float:
    s = sorted(values)
    return s[min(len(s) - 1, int(round(q / 100.0 * (len(s) - 1))))]


def run_case(label: str, family: list[str], n_msgs: int, rate_hz: float, marker_rate: float = 30.0,
             node_prefix: tuple[str, ...] = ()) -> None:
    ns = "bench_" + ("family" if family else "single")
    args = ["-r", f"__ns:=/{ns}", "-p", f"marker_rate:={marker_rate!r}"]
    if family:
        args += ["-p", f"family:=[{','.join(family)}]"]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.Popen([*node_prefix, sys.executable, "-m", "occupant_ros.node", "--ros-args", *args], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("bench_client", context=ctx, namespace=ns)
    topic = "family/head_displacement/max" if family else "head_displacement"
    lat: list[float] = []
    measuring = threading.Event()
    received = [0]

    def on_out(msg: PointStamped) -> None:
        now = time.time_ns()
        received[0] += 1
        lat.append((now - (msg.header.stamp.sec * NS + msg.header.stamp.nanosec)) / NS)

    diag: list[dict[str, str]] = []

    def on_diag(arr: DiagnosticArray) -> None:
        for st in arr.status:
            if st.hardware_id == f"/{ns}/occupant_node" and measuring.is_set():
                diag.append({kv.key: kv.value for kv in st.values})

    node.create_subscription(PointStamped, topic, on_out, RELIABLE)
    node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 100)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    spin = threading.Thread(target=ex.spin, daemon=True)
    spin.start()
    # the publisher runs in a process of its own: in this one it would share the
    # GIL with the subscriber's executor and stamp messages it then sends late
    publisher = subprocess.Popen([sys.executable, __file__, "--publish", ns, str(WARM_UP), str(n_msgs), str(rate_hz)],
                                 env=env, stdout=subprocess.PIPE, text=True)
    try:
        t_up = time.monotonic()
        while not node.count_publishers(f"/{ns}/{topic}"):
            if proc.poll() is not None or time.monotonic() - t_up > 30:
                raise SystemExit(f"{label}: node did not start: {proc.stderr.read()}")
            time.sleep(0.05)
        measuring.set()
        cpu0, w0 = cpu_seconds(proc.pid), time.monotonic()
        out, _ = publisher.communicate(timeout=120 + 2 * n_msgs / rate_hz)
        wall = float(out.split()[-1])
        deadline = time.monotonic() + 5.0
        while received[0] < WARM_UP + n_msgs and time.monotonic() < deadline:
            time.sleep(0.05)
        cpu1, w1 = cpu_seconds(proc.pid), time.monotonic()
        time.sleep(1.2)  # one more diagnostics report
        measuring.clear()
    finally:
        if publisher.poll() is None:
            publisher.kill()
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()

    lat = lat[WARM_UP:]  # the first messages load the compiled kernel: not counted
    received[0] -= WARM_UP
    dropped = n_msgs - received[0]
    med, p99, mx = statistics.median(lat), pct(lat, 99.0), max(lat)
    proc_med = [float(d["processing.median_s"]) for d in diag if d["processing.median_s"] != "nan"]
    proc_max = [float(d["processing.max_s"]) for d in diag if d["processing.max_s"] != "nan"]
    node_lat = [float(d["latency.median_s"]) for d in diag if d["latency.median_s"] != "nan"]
    node_p99 = [float(d["latency.p99_s"]) for d in diag if d["latency.p99_s"] != "nan"]
    rejected = sum(int(v) for d in diag for k, v in d.items() if k.startswith("rejected."))
    cpu = (cpu1 - cpu0) / (w1 - w0)
    print(f"\n== {label}: {n_msgs} Imu messages at {rate_hz:g} Hz (achieved {n_msgs / wall:.0f} Hz) ==")
    print(f"stamp-to-receive latency (subscriber side): median {med * 1e3:.3f} ms, p99 {p99 * 1e3:.3f} ms, "
          f"max {mx * 1e3:.3f} ms; p99/target = {p99 / TARGET_P99_S:.2f}")
    if proc_med:
        print(f"node processing time (diagnostics, per 1 s window): median of medians "
              f"{statistics.median(proc_med) * 1e6:.0f} us, worst window max {max(proc_max) * 1e6:.0f} us")
    if node_lat:
        print(f"node stamp-to-publish latency (diagnostics, per 1 s window): median of medians "
              f"{statistics.median(node_lat) * 1e6:.0f} us, p99 median over windows "
              f"{statistics.median(node_p99) * 1e6:.0f} us, worst window p99 {max(node_p99) * 1e6:.0f} us "
              f"({sum(p <= TARGET_P99_S for p in node_p99)} of {len(node_p99)} windows meet {TARGET_P99_S * 1e3:g} ms)")
    print(f"dropped: {dropped} of {n_msgs} ({dropped / n_msgs:.2%}); node-side rejected: {rejected}; "
          f"target 0 -> {'met' if dropped == 0 else 'MISSED'}")
    print(f"node CPU: {cpu:.0%} of one core ({(cpu1 - cpu0) / n_msgs * 1e6:.0f} us CPU per message)")
    print(f"target p99 <= {TARGET_P99_S * 1e3:g} ms: {'met' if p99 <= TARGET_P99_S else 'MISSED'}")


def main() -> int:
    if len(sys.argv) > 1 and sys.argv[1] == "--publish":
        publish_only(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5]))
        return 0
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--messages", type=int, default=10000)
    ap.add_argument("--rate", type=float, default=1000.0)
    ap.add_argument("--skip-family", action="store_true")
    ap.add_argument("--marker-rate", type=float, default=30.0, help="node marker rate [Hz] (0 = none)")
    ap.add_argument("--node-prefix", default="", help="command prefix for the node, e.g. 'chrt -f 20'")
    a = ap.parse_args()
    extra = dict(marker_rate=a.marker_rate, node_prefix=tuple(a.node_prefix.split()))
    print(f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, cores: {os.cpu_count()}")
    run_case("single parameter set (DD)", [], a.messages, a.rate, **extra)
    if not a.skip_family:
        run_case(f"family mode ({len(FAMILY)} sets)", FAMILY, a.messages, a.rate, **extra)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
