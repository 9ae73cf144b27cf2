"""The `occupant_node` executable as a separate process (python -m occupant_ros.node), over real DDS."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import time

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from helpers import REPO
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.parameter import Parameter, parameter_value_to_python
from ros_helpers import RELIABLE, braking_through_node, spinning_node, stamp_ns, stop_process, wait_for
from sensor_msgs.msg import Imu

from occupant_ros.config import bundled_parameter_sets_file

pytestmark = pytest.mark.ros

NS = 1_000_000_000


def node_env() -> dict[str, str]:
    env = dict(os.environ)  # conftest set the loopback discovery range and a private domain id
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH", "")) if p)
    env["PYTHONUNBUFFERED"] = "1"
    env["PYTHONFAULTHANDLER"] = "1"  # a crash of the node prints its Python stacks into the stderr tests show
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


@pytest.mark.slow
@pytest.mark.parametrize(("args", "says"), [
    (["--ros-args", "-p", "marker_rate:=abc"], "marker_rate: 'abc' is not a number"),
    (["--ros-args", "-p", "err_peak_force:=5000"], "err_peak_force: 5000 is outside [1, 1000] N"),
    (["--ros-args", "-p", "model:=3"], "model"),
    (["--ros-args", "--params-file"], "--params-file"),
    (["--ros-args", "--params-file", "/nonexistent/occupant.yaml"], "params file"),
    (["--ros-args", "--bogus"], "--bogus"),
    (["stray"], "unexpected argument 'stray'"),
])
def test_every_start_up_error_is_one_line_and_exit_2(args, says):
    p = subprocess.run([sys.executable, "-m", "occupant_ros.node", *args], env=node_env(), capture_output=True,
                       text=True, timeout=60)
    lines = [line for line in p.stderr.splitlines() if not line.startswith("[WARN]")]
    assert p.returncode == 2, p.stderr
    assert len(lines) == 1 and lines[0].startswith("occupant_node: error: ") and says in lines[0], p.stderr


@pytest.mark.slow
@pytest.mark.parametrize(("command", "prog"), [
    (["-m", "occupant_ros.node"], "occupant_node"),
    (["-c", "from occupant_ros.node import lifecycle_main; lifecycle_main()"], "occupant_lifecycle_node"),
])
def test_help_prints_usage_and_exits_without_starting(command, prog):
    p = subprocess.run([sys.executable, *command, "--help"], env=node_env(), capture_output=True, text=True,
                       timeout=60)
    assert p.returncode == 0 and p.stdout.startswith(f"usage: {prog} ") and "--params-file" in p.stdout
    assert p.stderr == ""  # no node, no log


@pytest.mark.slow
def test_namespaced_start_reads_the_params_file_and_integers_for_doubles(node_process, tmp_path):
    """`-r __ns:=/car --params-file` keeps the file's values; `marker_rate: 10` is a double 10.0."""
    text = (REPO / "config" / "occupant_node.yaml").read_text()
    text = text.replace("marker_rate: 30.0", "marker_rate: 10").replace("err_peak_force: 170.0", "err_peak_force: 200")
    text = text.replace("parameter_set: DD", "parameter_set: DB")
    params = tmp_path / "params.yaml"
    params.write_text(text)
    p = node_process("-r", "__ns:=/car", "--params-file", str(params), "-p", "sensor_to_hip:=[0, 0]")
    with spinning_node("ns_tester") as tester:
        client = tester.create_client(GetParameters, "/car/occupant_node/get_parameters")
        assert client.wait_for_service(timeout_sec=120.0), f"node did not come up: {p.poll()}"
        fut = client.call_async(GetParameters.Request(names=["parameter_set", "marker_rate", "err_peak_force",
                                                             "sensor_to_hip"]))
        assert wait_for(fut.done)
        got = [parameter_value_to_python(v) for v in fut.result().values]
        assert got[0] == "DB"  # from the file, though the node runs in /car
        assert got[1] == 10.0 and isinstance(got[1], float) and got[2] == 200.0 and isinstance(got[2], float)
        assert list(got[3]) == [0.0, 0.0]
    stop_process(p)


