"""Instructions per message of `occupant_node` (or of a bare relay), by library and by thread, under callgrind.

CPU time on this machine scatters with its load and its stalls; instruction
counts do not. This runs the process under test with `valgrind
--tool=callgrind --separate-threads=yes`, feeds it Imu messages at a low rate
from this process (reliable, as bench_node_latency.py's publisher), stamped 1 ms
apart whatever the sending rate, and takes the output the bench takes here
(head_displacement; family/head_displacement/max; the relay's, with a reliable
subscriber, as the bench's), zeroes the
counters after a warm-up, sends `--messages` more, waits for their outputs and
dumps. The report gives the instructions per message of each thread and of
each group of shared objects (Fast DDS, rmw, rcl and rclpy's C++, the Python
interpreter, numpy, numba's compiled code, the C and C++ runtimes).

What counts is user-space instructions of the process; system calls, their
kernel time and cache misses are not in it. Periodic work (Fast DDS's
heartbeats and discovery, the node's 1 Hz diagnostics) is charged to the
messages of the measured phase: at `--rate` R it weighs 1000 / R times more per
message than at 1 kHz. The code paths are those of the 1 kHz bench: every message is handled
as it arrives either way.

With `--no-valgrind` the process runs as it is, and the report gives the user and
system CPU per message of each of its threads from /proc/<pid>/task (which, unlike
instruction counts, depends on the machine's load; use --rate 1000).

numba's cache is per CPU, and valgrind shows numba another CPU: export
NUMBA_CPU_NAME=generic, start the node once without valgrind (`--no-valgrind`
does) so the cache holds that CPU's code, then measure; otherwise the node
compiles its kernels under valgrind, for many minutes.

    AMENT_PREFIX_PATH=.venv .venv/bin/python bench/callgrind_node.py [--case single|family|executor|raw]
        [--messages 1000] [--rate 200] [--marker-rate 30] [--repo DIR] [--keep DIR] [--no-valgrind]
"""

from __future__ import annotations

import argparse
import collections
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(101 + os.getpid() % 100))
os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)

NS = 1_000_000_000
FAMILY = ["DA", "DB", "DC", "DD", "DE", "DF", "DG"]
WARM_UP = 100
# Stamps advance by 1 ms a message, as at 1 kHz, whatever the sending rate: the node integrates
# (and rate-limits its markers) on stamps, so each message costs what it costs at 1 kHz.
STAMP_STEP_NS = 1_000_000
# shared objects by what they are (first match of the object file's name)
GROUPS = (
    ("Fast DDS", r"libfast(dds|rtps|cdr)"),
    ("rmw", r"librmw"),
    ("rcl, rclpy C++", r"librcl|_rclpy_pybind11|librcutils|librosidl_runtime|libtracetools|libspdlog"),
    ("numpy", r"numpy|_multiarray|_umath"),
    ("Python interpreter", r"libpython|/python3(\.\d+)?$|_struct|/math\.cpython|_json|select\.cpython|array\.cpython"),
    ("numba compiled code", r"^\?\?\?$|numba|llvmlite"),
    ("message type support", r"rosidl_typesupport|rosidl_generator"),
    ("C/C++ runtime", r"libc\.so|libstdc\+\+|libm\.so|ld-linux|libgcc|libpthread|vgpreload|libdl"),
)


def group_of(obj: str) -> str:
    for name, pattern in GROUPS:
        if re.search(pattern, obj):
            return name
    return "other: " + Path(obj).name


def self_cost_by_object(path: Path) -> dict[str, int]:
    """{object file: self instructions} of one callgrind output file (its `ob=` and cost lines).

    A cost line right after `calls=` is the inclusive cost of that call, charged to
    the callee's own lines as well, so it is skipped.
    """
    names: dict[str, str] = {}
    per_obj: dict[str, int] = collections.Counter()
    obj = "???"
    after_call = False
    for line in path.read_text(errors="replace").splitlines():
        if not line:
            continue
        c = line[0]
        if c.isdigit() or c in "+-*":
            if after_call:
                after_call = False
                continue
            parts = line.split()
            if len(parts) >= 2:
                per_obj[obj] += int(parts[1])
            continue
        if line.startswith("ob="):
            m = re.match(r"ob=\((\d+)\)(?: (.*))?", line)
            if m:
                if m.group(2):
                    names[m.group(1)] = m.group(2)
                obj = names.get(m.group(1), "???")
            else:
                obj = line[3:]
        elif line.startswith("cob="):
            m = re.match(r"cob=\((\d+)\) (.*)", line)  # defines a name; the object of the call, not ours
            if m:
                names[m.group(1)] = m.group(2)
        elif line.startswith("calls="):
            after_call = True
    return per_obj


