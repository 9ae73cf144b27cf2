#!/usr/bin/env python3
"""`make demo` part 2: play a bundled recording through a running occupant_node and compare with `occupant replay`.

Starts occupant_node as a subprocess (imu:=/vehicle/imu, err_command:=/vehicle/err_command,
the recording's occupant/belt/sensor_to_hip as parameters), plays the recording
in-process with occupant_ros.cli._play.RecordingPlayer, collects what the node publishes,
runs the offline replay on the same file, and prints both side by side.
Exit 0 when they agree within the tolerances below, 1 when not, 2 on a setup error.

DDS stays on loopback (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) in a private
ROS_DOMAIN_ID derived from this process id, for this process and the node.
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

# Before rclpy is imported anywhere: DDS reads these at init.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ["ROS_DOMAIN_ID"] = os.environ.get("OCCUPANT_DEMO_DOMAIN_ID", str(120 + os.getpid() % 100))
os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "test"))  # ros_helpers.ExecutorThread

import numpy as np  # noqa: E402

DEFAULT_BAG = REPO / "bags" / "safer_longitudinal_braking_standard.mcap"
NODE_START_TIMEOUT_S = 120.0  # first start compiles the numba kernels
# Agreement: node and replay run the same Stepper on the same samples (float64
# throughout), so they match to rounding; the tolerances only absorb that.
TOL_DISPLACEMENT_M = 1e-6
TOL_TIME_S = 1e-6
TOL_FORCE_N = 1e-3


def _peak(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    i = int(np.argmax(np.abs(y)))
    return float(y[i]), float(t[i])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bag", nargs="?", type=Path, default=DEFAULT_BAG)
    ap.add_argument("--parameter-set", default="DD")
    ap.add_argument("--model", default="double")
    args = ap.parse_args(argv)

    from occupant_ros.errors import OccupantError
    from occupant_ros.recording import open_recording

    try:
        with open_recording(args.bag) as rec:
            meta = rec.metadata
            t_first = next(iter(rec.messages(["/vehicle/imu"])))[2].header.stamp
            t0 = t_first.sec + t_first.nanosec * 1e-9
    except OccupantError as exc:
        print(f"demo_play: error: {exc}", file=sys.stderr)
        return 2

    node_cmd = [
        sys.executable, "-m", "occupant_ros.node", "--ros-args",
        "-r", "imu:=/vehicle/imu", "-r", "err_command:=/vehicle/err_command",
        "-p", f"model:={args.model}", "-p", f"parameter_set:={args.parameter_set}",
        "-p", f"occupant:={meta.occupant}", "-p", f"belt:={meta.belt}",
        "-p", f"sensor_to_hip:=[{meta.sensor_to_hip_m[0]!r}, {meta.sensor_to_hip_m[1]!r}]",
        "-p", "marker_rate:=0.0",
    ]
    if meta.err_settings is not None:
        node_cmd += ["-p", f"err_peak_force:={float(meta.err_settings.force_N)!r}"]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])))
    print(f"demo_play: ROS_DOMAIN_ID={env['ROS_DOMAIN_ID']}, starting occupant_node", file=sys.stderr)
    node_proc = subprocess.Popen(node_cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        live = _play_through_node(args.bag, node_proc, t0)
    except OccupantError as exc:
        print(f"demo_play: error: {exc}", file=sys.stderr)
        return 2
    finally:
        node_proc.send_signal(signal.SIGINT)
        try:
            _, node_err = node_proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            node_proc.kill()
            _, node_err = node_proc.communicate()
    if live is None:
        print("demo_play: error: occupant_node published nothing; its stderr:\n" + (node_err or "")[-2000:],
              file=sys.stderr)
        return 2

    from occupant_ros.evaluation import OUTPUT_COLUMNS, replay_recording

    offline = replay_recording(args.bag, args.model, [args.parameter_set])
    t_off = offline.plot_t
    vals = offline.plot_values[0]
    t_head, head = live["head"]
    t_t1, t1 = live["t1"]
    t_belt, belt = live["belt"]
    t_head, t_t1, t_belt = t_head - t0, t_t1 - t0, t_belt - t0
    rows = [
        ("peak head x [mm]", _peak(t_head, head[:, 0]), _peak(t_off, vals[:, OUTPUT_COLUMNS.index("head_x")]), 1000.0),
        ("peak T1 x [mm]", _peak(t_t1, t1[:, 0]), _peak(t_off, vals[:, OUTPUT_COLUMNS.index("t1_x")]), 1000.0),
        ("peak belt force [N]", _peak(t_belt, belt), _peak(t_off, vals[:, OUTPUT_COLUMNS.index("belt_force")]), 1.0),
    ]
    # Trace difference on the node's sample times (the offline grid is finer and interpolates them exactly).
    diff_head = float(np.max(np.abs(np.interp(t_head, t_off, vals[:, 0]) - head[:, 0])))
    diff_t1 = float(np.max(np.abs(np.interp(t_t1, t_off, vals[:, 3]) - t1[:, 0])))
    diff_belt = float(np.max(np.abs(np.interp(t_belt, t_off, vals[:, OUTPUT_COLUMNS.index("belt_force")]) - belt)))

    print(f"\n{args.bag.name}: {args.model} pendulum, set {args.parameter_set}; node: {len(t_head)} samples received\n")
    print(f"{'quantity':<24}{'node':>12}{'offline':>12}{'|diff|':>12}")
    ok = True
    for label, (v_node, tp_node), (v_off, tp_off), scale in rows:
        print(f"{label:<24}{v_node * scale:>12.2f}{v_off * scale:>12.2f}{abs(v_node - v_off) * scale:>12.3f}")
        print(f"{'  time of peak [s]':<24}{tp_node:>12.3f}{tp_off:>12.3f}{abs(tp_node - tp_off):>12.3f}")
        tol = TOL_FORCE_N if scale == 1.0 else TOL_DISPLACEMENT_M
        ok &= abs(v_node - v_off) <= tol and abs(tp_node - tp_off) <= TOL_TIME_S
    print(f"{'max |diff| head x [mm]':<24}{'':>24}{diff_head * 1000:>12.3f}")
    print(f"{'max |diff| T1 x [mm]':<24}{'':>24}{diff_t1 * 1000:>12.3f}")
    print(f"{'max |diff| belt [N]':<24}{'':>24}{diff_belt:>12.3f}")
    ok &= diff_head <= TOL_DISPLACEMENT_M and diff_t1 <= TOL_DISPLACEMENT_M and diff_belt <= TOL_FORCE_N
    expected = offline.samples
    if len(t_head) != expected:
        print(f"demo_play: node published {len(t_head)} samples, the recording has {expected}", file=sys.stderr)
        ok = False
    print("\nagreement: " + ("yes" if ok else "NO"))
    return 0 if ok else 1


def _play_through_node(bag: Path, node_proc: subprocess.Popen,
                       t0: float) -> dict[str, tuple[np.ndarray, np.ndarray]] | None:
    import rclpy
    from geometry_msgs.msg import Vector3Stamped, WrenchStamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from ros_helpers import ExecutorThread, wait_for, warm_up
    from sensor_msgs.msg import Imu

    from occupant_ros.cli._play import RecordingPlayer
    from occupant_ros.errors import OccupantError

    context = rclpy.Context()
    rclpy.init(context=context)
    got: dict[str, list[tuple[float, tuple[float, ...]]]] = {"head": [], "t1": [], "belt": []}

    def stamp(m) -> float:
        return m.header.stamp.sec + m.header.stamp.nanosec * 1e-9

    try:
        node = rclpy.create_node("occupant_demo_play", context=context)
        qos = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)
        node.create_subscription(Vector3Stamped, "/head_displacement",
                                 lambda m: got["head"].append((stamp(m), (m.vector.x, m.vector.y, m.vector.z))), qos)
        node.create_subscription(Vector3Stamped, "/t1_displacement",
                                 lambda m: got["t1"].append((stamp(m), (m.vector.x, m.vector.y, m.vector.z))), qos)
        # the tension is the magnitude of the belt's pull on the sternum
        node.create_subscription(WrenchStamped, "/belt_force", lambda m: got["belt"].append(
            (stamp(m), (math.hypot(m.wrench.force.x, m.wrench.force.y, m.wrench.force.z),))), qos)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        spinner = ExecutorThread(executor)
        # Wait until the node subscribes to the input and we are matched to its output.
        player = RecordingPlayer(node, bag, topics=["/vehicle/imu"], delay_s=0.0)
        imu_pub = player._publishers["/vehicle/imu"]
        deadline = time.monotonic() + NODE_START_TIMEOUT_S
        while imu_pub.get_subscription_count() == 0 or node.count_publishers("/head_displacement") == 0:
            if node_proc.poll() is not None:
                raise OccupantError(f"occupant_node exited with code {node_proc.returncode} before it was ready")
            if time.monotonic() > deadline:
                raise OccupantError(f"occupant_node not ready within {NODE_START_TIMEOUT_S:g} s")
            time.sleep(0.1)
        # One sample through the node and back proves input and outputs matched (reliable, volatile:
        # what is sent before both ends match can be lost). The warm-up's outputs are dropped below.
        warm_up(imu_pub, Imu(), round(t0 * 1e9), lambda: all(got.values()))
        print(f"demo_play: playing {bag.name}", file=sys.stderr)
        sent = player.play()

        def received() -> int:
            return min(sum(1 for t, _ in v if t >= t0 - 1e-9) for v in got.values())
        if not wait_for(lambda: received() >= sent or node_proc.poll() is not None):
            raise OccupantError(f"occupant_node answered {received()} of {sent} samples")
        spinner.stop()
    finally:
        rclpy.shutdown(context=context)
    got = {k: [(t, x) for t, x in v if t >= t0 - 1e-9] for k, v in got.items()}  # the recording's only
    if not got["head"]:
        return None
    return {k: (np.array([t for t, _ in v]), np.array([x for _, x in v]).squeeze(-1) if k == "belt"
                else np.array([x for _, x in v])) for k, v in got.items()}


if __name__ == "__main__":
    sys.exit(main())
