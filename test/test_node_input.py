"""InputThread over real DDS: every message handled in order, under the lock, outside the executor.

The node tests cover it end to end (outputs equal the offline run); these pin
its own contract: the executor never sees the subscription, remapping applies,
a handler exception stops the thread and is reported, destroy() joins it.
"""

from __future__ import annotations

import itertools
import threading
import time
from typing import Any

import pytest
import rclpy
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from ros_helpers import RELIABLE, ExecutorThread, wait_for
from std_msgs.msg import Int32

from occupant_ros.node._input_thread import InputThread

pytestmark = pytest.mark.ros



@pytest.fixture
def ros() -> Any:
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=["--ros-args", "-r", "data:=renamed"])
    node = rclpy.create_node("input_thread_test", context=ctx, namespace="input_test")
    yield node
    node.destroy_node()
    rclpy.shutdown(context=ctx)


def test_every_message_in_order_under_the_lock_with_middleware_info(ros: Any) -> None:
    lock = threading.Lock()
    got: list[tuple[int, bool, dict[str, int]]] = []
    errors: list[BaseException] = []

    def handle(msg: Int32, info: dict[str, int]) -> None:
        got.append((msg.data, lock.locked(), info))

    thread = InputThread(ros, Int32, "data", RELIABLE, handle, lock, errors.append, with_info=True)
    try:
        assert thread.topic_name == "/input_test/renamed"  # the node's remapping rules apply
        # made through the public API, in a group no executor may run
        (sub,) = ros.subscriptions
        assert sub.topic_name == "/input_test/renamed" and not sub.callback_group.can_execute(sub)
        pub = ros.create_publisher(Int32, "/input_test/renamed", RELIABLE)
        assert wait_for(lambda: pub.get_subscription_count() == 1)
        for k in range(300):
            pub.publish(Int32(data=k))
        assert wait_for(lambda: len(got) == 300), len(got)
        assert [d for d, _, _ in got] == list(range(300))
        assert all(locked for _, locked, _ in got)
        t_pub = [info["source_timestamp"] for _, _, info in got]
        assert t_pub == sorted(t_pub) and all(t > 0 for t in t_pub)
        assert not errors
    finally:
        thread.destroy()
    assert not thread._thread.is_alive()
    thread.destroy()  # idempotent


def test_a_handler_exception_is_reported_and_stops_the_thread(ros: Any) -> None:
    errors: list[BaseException] = []
    handled: list[int] = []

    def handle(msg: Int32) -> None:
        handled.append(msg.data)
        if msg.data == 3:
            raise RuntimeError("bug in the handler")

    thread = InputThread(ros, Int32, "data", RELIABLE, handle, threading.Lock(), errors.append)
    try:
        pub = ros.create_publisher(Int32, "renamed", RELIABLE)
        assert wait_for(lambda: pub.get_subscription_count() == 1)
        for k in range(10):
            pub.publish(Int32(data=k))
        assert wait_for(lambda: bool(errors))
        assert isinstance(errors[0], RuntimeError) and "bug in the handler" in str(errors[0])
        assert wait_for(lambda: not thread._thread.is_alive())
        assert handled == [0, 1, 2, 3]  # nothing after the failure
    finally:
        thread.destroy()


def test_runs_beside_an_executor_and_stops_when_destroyed(ros: Any) -> None:
    """The executor spins the node's own entities meanwhile; destroy() returns promptly."""
    got: list[int] = []
    timer_calls: list[int] = []
    ros.create_timer(0.01, lambda: timer_calls.append(1))
    ex = SingleThreadedExecutor(context=ros.context)
    ex.add_node(ros)
    spinner = ExecutorThread(ex)
    thread = InputThread(ros, Int32, "data", RELIABLE, lambda m: got.append(m.data), threading.Lock(),
                         lambda exc: None)
    try:
        pub = ros.create_publisher(Int32, "renamed", RELIABLE)
        assert wait_for(lambda: pub.get_subscription_count() == 1)
        for k in range(50):
            pub.publish(Int32(data=k))
            time.sleep(0.001)
        assert wait_for(lambda: len(got) == 50)
        assert wait_for(lambda: len(timer_calls) >= 3)  # the executor ran its own timer meanwhile
        # the executor spun the node with the input subscription on it and never ran its callback
        # (it raises); the spin thread is still alive
        assert spinner.alive
    finally:
        thread.destroy()  # returns once the thread has ended (checked below), however busy the machine
        spinner.stop()
    assert not thread._thread.is_alive()


