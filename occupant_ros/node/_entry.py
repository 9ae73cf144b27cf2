"""The executables' entry point: the command line, rclpy.init, the node made and spun, the exit status.

`run` serves `occupant_node` and `occupant_lifecycle_node`: `--help` prints the
usage, a start-up error (an argument outside --ros-args, a bad ROS argument,
parameter file or value) is one line on stderr and exit 2, Ctrl-C and SIGTERM
exit 0, a failure of the input handling exits 1. On a cold numba cache the
model compiles in a thread of its own while the node answers its parameter
services (`_started`).
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Callable
from typing import Any, NoReturn

import rclpy
from rclpy.exceptions import NameValidationException
from rclpy.executors import ExternalShutdownException
from rclpy.signals import uninstall_signal_handlers
from rclpy.task import Future
from rclpy.utilities import remove_ros_args

from ..errors import ConfigError, one_line
from . import warmup

# logged at once by a node that must compile its model first (an empty numba cache: `occupant warmup` fills it)
COMPILING = "compiling the model (first start after install)…"

USAGE = """usage: occupant_node [-h] [--ros-args ...]

The occupant model live on vehicle IMU (sensor_msgs/Imu on 'imu') or acceleration
(geometry_msgs/AccelStamped on 'accel', with -p input:=accel) messages.

ROS arguments, for example:
  --ros-args --params-file config/occupant_node.yaml   parameters from a file
  --ros-args -p marker_rate:=10 -p family:="[DA, DD]"  single parameters
  --ros-args -r __ns:=/car -r imu:=/sensors/imu        namespace and remapping

Outputs, parameters and diagnostics: docs/node.md. Exit status: 0 on SIGINT/SIGTERM,
2 on a start-up error (one line on stderr), 1 if the input handling fails."""


def _one_line_error(exc: BaseException) -> str:
    # rcl appends ", at <source file>:<line>" for each layer: not for an operator
    text = one_line(exc)
    return text.split(", at /")[0]


def _startup_error(prog: str, message: str) -> NoReturn:
    print(f"{prog}: error: {message}", flush=True, file=sys.stderr)
    raise SystemExit(2)


def parse_command_line(prog: str, usage: str, args: list[str] | None) -> None:
    """--help prints usage and exits 0; an argument outside --ros-args is a start-up error."""
    argv = list(sys.argv[1:] if args is None else args)
    try:
        rest = remove_ros_args(["x", *argv])[1:]
    except Exception as exc:  # rcl's parser: unknown ROS argument, unreadable parameter file, bad remap
        text = _one_line_error(exc)
        _startup_error(prog, f"unknown ROS arguments {text}" if text.startswith("[") else text)
    if any(a in ("-h", "--help") for a in rest):
        try:
            print(usage.replace("occupant_node", prog), flush=True)
        except BrokenPipeError:  # `occupant_node --help | head`
            sys.stdout = None
        raise SystemExit(0)
    if rest:
        _startup_error(prog, f"unexpected argument {rest[0]!r} (ROS arguments go after --ros-args; see --help)")


def run(prog: str, usage: str, make_node: Callable[[bool], Any], args: list[str] | None,
        start: Callable[[Any], None] | None = None) -> None:
    """rclpy.init, make the node (make_node(start)), spin it; start-up errors are one line and exit 2.

    start: what starts a node made with make_node(False) once the model is compiled (None: nothing,
    as for a managed node, which its lifecycle transitions start).
    """
    parse_command_line(prog, usage, args)
    try:
        rclpy.init(args=args)
    except Exception as exc:  # bad ROS arguments or parameter file: rcl says which
        _startup_error(prog, _one_line_error(exc))
    node = None
    try:
        node = _started(make_node, start)
        if node is not None:
            rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ConfigError, NameValidationException) as exc:
        print(f"{prog}: error: {_one_line_error(exc)}", flush=True, file=sys.stderr)
        raise SystemExit(2) from None
    finally:
        # On SIGINT/SIGTERM rclpy's signal thread triggers the executors' SIGINT guard conditions,
        # then shuts the contexts down, without the GIL; the trigger wakes this thread, which can get
        # here first. Uninstalling the handlers joins that thread, so the teardown below (the global
        # executor frees those guard conditions and rclpy's list of them) never runs under it.
        uninstall_signal_handlers()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    if node is not None and node.fatal_error is not None:
        print(f"{prog}: error: {node.fatal_error}", flush=True, file=sys.stderr)
        raise SystemExit(1)


def _started(make_node: Callable[[bool], Any], start: Callable[[Any], None] | None) -> Any:
    """make_node(start), the node ready to spin, or None if the context was shut down (Ctrl-C) first.

    On a cold numba cache the compile (tens of seconds) runs in a thread of its own, after a log line
    that says so, while the node, made with start=False, answers its parameter services; it starts
    (its model and topics) when the compile is done.
    """
    if not warmup.is_cold():
        return make_node(True)
    node = make_node(False)
    node.get_logger().info(COMPILING)
    compiled = Future()

    def compile_all() -> None:
        try:
            warmup.warm()
        except Exception:  # start(node) below meets the same error and reports it
            pass
        compiled.set_result(None)

    threading.Thread(target=compile_all, name="occupant-compile", daemon=True).start()
    rclpy.spin_until_future_complete(node, compiled)
    if not compiled.done():  # shut down (Ctrl-C) while compiling
        return None
    if start is not None:
        start(node)
    return node
