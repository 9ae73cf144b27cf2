"""ExecutorThread: spins the executor's callbacks, and stop() leaves no thread and no traceback behind."""

from __future__ import annotations

import threading

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from ros_helpers import ExecutorThread, wait_for

pytestmark = pytest.mark.ros


def test_spins_until_stopped_then_shuts_the_executor_down() -> None:
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("executor_thread_test", context=ctx)
    calls: list[int] = []
    node.create_timer(0.005, lambda: calls.append(1))
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    errors: list[BaseException] = []
    previous_hook = threading.excepthook
    threading.excepthook = lambda args: errors.append(args.exc_value)  # a spin-thread traceback would land here
    try:
        spinner = ExecutorThread(ex)
        assert wait_for(lambda: len(calls) >= 5)
        for _ in range(20):  # stop while it spins, and start again, repeatedly
            spinner.stop()
            assert not spinner.alive
            ex = SingleThreadedExecutor(context=ctx)
            ex.add_node(node)
            spinner = ExecutorThread(ex)
        spinner.stop()
        spinner.stop()  # idempotent
        n = len(calls)
        assert wait_for(lambda: len(calls) > n, timeout=0.2) is False  # nothing spins any more
    finally:
        threading.excepthook = previous_hook
        node.destroy_node()
        rclpy.shutdown(context=ctx)
    assert errors == []
