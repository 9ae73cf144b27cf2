"""Helpers shared by the tests that run rclpy (imported as a plain module: test/ is on sys.path)."""

from __future__ import annotations

import signal
import subprocess
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
import rclpy
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu

# Deep reliable history: a test's 1 kHz stream is never thinned by the queue.
RELIABLE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10000, reliability=ReliabilityPolicy.RELIABLE)


def wait_for(cond: Callable[[], bool], timeout: float = 120.0, poll: float = 0.01) -> bool:
    """Poll cond() until it is true; the last cond().

    `timeout` [s] only bounds a hang: a loaded machine may take long, a broken
    node never gets there. It is not a pacing and no test relies on its value.
    """
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(poll)
    return cond()


def stamp_ns(msg: Any) -> int:
    """A stamped message's header stamp [ns]."""
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def round_trip(send: Callable[[int], None], returned: Callable[[], bool], timeout: float = 120.0) -> int:
    """send(k) for k = 0, 1, ... (one per poll) until returned(): the number sent.

    Reliable, volatile topics can lose what is published before both ends have matched,
    and a subscriber in this process cannot see whether another process's writer has
    matched it yet. One message that made it through the node and back proves that the
    input and the output path are both matched; what is sent after it is not lost.
    """
    sent = 0

    def poll() -> bool:
        nonlocal sent
        if returned():
            return True
        send(sent)
        sent += 1
        return False
    assert wait_for(poll, timeout=timeout), f"nothing came back after {sent} message(s)"
    return sent


NS = 1_000_000_000


def imu_at(msg: Any, stamp_ns: int, ax: float = 0.0) -> Any:
    """`msg` (an Imu, gravity on z) restamped to stamp_ns [ns] with forward acceleration ax [m/s²]."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, NS)
    msg.linear_acceleration.x = float(ax)
    msg.linear_acceleration.z = 9.81
    return msg


def warm_up(pub: Any, msg: Any, before_ns: int, returned: Callable[[], bool]) -> int:
    """round_trip of Imu samples at rest, 1 ms apart from 100 s before before_ns [ns].

    The gap restarts the model at before_ns, so what follows runs as offline from rest;
    the warm-up's outputs are stamped before before_ns (one sample per 10 ms poll within
    round_trip's 120 s reaches 12 s of stamps at most).
    """
    return round_trip(lambda k: pub.publish(imu_at(msg, before_ns - 100 * NS + k * 1_000_000)), returned)


def publish_braking(pub: Any, msg: Any, base_ns: int, n: int) -> tuple[Any, Any]:
    """n Imu samples 1 ms apart from base_ns [ns], 10 every 10 ms: a 7 m/s² braking ramp.

    Returns (t [s], ax [m/s²]) as published, for the offline run.
    """
    t = np.arange(n) * 0.001
    ax = -7.0 * np.clip((t - 0.05) / 0.15, 0.0, 1.0)
    t_next = time.monotonic()
    for k in range(n):
        pub.publish(imu_at(msg, base_ns + k * 1_000_000, ax[k]))
        if k % 10 == 9:
            t_next += 0.01
            time.sleep(max(0.0, t_next - time.monotonic()))
    return t, ax


def braking_through_node(pub: Any, heads: list[Any], n: int) -> tuple[list[Any], Any, Any, Any]:
    """warm_up, then publish_braking n samples through the node and wait for their n head outputs.

    heads: the list the test's head_displacement subscription appends to. Returns (the run's
    outputs sorted by stamp, t [s], ax [m/s²], the offline head trajectory (n, 3) [m] of the
    same samples from a fresh Stepper of the shipped configuration).
    """
    from occupant_ros.config import load_model_config
    from occupant_ros.model import Stepper

    base = 1_700_000_000 * NS
    msg = Imu()
    warm_up(pub, msg, base, lambda: bool(heads))
    t, ax = publish_braking(pub, msg, base, n)

    def run() -> list[Any]:
        return [h for h in heads if stamp_ns(h) >= base]
    assert wait_for(lambda: len(run()) >= n), f"received {len(run())} of {n}"
    samples = np.column_stack([t, ax, np.zeros(n), np.zeros(n), np.full(n, np.nan), np.full(n, np.nan)])
    return sorted(run(), key=stamp_ns), t, ax, Stepper([load_model_config()]).run(samples).head[0]


def stop_process(proc: subprocess.Popen) -> str:
    """SIGINT `proc` as Ctrl-C would; its stderr once it exited 0 without a traceback."""
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0 and "Traceback" not in err, err
    return err


class ExecutorThread:
    """Spin `executor` in a daemon thread until stop(); period_s bounds how long stop() waits [s].

    Not `threading.Thread(target=executor.spin)`: rclpy's Executor.shutdown() from
    another thread races with a spin that is building its wait set, which then
    uses the handles shutdown() has just released (a traceback from the spin
    thread). This spins with spin_once in a loop and stops the loop, joining the
    thread, before it shuts the executor down.
    """

    def __init__(self, executor: Executor, period_s: float = 0.05) -> None:
        self.executor = executor
        self._stop = threading.Event()
        self._period_s = period_s
        self._thread = threading.Thread(target=self._spin, name="executor", daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while not self._stop.is_set() and self.executor.context.ok():
            self.executor.spin_once(timeout_sec=self._period_s)

    @property
    def alive(self) -> bool:
        return self._thread.is_alive()

    def stop(self) -> None:
        """End the loop, join the thread, then shut the executor down. Idempotent."""
        self._stop.set()
        if self._thread is not threading.current_thread():
            self._thread.join(timeout=5.0)
        self.executor.shutdown()


@contextmanager
def spinning_node(name: str, namespace: str | None = None) -> Iterator[Node]:
    """A node in a context of its own, spun by an ExecutorThread while the block runs.

    Torn down in the order that is safe: the spin thread first, then the node, then the context.
    """
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        node = rclpy.create_node(name, context=ctx, namespace=namespace)
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        spinner = ExecutorThread(executor)
        try:
            yield node
        finally:
            spinner.stop()  # before the node it spins is destroyed
            node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)