@pytest.mark.slow
def test_process_braking_equals_offline_and_parameters_work(node_process, tmp_path):
    p = node_process("-r", "__ns:=/proc", "--params-file", str(REPO / "config" / "occupant_node.yaml"))
    with spinning_node("proc_tester", "proc") as tester:
        heads: list[Vector3Stamped] = []
        diags: list[DiagnosticArray] = []
        tester.create_subscription(Vector3Stamped, "head_displacement", heads.append, RELIABLE)
        tester.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 100)
        pub = tester.create_publisher(Imu, "imu", RELIABLE)
        client = tester.create_client(SetParameters, "/proc/occupant_node/set_parameters")
        assert wait_for(lambda: pub.get_subscription_count() >= 1 and tester.count_publishers("/proc/head_displacement") >= 1), \
            f"node did not come up: {p.poll()}"
        n = 1000
        base = 1_700_000_000 * NS
        run, t, ax, ref = braking_through_node(pub, heads, n)
        got = {stamp_ns(h): h for h in run}
        err = max(abs(got[base + k * 1_000_000].vector.x - ref[k, 0]) + abs(got[base + k * 1_000_000].vector.z - ref[k, 2])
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
        cli_err = max(max(abs(got[base + k * 1_000_000].vector.x - table["head_x"][k]),
                          abs(got[base + k * 1_000_000].vector.z - table["head_z"][k])) for k in range(n))
        assert cli_err <= 1e-9  # the CSV's 9 significant digits: ~1e-10 m here

        assert client.wait_for_service(timeout_sec=120.0)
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
        # which file the sets came from, by path and content
        sets_file = bundled_parameter_sets_file().absolute()
        digest = hashlib.sha256(sets_file.read_bytes()).hexdigest()
        last = [{kv.key: kv.value for kv in st.values} for d in diags for st in d.status
                if st.hardware_id == "/proc/occupant_node"][-1]
        assert (last["parameter_sets.file"], last["parameter_sets.sha256"]) == (str(sets_file), digest)
    err = stop_process(p)
    assert f"parameter change (parameter_set): new model sets DB (parameter sets from {sets_file} (sha256 {digest}))" in err


@pytest.mark.slow
def test_a_reset_storm_logs_a_bounded_number_of_lines_and_counts_every_reset(node_process):
    """Stamps alternating by 2 s reset the model on every message: the log is throttled, the counts are not."""
    from occupant_ros.node._occupant_node import LOG_THROTTLE_S

    p = node_process("-r", "__ns:=/storm", "-p", "marker_rate:=0")
    n = 2000
    with spinning_node("storm_tester", "storm") as tester:
        diags: list[dict[str, str]] = []

        def on_diag(arr: DiagnosticArray) -> None:
            diags.extend({kv.key: kv.value for kv in st.values} for st in arr.status
                         if st.hardware_id == "/storm/occupant_node")
        tester.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 100)
        pub = tester.create_publisher(Imu, "imu", RELIABLE)
        assert wait_for(lambda: pub.get_subscription_count() >= 1, timeout=60.0), f"node did not come up: {p.poll()}"
        base = 1_700_000_000 * NS
        m = Imu()
        m.linear_acceleration.z = 9.81
        # regular samples first, until the node reports one: the two ends are matched, nothing of the
        # storm is lost to discovery (a warm-up sample lost on the way counts as lost too, hence the bound)
        warm = []

        def warm_up() -> bool:
            s = base - 10 * NS + len(warm) * 1_000_000
            m.header.stamp = Time(sec=s // NS, nanosec=s % NS)
            pub.publish(m)
            warm.append(s)
            return any(d["input.accepted"] != "0" for d in diags)
        assert wait_for(warm_up, timeout=60.0)
        t0 = time.monotonic()
        for k in range(n):
            s = base - (k % 2) * 2 * NS
            m.header.stamp = Time(sec=s // NS, nanosec=s % NS)
            pub.publish(m)
            if k % 10 == 9:
                time.sleep(0.005)

        def events() -> int:
            # every storm sample resets the model; one lost in transit is counted as lost, and makes its
            # successor a repeat (dropped) or still a reset
            d = diags[-1]
            return (int(d["resets_total.input_gap"]) + int(d["resets_total.time_jump_back"])
                    + int(d["rejected_total.stamp_not_increasing"]) + int(d["input.lost_total"]))
        assert wait_for(lambda: events() >= n, timeout=60.0), events()
        assert events() <= n + len(warm)
        elapsed = time.monotonic() - t0
    err = stop_process(p)
    lines = [line for line in err.splitlines() if "model reset to the initial posture" in line]
    # one line per throttle period per call site (the first at once), whatever the machine's speed
    assert 1 <= len(lines) <= elapsed / LOG_THROTTLE_S + 2, (len(lines), elapsed)
    assert len(err.splitlines()) < 100


@pytest.mark.slow
@pytest.mark.parametrize(("args", "says"), [
    (["--ros-args", "-p", "model:=3"], "model"),
    (["--ros-args", "--params-file", "/nonexistent/occupant.yaml"], "params file"),
])
def test_the_managed_node_start_up_errors_are_one_line_and_exit_2(args, says):
    p = subprocess.run([sys.executable, "-c", "from occupant_ros.node import lifecycle_main; lifecycle_main()", *args],
                       env=node_env(), capture_output=True, text=True, timeout=60)
    lines = [line for line in p.stderr.splitlines() if not line.startswith("[WARN]")]
    assert p.returncode == 2, p.stderr
    assert len(lines) == 1 and lines[0].startswith("occupant_lifecycle_node: error: ") and says in lines[0], p.stderr
