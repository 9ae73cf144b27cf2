"""Helpers shared by the tests that run rclpy (imported as a plain module: test/ is on sys.path)."""

from __future__ import annotations

import threading
import time
from typing import Any, Callable


def wait_for(cond: Callable[[], bool], timeout: float = 15.0, poll: float = 0.01) -> bool:
    """Poll cond() until it is true or timeout [s] has passed; the last cond()."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(poll)
    return cond()


class Spinner:
    """Spins an executor in a daemon thread until stop().

    stop() ends the loop and joins the thread before shutting the executor down:
    rclpy's Executor.shutdown() from another thread races with a spin that is
    building its wait set (it then uses handles shutdown() has just released).
    """

    def __init__(self, executor: Any, period_s: float = 0.05) -> None:
        self.executor = executor
        self._stop = threading.Event()
        self._period_s = period_s
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while not self._stop.is_set() and self.executor.context.ok():
            self.executor.spin_once(timeout_sec=self._period_s)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)
        self.executor.shutdown()
