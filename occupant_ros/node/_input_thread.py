"""A subscription served by a thread of its own, outside rclpy's executor.

rclpy's executor rebuilds a wait set of every entity of the node (subscriptions,
timers, the parameter services) and runs a Python task per callback: a few
hundred µs of CPU per message, which at 1 kHz is most of the node's work and,
on a loaded machine, most of its latency. The input stream needs none of that:
this thread waits on the input subscription alone and takes every queued
message as soon as it wakes. The executor keeps everything else (parameters,
the reset service, diagnostics), and a lock shared with those callbacks
serialises them with the input handling.

The subscription is made with `Node.create_subscription`, so remapping,
namespaces and the node's graph queries apply as to any of its
subscriptions, in a callback group whose `can_execute` is always false: an
executor that spins the node skips it when it builds its wait set, and never
takes from it. This thread waits on the subscription's handle and takes its
messages with the wait-set and `take_message` calls that
`rclpy.wait_for_message` makes. What that relies on (rclpy 7.1, ROS 2
Jazzy; see docs/node.md): `Executor` skips entities whose group refuses
`can_execute`, and `Subscription.handle` offers `take_message(type, raw)`
returning (message, info) with the info dict's `publication_sequence_number`.
"""

from __future__ import annotations

import ctypes
import sys
import threading
from collections.abc import Callable
from typing import Any

from rclpy.callback_groups import CallbackGroup
from rclpy.guard_condition import GuardCondition
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile

WAKE_TIMEOUT_NS = 100_000_000  # check for shutdown at least this often even with no input
# A thread that wakes for a message waits for the GIL until the running thread
# yields it: by default after 5 ms of Python. 0.2 ms bounds what the executor's
# Python work (diagnostics, parameter changes) can add to an input's latency.
GIL_SWITCH_INTERVAL_S = 2e-4
# idle() also runs after this many messages in one drain, so a sustained overload
# (input faster than it is handled) still gets its diagnostics out
IDLE_AT_LEAST_EVERY = 100


# Linux prctl option that names the calling thread (at most 15 bytes; `top -H`, /proc/<pid>/task/<tid>/comm)
PR_SET_NAME = 15


def name_os_thread(name: str) -> None:
    """Give the calling thread an operating-system name, so its CPU can be read per thread
    (/proc/<pid>/task/<tid>/stat; bench/bench_node_latency.py); nothing where that is not Linux."""
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_NAME, name.encode()[:15], 0, 0, 0)
        except (OSError, AttributeError):
            pass


class NeverExecuted(CallbackGroup):
    """A callback group no executor runs: its entities are served elsewhere (here: by InputThread)."""

    def can_execute(self, entity: Any) -> bool:
        return False

    def beginning_execution(self, entity: Any) -> bool:
        return False

    def ending_execution(self, entity: Any) -> None:
        pass


def _never_called(msg: Any) -> None:
    raise AssertionError("an executor ran the input subscription's callback")


class InputThread:
    """Subscribe `topic` on `node` and call `handle(msg)` for each message, holding `lock`, in a thread.

    With `raw`, `msg` is the serialized message (bytes, as `rclpy.serialization`
    has it) instead of a message object. With `with_info`, `handle(msg, info)` also gets the middleware's message
    info (a dict: source_timestamp and received_timestamp [ns], sequence numbers).
    `idle()`, if given, is called (holding `lock`) each time the queue has been
    emptied, after IDLE_AT_LEAST_EVERY messages in a row, and at least every
    WAKE_TIMEOUT_NS with no input: the place for periodic work that must not
    compete with a sample for the GIL.

    `on_error(exc)` is called (without the lock) if `handle` or `idle` raises:
    the thread then stops, since an exception there is a bug, not bad input.

    Process-wide side effect: the interpreter's GIL switch interval is lowered
    to GIL_SWITCH_INTERVAL_S (never raised). On Linux the thread is named
    `in:<last name of the topic>` (`in:imu`), so its CPU can be read alone.
    """

    def __init__(self, node: Node, msg_type: Any, topic: str, qos: QoSProfile, handle: Callable[[Any], None],
                 lock: threading.Lock, on_error: Callable[[BaseException], None], with_info: bool = False,
                 idle: Callable[[], None] | None = None, raw: bool = False) -> None:
        self.msg_type = msg_type
        self.raw = raw
        self.os_name = topic.rsplit("/", 1)[-1]  # the thread is "in:<last name of the topic>" (Linux)
        self._context = node.context
        self._node = node
        self._subscription = node.create_subscription(msg_type, topic, _never_called, qos,
                                                      callback_group=NeverExecuted())
        self._sub = self._subscription.handle
        self._handle = handle
        self._with_info = with_info
        self._idle = idle
        self._lock = lock
        self._on_error = on_error
        self._stop = False
        self._wake = GuardCondition(callback=None, callback_group=None, context=self._context)
        sys.setswitchinterval(min(sys.getswitchinterval(), GIL_SWITCH_INTERVAL_S))
        self._thread = threading.Thread(target=self._run, name=f"input:{topic}", daemon=True)
        self._thread.start()

    @property
    def topic_name(self) -> str:
        with self._sub:
            return str(self._sub.get_topic_name())

    @property
    def publisher_count(self) -> int:
        """Publishers matched with the subscription (0 also when their QoS is incompatible)."""
        with self._sub:
            return int(self._sub.get_publisher_count())

    def _run(self) -> None:
        name_os_thread("in:" + self.os_name)
        wait_set = _rclpy.WaitSet(1, 1, 0, 0, 0, 0, self._context.handle)
        sub, msg_type, handle, lock, with_info, idle, raw = (self._sub, self.msg_type, self._handle, self._lock,
                                                             self._with_info, self._idle, self.raw)
        try:
            while not self._stop and self._context.ok():
                with sub, self._wake.handle:
                    wait_set.clear_entities()
                    wait_set.add_subscription(sub)
                    wait_set.add_guard_condition(self._wake.handle)
                    wait_set.wait(WAKE_TIMEOUT_NS)  # releases the GIL while it waits
                handled = 0
                while not self._stop:
                    with sub:
                        taken = sub.take_message(msg_type, raw)
                    if taken is None:
                        break
                    with lock:
                        if with_info:
                            handle(taken[0], taken[1])
                        else:
                            handle(taken[0])
                    handled += 1
                    if idle is not None and handled % IDLE_AT_LEAST_EVERY == 0:
                        with lock:
                            idle()
                if idle is not None and not self._stop:
                    with lock:
                        idle()
        except Exception as exc:
            if not self._stop and self._context.ok():
                self._on_error(exc)

    def destroy(self) -> None:
        """Stop the thread (waking it), wait for it, destroy the subscription. Idempotent."""
        if self._stop:
            return
        self._stop = True
        try:
            self._wake.trigger()
        except Exception:
            pass
        if self._thread is not threading.current_thread():
            # No timeout: the thread publishes through publishers its owner destroys next, without
            # rclpy's in-use guard. It sees _stop within one wake (WAKE_TIMEOUT_NS) and one handle().
            # Never call this holding the lock handle() takes.
            self._thread.join()
        self._wake.destroy()
        self._node.destroy_subscription(self._subscription)
