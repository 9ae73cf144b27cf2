"""Helpers shared by the tests that run rclpy (imported as a plain module: test/ is on sys.path)."""

from __future__ import annotations

import time
from typing import Callable


def wait_for(cond: Callable[[], bool], timeout: float = 15.0, poll: float = 0.01) -> bool:
    """Poll cond() until it is true or timeout [s] has passed; the last cond()."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(poll)
    return cond()