def thread_cpu(pid: int) -> dict[str, tuple[float, float]]:
    """{thread name (tid): (user s, system s)} from /proc/<pid>/task/*/stat."""
    tick = os.sysconf("SC_CLK_TCK")
    out = {}
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            stat = (task / "stat").read_text()
        except OSError:
            continue
        name = stat[stat.index("(") + 1:stat.rindex(")")]
        fields = stat[stat.rindex(")") + 2:].split()
        out[f"{name} ({task.name})"] = (int(fields[11]) / tick, int(fields[12]) / tick)
    return out


def report_thread_cpu(before: dict[str, tuple[float, float]], after: dict[str, tuple[float, float]], n: int,
                      case: str, rate: float, phase_s: float) -> None:
    rows = []
    for name, (u1, s1) in after.items():
        u0, s0 = before.get(name, (0.0, 0.0))
        rows.append((name, (u1 - u0) / n * 1e6, (s1 - s0) / n * 1e6))
    user, system = sum(r[1] for r in rows), sum(r[2] for r in rows)
    print(f"case {case}: {n} messages at {rate:g} Hz over {phase_s:.1f} s, CPU from /proc (clock ticks of "
          f"{1e3 / os.sysconf('SC_CLK_TCK'):g} ms): {user + system:.0f} us per message, user {user:.0f}, "
          f"system {system:.0f}; load average {os.getloadavg()[0]:.2f}")
    for name, u, s in sorted(rows, key=lambda r: -(r[1] + r[2])):
        if u + s >= 1.0:
            print(f"  {name:<28} user {u:6.0f} us, system {s:6.0f} us")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", choices=("single", "family", "executor", "raw"), default="single")
    ap.add_argument("--messages", type=int, default=1000)
    ap.add_argument("--rate", type=float, default=200.0, help="sending rate [Hz]; stamps are 1 ms apart at any rate")
    ap.add_argument("--marker-rate", type=float, default=30.0)
    ap.add_argument("--node-args", default="", help="more ROS arguments for the node, e.g. '-p joint_state_rate:=30.0'")
    ap.add_argument("--repo", type=Path, default=REPO,
                    help="run the node from this source tree (e.g. an export of another commit), for an A/B")
    ap.add_argument("--keep", type=Path, help="keep the callgrind files in this directory")
    ap.add_argument("--no-valgrind", action="store_true",
                    help="run the process as it is and report user and system CPU per message per thread from "
                         "/proc instead (load-dependent; pair with --rate 1000)")
    a = ap.parse_args()
    if not a.no_valgrind and shutil.which("valgrind") is None:
        print("callgrind_node.py: valgrind is not installed: nothing measured (or use --no-valgrind)")
        return 0  # `make bench` runs every script; a missing tool is no failure of the code

    import rclpy
    from builtin_interfaces.msg import Time
    from geometry_msgs.msg import PointStamped, Vector3Stamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Imu

    sys.path.insert(0, str(REPO / "test"))
    from ros_helpers import ExecutorThread, wait_for

    relay = a.case in ("executor", "raw")
    ns = f"cg_{a.case}"
    work = Path(a.keep) if a.keep else Path(tempfile.mkdtemp(prefix="callgrind_node_"))
    work.mkdir(parents=True, exist_ok=True)
    for old in work.glob("callgrind.out*"):
        old.unlink()
    if relay:
        cmd = [sys.executable, str(REPO / "bench" / "bench_node_latency.py"), "--relay", a.case, ns]
    else:
        args = ["-r", f"__ns:=/{ns}", "-p", f"marker_rate:={a.marker_rate!r}", *a.node_args.split()]
        if a.case == "family":
            args += ["-p", f"family:=[{','.join(FAMILY)}]"]
        cmd = [sys.executable, "-m", "occupant_ros.node", "--ros-args", *args]
    repo = a.repo.resolve()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(repo), os.environ.get("PYTHONPATH", "")]))
    log = (work / "process.log").open("w")  # a file: valgrind's and the node's messages never fill a pipe
    prefix = [] if a.no_valgrind else ["valgrind", "--tool=callgrind", "--separate-threads=yes",
                                       f"--callgrind-out-file={work}/callgrind.out"]
    # cwd: `python -m` puts the working directory first on sys.path, before PYTHONPATH
    proc = subprocess.Popen([*prefix, *cmd], env=env, cwd=repo, stdout=log, stderr=subprocess.STDOUT, text=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("callgrind_client", context=ctx, namespace=ns)
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=20000, reliability=ReliabilityPolicy.RELIABLE)
    topic = "relay" if relay else "family/head_displacement/max" if a.case == "family" else "head_displacement"
    got: list[int] = []
    lock = threading.Lock()

    def on_out(msg: Vector3Stamped | PointStamped) -> None:
        with lock:
            got.append(msg.header.stamp.sec * NS + msg.header.stamp.nanosec)

    node.create_subscription(PointStamped if relay else Vector3Stamped, topic, on_out, qos)
    pub = node.create_publisher(Imu, "imu", qos)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    spinner = ExecutorThread(ex)
    msg = Imu()
    msg.linear_acceleration.z = 9.81
    msg.angular_velocity.z = 0.1
    stamp = [time.time_ns()]

    def send(count: int) -> None:
        period = 1.0 / a.rate
        due = time.monotonic()
        for k in range(count):
            time.sleep(max(0.0, due - time.monotonic()))
            stamp[0] += STAMP_STEP_NS  # 1 kHz stamps at any sending rate: one model step per message
            msg.header.stamp = Time(sec=stamp[0] // NS, nanosec=stamp[0] % NS)
            msg.linear_acceleration.x = -6.0 if (k // 100) % 2 else -1.0
            pub.publish(msg)
            due += period

    try:
        t0 = time.monotonic()
        if not wait_for(lambda: proc.poll() is not None or (
                pub.get_subscription_count() >= 1 and node.count_publishers(f"/{ns}/{topic}") >= 1), timeout=900.0) \
                or proc.poll() is not None:
            print(f"the process under test did not come up (see {log.name})", file=sys.stderr)
            return 1
        time.sleep(2.0)
        send(WARM_UP)
        if not wait_for(lambda: len(got) >= WARM_UP, timeout=600.0):
            print(f"warm-up: {len(got)} of {WARM_UP} outputs", file=sys.stderr)
            return 1
        print(f"up and warm after {time.monotonic() - t0:.0f} s")
        if a.no_valgrind:
            before = thread_cpu(proc.pid)
        else:
            subprocess.run(["callgrind_control", "--zero", str(proc.pid)], check=True, capture_output=True)
        n0 = len(got)
        t_phase = time.monotonic()
        send(a.messages)
        if not wait_for(lambda: len(got) >= n0 + a.messages, timeout=600.0):
            print(f"measured phase: {len(got) - n0} of {a.messages} outputs", file=sys.stderr)
            return 1
        phase_s = time.monotonic() - t_phase
        if a.no_valgrind:
            after = thread_cpu(proc.pid)
        else:
            subprocess.run(["callgrind_control", "--dump", str(proc.pid)], check=True, capture_output=True)
            time.sleep(1.0)
    finally:
        spinner.stop()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=120)
        except subprocess.TimeoutExpired:
            proc.kill()
    if a.no_valgrind:
        report_thread_cpu(before, after, a.messages, a.case, a.rate, phase_s)
        return 0
    # the dump taken after the measured phase: callgrind.out.1-<thread> (the files at exit cover the shutdown)
    dumps = sorted(work.glob("callgrind.out.1-*"))
    per_thread: dict[str, tuple[int, str]] = {}
    per_group: dict[str, int] = collections.Counter()
    for path in dumps:
        objs = self_cost_by_object(path)
        total = sum(objs.values())
        if total:
            top = max(objs, key=lambda o: objs[o])
            per_thread[f"thread {path.name.rsplit('-', 1)[1]}"] = (total, group_of(top))
        for obj, n in objs.items():
            per_group[group_of(obj)] += n
    n = a.messages
    total = sum(per_group.values())
    print(f"case {a.case}: {n} messages at {a.rate:g} Hz over {phase_s:.1f} s under callgrind; "
          f"{total / n / 1e3:.0f} k instructions per message")
    print("by shared object (k instructions per message):")
    for name, v in sorted(per_group.items(), key=lambda kv: -kv[1]):
        if v / n >= 500:
            print(f"  {name:<28} {v / n / 1e3:8.1f}  ({100 * v / total:4.1f} %)")
    print("by thread (k instructions per message):")
    for name, (v, top) in sorted(per_thread.items(), key=lambda kv: -kv[1][0]):
        if v / n >= 500:
            print(f"  {name:<12} {v / n / 1e3:8.1f}  (most in {top})")
    if not a.keep:
        shutil.rmtree(work, ignore_errors=True)
    else:
        print(f"callgrind files in {work}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
