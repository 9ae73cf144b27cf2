"""Helpers shared by the tests that run rclpy (imported as a plain module: test/ is on sys.path)."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from rclpy.executors import Executor
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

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
