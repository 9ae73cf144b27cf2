"""Python cost of one sample in `occupant_node`, in one process, warm: one set and the family of 7.

The node is built in this process (its own context, a private DDS domain on
loopback, no subscriber) and its input handling is called directly with
serialized Imu messages, as the input thread calls it: `_on_input` and then
`_between_samples`, holding the node's lock. Nothing travels through DDS into
the node, so this is the floor of the sample path's own work: reading the Imu,
the gate, the model step, filling and publishing every output (all seven at
the input rate, markers at 30 Hz). bench_node_latency.py measures the whole
process under a 1 kHz stream, where the thread also wakes with cold caches.

    AMENT_PREFIX_PATH=.venv .venv/bin/python bench/bench_node_sample.py [--messages 20000] [--rounds 5]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
# DDS stays on loopback in a private domain (set before rclpy is imported)
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ["ROS_DOMAIN_ID"] = str(101 + os.getpid() % 100)
os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)

FAMILY = ["DA", "DB", "DC", "DD", "DE", "DF", "DG"]


def per_sample(family: list[str], n: int, rounds: int) -> list[float]:
    """Seconds per sample, one figure per round (the model reset before each)."""
    import rclpy
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import Imu

    from occupant_ros.node._gate import RESTART_SERVICE
    from occupant_ros.node._occupant_node import OccupantNode

    ctx = rclpy.Context()
    args = ["bench", "--ros-args", "-p", "marker_rate:=30.0"]
    if family:
        args += ["-p", f"family:=[{','.join(family)}]"]
    rclpy.init(context=ctx, args=args)
    try:
        node = OccupantNode(context=ctx)
        core = node.core
        msg = Imu()
        msg.header.frame_id = "imu_link"
        data = []
        for i in range(n):  # 1 kHz stamps; a braking pulse after 0.5 s, so the belt locks
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(10**9 + i * 10**6, 10**9)
            msg.linear_acceleration.x = -9.0 if i > 500 else 0.0
            data.append(serialize_message(msg))
        lock, on_input, between = core._lock, core._on_input, core._between_samples
        times = []
        for _ in range(rounds + 1):  # the first round warms up
            with lock:
                core.live.restart(RESTART_SERVICE)
            t0 = time.perf_counter()
            for i, d in enumerate(data):
                with lock:
                    on_input(d, {"publication_sequence_number": i})
                    between()
            times.append((time.perf_counter() - t0) / n)
        node.destroy_node()
        return times[1:]
    finally:
        rclpy.try_shutdown(context=ctx)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--messages", type=int, default=20000)
    ap.add_argument("--rounds", type=int, default=5)
    a = ap.parse_args()
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    for label, family in (("one set (DD)", []), (f"family of {len(FAMILY)}", FAMILY)):
        t = per_sample(family, a.messages, a.rounds)
        print(f"{label}: median {statistics.median(t) * 1e6:.1f} us per sample "
              f"(rounds {' '.join(f'{x * 1e6:.1f}' for x in t)}), {a.messages} samples a round")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