def test_a_bug_in_the_node_input_handling_stops_the_node_loudly() -> None:
    """occupant_node: an exception in the input thread is logged, shuts the context down, main exits 1."""
    from builtin_interfaces.msg import Time
    from sensor_msgs.msg import Imu

    from occupant_ros.node import OccupantNode

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = OccupantNode(context=ctx, namespace="fatal_test")
    tester = rclpy.create_node("fatal_tester", context=ctx, namespace="fatal_test")
    try:
        def broken(*args: Any) -> None:
            raise ZeroDivisionError("injected")
        node.live.settle = broken  # what follows the compiled call for a message it does not publish
        pub = tester.create_publisher(Imu, "imu", RELIABLE)
        assert wait_for(lambda: pub.get_subscription_count() == 1)
        msg = Imu()
        msg.linear_acceleration.z = 9.81
        msg.linear_acceleration_covariance[0] = -1.0  # not provided: rejected
        msg.header.stamp = Time(sec=1_700_000_000)
        pub.publish(msg)
        assert wait_for(lambda: node.fatal_error is not None)
        assert node.fatal_error == "ZeroDivisionError: injected"
        assert wait_for(lambda: not ctx.ok())  # rclpy.spin in main() returns, main exits 1
    finally:
        node.destroy_node()
        tester.destroy_node()
        rclpy.try_shutdown(context=ctx)


def test_idle_runs_under_the_lock_between_samples_and_without_input(ros: Any) -> None:
    lock = threading.Lock()
    events: list[str] = []

    def idle() -> None:
        assert lock.locked()
        events.append("idle")

    thread = InputThread(ros, Int32, "data", RELIABLE, lambda m: events.append(f"msg{m.data}"), lock,
                         lambda exc: events.append(repr(exc)), idle=idle)
    try:
        # no input: still called, at least every WAKE_TIMEOUT_NS (0.1 s)
        assert wait_for(lambda: events.count("idle") >= 3)
        pub = ros.create_publisher(Int32, "renamed", RELIABLE)
        assert wait_for(lambda: pub.get_subscription_count() == 1)
        pub.publish(Int32(data=7))
        assert wait_for(lambda: "msg7" in events and events[-1] == "idle")
        assert events[events.index("msg7") + 1] == "idle"  # straight after the queue is emptied
    finally:
        thread.destroy()


def test_idle_still_runs_when_the_queue_never_empties(ros: Any) -> None:
    """A sustained overload: 500 messages already queued are handled with idle() between them."""
    from occupant_ros.node._input_thread import IDLE_AT_LEAST_EVERY

    events: list[str] = []
    gate = threading.Event()

    def handle(msg: Int32) -> None:
        gate.wait(5.0)  # hold the first message until all 500 are queued
        events.append("msg")

    pub = ros.create_publisher(Int32, "renamed", RELIABLE)
    thread = InputThread(ros, Int32, "data", RELIABLE, handle, threading.Lock(), lambda exc: events.append("error"),
                         idle=lambda: events.append("idle"))
    try:
        assert wait_for(lambda: pub.get_subscription_count() == 1)
        for k in range(500):
            pub.publish(Int32(data=k))
        # acknowledged = in the reader's queue, while the first one is held in handle()
        assert pub.wait_for_all_acked(Duration(seconds=120))
        start = len(events)
        gate.set()
        assert wait_for(lambda: events.count("msg") == 500)
        run = events[start:]
        first_msg = run.index("msg")
        gaps = [len(list(g)) for is_msg, g in itertools.groupby(run[first_msg:], lambda e: e == "msg")
                if is_msg]
        assert max(gaps) <= IDLE_AT_LEAST_EVERY + 1, gaps  # never more than that many samples without idle()
    finally:
        thread.destroy()
