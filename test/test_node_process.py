"""The `occupant_node` executable as a separate process (python -m occupant_ros.node), over real DDS."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped
from rcl_interfaces.srv import SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from ros_helpers import ExecutorThread, wait_for
from sensor_msgs.msg import Imu

from occupant_ros.config import load_model_config
from occupant_ros.model import Stepper

pytestmark = pytest.mark.ros

REPO = Path(__file__).resolve().parents[1]
NS = 1_000_000_000
RELIABLE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10000, reliability=ReliabilityPolicy.RELIABLE)


def node_env() -> dict[str, str]:
    env = dict(os.environ)  # conftest set the loopback discovery range and a private domain id
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH", "")) if p)
    env["PYTHONUNBUFFERED"] = "1"
    return env


@pytest.fixture()
def node_process():
    procs: list[subprocess.Popen] = []

    def start(*ros_args: str) -> subprocess.Popen:
        p = subprocess.Popen([sys.executable, "-m", "occupant_ros.node", "--ros-args", *ros_args],
                             env=node_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        procs.append(p)
        return p
    yield start
    for p in procs:
        if p.poll() is None:
            p.kill()
            p.wait(timeout=60)


def test_bad_start_parameter_exits_2_with_one_line(node_process):
    p = node_process("-p", "model:=triple")
    _, err = p.communicate(timeout=60)
    assert p.returncode == 2
    assert err.strip().splitlines()[-1] == "occupant_node: error: model: 'triple' is not one of single, double"
    assert "Traceback" not in err


def test_process_braking_equals_offline_and_parameters_work(node_process, tmp_path):
    p = node_process("-r", "__ns:=/proc", "--params-file", str(REPO / "config" / "occupant_node.yaml"))
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    tester = rclpy.create_node("proc_tester", context=ctx, namespace="proc")
    ex.add_node(tester)
    heads: list[PointStamped] = []
    diags: list[DiagnosticArray] = []
    tester.create_subscription(PointStamped, "head_displacement", heads.append, RELIABLE)
    tester.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 100)
    pub = tester.create_publisher(Imu, "imu", RELIABLE)
    client = tester.create_client(SetParameters, "/proc/occupant_node/set_parameters")
    spinner = ExecutorThread(ex)
    try:
        assert wait_for(lambda: pub.get_subscription_count() >= 1 and tester.count_publishers("/proc/head_displacement") >= 1), \
            f"node did not come up: {p.poll()}"
        time.sleep(0.3)
        n = 1000
        t = np.arange(n) * 0.001
        ax = -7.0 * np.clip((t - 0.05) / 0.15, 0.0, 1.0)
        base = 1_700_000_000 * NS
        m = Imu()
        m.linear_acceleration.z = 9.81
        t_next = time.monotonic()
        for k in range(n):
            s = base + k * 1_000_000
            m.header.stamp = Time(sec=s // NS, nanosec=s % NS)
            m.linear_acceleration.x = float(ax[k])
            pub.publish(m)
            if k % 10 == 9:
                t_next += 0.01
                time.sleep(max(0.0, t_next - time.monotonic()))
        assert wait_for(lambda: len(heads) >= n), f"received {len(heads)} of {n}"
        samples = np.column_stack([t, ax, np.zeros(n), np.zeros(n), np.full(n, np.nan), np.full(n, np.nan)])
        ref = Stepper([load_model_config()]).run(samples).head[0]
        got = {h.header.stamp.sec * NS + h.header.stamp.nanosec: h for h in heads}
        err = max(abs(got[base + k * 1_000_000].point.x - ref[k, 0]) + abs(got[base + k * 1_000_000].point.z - ref[k, 2])
                  for k in range(n))
        assert err <= 1e-9 and abs(ref[-1, 0]) > 0.01
        # and equal to `occupant simulate` run as a user would, on the same samples as a CSV
        csv_in, csv_out = tmp_path / "braking.csv", tmp_path / "predicted.csv"
        np.savetxt(csv_in, np.column_stack([t, ax, np.zeros(n), np.zeros(n)]), delimiter=",", fmt="%.17g",
                   header="t,ax,ay,yaw_rate", comments="")
        sim = subprocess.run([sys.executable, "-m", "occupant_ros.cli", "simulate", "--input", str(csv_in),
                              "--output", str(csv_out)], env=node_env(), capture_output=True, text=True, timeout=120)
        assert sim.returncode == 0, sim.stderr
        table = np.genfromtxt(csv_out, delimiter=",", names=True)
        assert len(table) == n
        cli_err = max(max(abs(got[base + k * 1_000_000].point.x - table["head_x"][k]),
                          abs(got[base + k * 1_000_000].point.z - table["head_z"][k])) for k in range(n))
        assert cli_err <= 1e-9  # the CSV's 9 significant digits: ~1e-10 m here

        assert client.wait_for_service(timeout_sec=5.0)
        fut = client.call_async(SetParameters.Request(parameters=[
            Parameter("model", value="triple").to_parameter_msg(),
            Parameter("parameter_set", value="DB").to_parameter_msg(),
        ]))
        assert wait_for(fut.done)
        refused, accepted = fut.result().results
        assert not refused.successful and "triple" in refused.reason
        assert accepted.successful
        assert wait_for(lambda: any(kv.key == "parameter_sets" and kv.value == "DB"
                                    for d in diags for st in d.status if st.hardware_id == "/proc/occupant_node"
                                    for kv in st.values))
    finally:
        spinner.stop()  # before the node it spins is destroyed
        tester.destroy_node()
        rclpy.shutdown(context=ctx)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 0, err
    assert "Traceback" not in err
    assert "parameter change (parameter_set): new model sets DB" in err
