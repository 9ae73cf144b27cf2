"""`occupant play`: publish a recording's messages on live ROS topics with their recorded timing.

Like `ros2 bag play` (same option names and defaults where an option exists in
both): messages go out in log-time order, spaced by their log times divided by
--rate, under the recorded QoS offer; /clock (rosgraph_msgs/Clock) carries the
recording's time only with --clock. The stored CDR bytes are published as they
are (rclpy publishes `bytes` raw), after checking that they decode as the
installed message type.

A recording is untrusted input: message classes come only from installed ROS
interface packages (the ament index's `rosidl_interfaces` resource), never from
an arbitrary module its schema names, and every failure is one RecordingError.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import threading
import time
from collections.abc import Mapping, Sequence
from contextlib import ExitStack
from pathlib import Path
from typing import Any

from mcap.well_known import MessageEncoding, SchemaEncoding

from ..errors import QUOTE_LIMIT, RecordingError, one_line, quote
from ..loading import parse_yaml, read_yaml
from ..recording import DEFAULT_LIMITS, SizeLimits, TopicInfo, open_mcap
from ._options import add_size_limit_options, size_limits_from_args

CLOCK_TOPIC = "/clock"
DEFAULT_QOS_DEPTH = 1000  # KEEP_LAST depth of every publisher: a 1 kHz stream is not dropped
DEFAULT_CLOCK_HZ = 40.0  # `--clock` without a value, as ros2 bag play
SUBSCRIBER_WAIT_S = 10.0
_MAX_QOS_TEXT = 64 * 1024  # an offered_qos_profiles value longer than this is not rosbag2's
_TYPE_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*/msg/[A-Za-z][A-Za-z0-9_]*$")
_ROS2_SCHEMA_ENCODINGS = (SchemaEncoding.ROS2, SchemaEncoding.ROS2IDL)


class PlayError(RecordingError):
    """A recording cannot be played (unreadable, unknown message type, bad option)."""


def parse_remap(text: str) -> tuple[str, str]:
    """OLD:=NEW from the command line."""
    old, sep, new = text.partition(":=")
    if not sep or not old.strip() or not new.strip():
        raise PlayError(f"--remap {quote(text)}: expected OLD:=NEW")
    return old.strip(), new.strip()


def message_class(type_name: str) -> Any:
    """The Python class of 'pkg/msg/Type', only from an installed ROS interface package.

    Like rosidl_runtime_py's get_message, with the name checked first and the
    package looked up in the ament index (resource `rosidl_interfaces`, which
    lists `msg/<Type>.idl`), so no module a recording names is imported unless
    it is a ROS message package that declares that type.
    """
    from ament_index_python.resources import get_resource

    if not isinstance(type_name, str) or not _TYPE_NAME.fullmatch(type_name):
        raise PlayError(f"message type {quote(str(type_name))} is not pkg/msg/Type")
    pkg, _, name = type_name.split("/")
    try:
        content, _ = get_resource("rosidl_interfaces", pkg)
    except LookupError:
        raise PlayError(f"message type {type_name} is not installed (no ROS interface package {quote(pkg)})") from None
    declared = {line.strip() for line in content.splitlines()}
    if not ({f"msg/{name}.idl", f"msg/{name}.msg"} & declared):
        raise PlayError(f"message type {type_name} is not installed (package {pkg} has no msg/{name})")
    import importlib

    try:
        cls = getattr(importlib.import_module(f"{pkg}.msg"), name)
    except (ImportError, AttributeError):
        raise PlayError(f"message type {type_name} is not installed (no Python module {pkg}.msg.{name})") from None
    if not (isinstance(cls, type) and hasattr(cls, "_TYPE_SUPPORT")):
        raise PlayError(f"{pkg}.msg.{name} is not a ROS message class")
    return cls


def installed_type_hash(type_name: str) -> str | None:
    """RIHS01 type hash of an installed message type (share/<pkg>/msg/<Type>.json), None if unknown."""
    from ament_index_python.resources import get_resource

    pkg, _, name = type_name.split("/")
    try:
        _, prefix = get_resource("rosidl_interfaces", pkg)
        description = json.loads((Path(prefix) / "share" / pkg / "msg" / f"{name}.json").read_text())
        return next(h["hash_string"] for h in description["type_hashes"] if h["type_name"] == type_name)
    except (LookupError, OSError, ValueError, KeyError, TypeError, StopIteration):
        return None


# --------------------------------------------------------------------------- QoS
def _policy(kind: Any, value: Any, legacy: Mapping[int, str], what: str) -> Any:
    """A QoS policy from rosbag2's YAML: a short name (version 9) or the rmw enum number (version <= 8)."""
    if isinstance(value, bool):
        raise ValueError(f"{what} {quote(value)}")
    if isinstance(value, int):
        value = legacy.get(value, "unknown")
    if not isinstance(value, str):
        raise ValueError(f"{what} {quote(value)}")
    try:
        return kind.get_from_short_key(value)
    except (KeyError, AttributeError):
        raise ValueError(f"{what} {quote(value, 40)}") from None


def recorded_qos(info: TopicInfo) -> tuple[Any, Any] | None:
    """(reliability, durability) the recorded publishers offered, as ros2 bag play adapts them.

    None when the channel records no offer or its publishers offered different
    policies (ros2 bag play then uses its default: reliable, volatile).
    """
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

    text = info.metadata.get("offered_qos_profiles", "")
    if not text.strip():
        return None
    if len(text) > _MAX_QOS_TEXT:
        raise ValueError(f"{len(text)} characters")
    profiles = parse_yaml(text, "", ValueError)
    if not isinstance(profiles, list) or not all(isinstance(p, dict) for p in profiles):
        raise ValueError("not a list of profiles")
    offers = set()
    for p in profiles:
        reliability = _policy(ReliabilityPolicy, p.get("reliability"), {0: "system_default", 1: "reliable",
                                                                       2: "best_effort"}, "reliability")
        durability = _policy(DurabilityPolicy, p.get("durability"), {0: "system_default", 1: "transient_local",
                                                                    2: "volatile"}, "durability")
        offers.add((reliability, durability))
    if len(offers) != 1:
        return None
    return next(iter(offers))


def load_qos_overrides(path: Path) -> dict[str, Any]:
    """`--qos-profile-overrides-path`: {topic: {history, depth, reliability, ...}} as ros2 bag play reads it."""
    from rclpy.duration import Duration
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

    where = f"--qos-profile-overrides-path {path}"
    data = read_yaml(path, where, PlayError)
    if not isinstance(data, dict):
        raise PlayError(f"{where}: expected a mapping topic -> QoS profile")
    policies = {"history": HistoryPolicy, "reliability": ReliabilityPolicy, "durability": DurabilityPolicy,
                "liveliness": LivelinessPolicy}
    out: dict[str, Any] = {}
    for topic, profile in data.items():
        if not isinstance(topic, str) or not isinstance(profile, dict):
            raise PlayError(f"{where}: {quote(str(topic))} must map to a QoS profile")
        kwargs: dict[str, Any] = {}
        for key, value in profile.items():
            bad = f"{where}: {quote(topic)}: {quote(str(key), 40)} {quote(str(value), 40)} is not valid"
            if key in policies:
                try:
                    kwargs[key] = policies[key].get_from_short_key(str(value))
                except (KeyError, AttributeError):
                    raise PlayError(bad) from None
            elif key in ("deadline", "lifespan", "liveliness_lease_duration"):
                ok = isinstance(value, dict) and set(value) == {"sec", "nsec"} and all(
                    isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in value.values())
                if not ok:
                    raise PlayError(f"{bad} (expected {{sec, nsec}}, non-negative integers)")
                try:
                    kwargs[key] = Duration(seconds=value["sec"], nanoseconds=value["nsec"])
                except (OverflowError, ValueError):
                    raise PlayError(f"{bad} (too long)") from None
            elif key == "depth":
                if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                    raise PlayError(bad)
                kwargs[key] = value
            elif key == "avoid_ros_namespace_conventions":
                if not isinstance(value, bool):
                    raise PlayError(bad)
                kwargs[key] = value
            else:
                raise PlayError(f"{where}: {quote(topic)}: unexpected key {quote(str(key), 40)}")
        kwargs.setdefault("history", HistoryPolicy.KEEP_LAST)
        kwargs.setdefault("depth", DEFAULT_QOS_DEPTH)
        try:
            out[topic] = QoSProfile(**kwargs)
        except Exception as exc:  # rclpy's own check of the combination
            raise PlayError(f"{where}: {quote(topic)}: {' '.join(str(exc).split())[:120]}") from None
    return out


# --------------------------------------------------------------------------- player
def topic_class(path: Path, info: TopicInfo) -> Any:
    """The installed message class for a recorded topic, after checking its encodings and type hash."""
    where = f"{path}: topic {info.topic}"
    if info.message_encoding != MessageEncoding.CDR:
        raise PlayError(f"{where} is {quote(info.message_encoding, 40)}, not ROS 2 CDR")
    if info.schema_encoding not in _ROS2_SCHEMA_ENCODINGS:
        raise PlayError(f"{where}: schema encoding {quote(info.schema_encoding, 40)} is not a ROS 2 one")
    try:
        cls = message_class(info.type_name)
    except PlayError as exc:
        raise PlayError(f"{where}: {exc}") from None
    recorded = info.metadata.get("topic_type_hash", "")
    installed = installed_type_hash(info.type_name) if recorded else None
    if recorded and installed and recorded != installed:
        raise PlayError(f"{where}: recorded type hash {quote(recorded, 80)} differs from the installed "
                        f"{info.type_name} ({installed}): the message definition changed")
    return cls


def topic_qos(path: Path, info: TopicInfo, overrides: Mapping[str, Any] | None = None) -> Any:
    """The publisher QoS of a recorded topic: an override, else the recorded offer (KEEP_LAST DEFAULT_QOS_DEPTH)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    if overrides and info.topic in overrides:
        return overrides[info.topic]
    try:
        offer = recorded_qos(info)
    except ValueError as exc:
        raise PlayError(f"{path}: topic {info.topic}: offered_qos_profiles is not valid ({exc})") from None
    reliability, durability = offer or (ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=DEFAULT_QOS_DEPTH,
                      reliability=reliability, durability=durability)


def _non_negative(value: Any, option: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
        raise PlayError(f"{option} must be a number >= 0, not {quote(value)}")
    return float(value)


class RecordingPlayer:
    """Publishes one recording through `node`'s publishers; call play() (blocking) from any thread.

    topics: recorded topic names to play (None = all with a ROS 2 CDR encoding whose message type is
    installed; as ros2 bag play, the others are left out, `skipped` says why).
    remaps: recorded name -> published name. clock_hz: publish /clock at this
    wall-clock rate (0 = no /clock). delay_s: wait before each pass.
    start_offset_s: start this far into the recording. qos_overrides:
    recorded name -> QoSProfile. wait_acked_timeout_s: after the last message,
    wait this long for reliable acknowledgements (None = do not wait, 0 = forever).
    limits: caps on the recording's decompressed chunks and messages.
    stop: set it to end play early.
    """

    def __init__(
        self,
        node: Any,
        path: str | Path,
        rate: float = 1.0,
        topics: Sequence[str] | None = None,
        remaps: Mapping[str, str] | None = None,
        loop: bool = False,
        clock_hz: float = 0.0,
        delay_s: float = 0.0,
        start_offset_s: float = 0.0,
        qos_overrides: Mapping[str, Any] | None = None,
        wait_acked_timeout_s: float | None = None,
        wait_for_subscribers: Sequence[str] = (),
        limits: SizeLimits = DEFAULT_LIMITS,
    ) -> None:
        if isinstance(rate, bool) or not (isinstance(rate, (int, float)) and math.isfinite(rate) and rate > 0):
            raise PlayError(f"--rate must be a positive number, not {quote(rate)}")
        self.clock_hz = _non_negative(clock_hz, "--clock")
        self.delay_s = _non_negative(delay_s, "--delay")
        self.start_offset_ns = round(_non_negative(start_offset_s, "--start-offset") * 1e9)
        if wait_acked_timeout_s is not None:
            _non_negative(wait_acked_timeout_s, "--wait-for-all-acked")
        self.path = Path(path)
        self.node = node
        self.rate = float(rate)
        self.loop = loop
        self.wait_acked_timeout_s = wait_acked_timeout_s
        self.stop = threading.Event()
        self.published = 0
        self._next_clock = -math.inf
        self._stack = ExitStack()
        self.skipped: dict[str, str] = {}  # topic -> why it is not played (topics=None only)
        try:
            self._source = self._stack.enter_context(open_mcap(self.path, limits))
            available = self._source.topic_info
            chosen = self._chosen(topics, available)
            remaps = dict(remaps or {})
            unknown = [old for old in remaps if old not in chosen]
            if unknown:
                raise PlayError(f"--remap {', '.join(unknown)}: not among the played topics ({', '.join(chosen)})")
            self.topics = chosen
            self.output_names = {t: remaps.get(t, t) for t in chosen}
            self._classes = {t: topic_class(self.path, available[t]) for t in chosen}
            self.qos = {t: topic_qos(self.path, available[t], qos_overrides) for t in chosen}
            self._publishers = {t: self._publisher(t) for t in chosen}
            self._clock_cls: Any = None
            self._clock_pub = None
            if self.clock_hz > 0:
                from rosgraph_msgs.msg import Clock

                self._clock_cls = Clock
                self._clock_pub = node.create_publisher(Clock, CLOCK_TOPIC, 10)
            self._wait_for = list(wait_for_subscribers)
            self._wait_pubs = self._waited_publishers()
            span = self._source.time_range_ns()
            self._bag_start_ns = None if span is None else span[0]
        except BaseException:
            self._stack.close()
            raise

    def _chosen(self, topics: Sequence[str] | None, available: Mapping[str, TopicInfo]) -> list[str]:
        """The recorded topics to play: those asked for (all present), else every installed CDR one."""
        if topics is not None:
            missing = [t for t in topics if t not in available]
            if missing:
                present = ", ".join(sorted(available)) or "none"
                raise PlayError(f"{self.path}: no topic {', '.join(missing)} (topics present: {present})")
            chosen = list(dict.fromkeys(topics))
        else:
            chosen = self._installed(sorted(t for t, info in available.items()
                                            if info.message_encoding == MessageEncoding.CDR), available)
        if self.clock_hz > 0:  # as ros2 bag play: the recording's own /clock is not replayed with --clock
            chosen = [t for t in chosen if t != CLOCK_TOPIC]
        if not chosen:
            why = "; ".join(f"{t}: {reason}" for t, reason in self.skipped.items())
            raise PlayError(f"{self.path}: no ROS 2 (CDR) topics to play" + (f" ({why})" if why else ""))
        return chosen

    def _publisher(self, topic: str) -> Any:
        try:
            return self.node.create_publisher(self._classes[topic], self.output_names[topic], self.qos[topic])
        except Exception as exc:  # rclpy's name and QoS checks raise their own types
            raise PlayError(f"cannot publish {quote(topic)} as {quote(self.output_names[topic])}: "
                            f"{one_line(exc, QUOTE_LIMIT)}") from None

    def _waited_publishers(self) -> list[Any]:
        """The publishers of --wait-for-subscriber's topics (published names)."""
        by_output = {v: k for k, v in self.output_names.items()}
        bad = [w for w in self._wait_for if w not in by_output]
        if bad:
            raise PlayError(f"--wait-for-subscriber {', '.join(bad)}: not a played topic")
        return [self._publishers[by_output[w]] for w in self._wait_for]

    def _publish_clock(self, log_time_ns: int) -> None:
        from builtin_interfaces.msg import Time

        msg = self._clock_cls()
        msg.clock = Time(sec=log_time_ns // 1_000_000_000, nanosec=log_time_ns % 1_000_000_000)
        self._clock_pub.publish(msg)

    def _wait_until(self, deadline: float, clock_at: Any = None) -> bool:
        """Sleep until the monotonic deadline, publishing /clock on its period; False if stopped."""
        period = 1.0 / self.clock_hz if self._clock_pub is not None else math.inf
        while True:
            now = time.monotonic()
            if clock_at is not None and now >= self._next_clock:
                self._publish_clock(clock_at(now))
                self._next_clock += period
                if self._next_clock <= now:  # late (or the first tick): the next one a period from now
                    self._next_clock = now + period
            left = deadline - now
            if left <= 0:
                return not self.stop.is_set()
            step = min(left, 0.05, max(self._next_clock - now, 0.0) if clock_at is not None else left)
            if self.stop.wait(step):
                return False

    def _wait_for_subscribers(self) -> None:
        deadline = time.monotonic() + SUBSCRIBER_WAIT_S
        for topic, pub in zip(self._wait_for, self._wait_pubs):
            while pub.get_subscription_count() == 0:
                if time.monotonic() > deadline:
                    raise PlayError(f"no subscriber on {topic} within {SUBSCRIBER_WAIT_S:g} s")
                if self.stop.wait(0.02):
                    return

    def _installed(self, chosen: list[str], available: Mapping[str, TopicInfo]) -> list[str]:
        """The topics whose message type is installed; the others go to `skipped` with the reason."""
        kept = []
        for t in chosen:
            try:
                message_class(available[t].type_name)
            except PlayError as exc:
                self.skipped[t] = str(exc)
            else:
                kept.append(t)
        return kept

    def play(self) -> int:
        """Publish until the end (or forever with loop, until stop is set); returns the messages published."""
        try:
            self._wait_for_subscribers()
            while not self.stop.is_set():
                if self.delay_s and not self._wait_until(time.monotonic() + self.delay_s):
                    break
                self._play_once()
                if not self.loop:
                    break
            if self.wait_acked_timeout_s is not None:
                from rclpy.duration import Duration

                timeout = Duration(seconds=self.wait_acked_timeout_s) if self.wait_acked_timeout_s else Duration(
                    seconds=-1)
                for pub in self._publishers.values():
                    pub.wait_for_all_acked(timeout)
            return self.published
        finally:
            self._stack.close()

    def _play_once(self) -> None:
        from rclpy.serialization import deserialize_message

        start_wall: float | None = None
        start_log = 0
        self._next_clock = -math.inf
        rate = self.rate

        def clock_at(now: float) -> int:
            return start_log + round((now - start_wall) * rate * 1e9)

        for topic, log_time, data in self._source.raw_messages(self.topics):
            if start_wall is None:
                origin = log_time if self._bag_start_ns is None else min(self._bag_start_ns, log_time)
                start_log = origin + self.start_offset_ns
                start_wall = time.monotonic()
            if log_time < start_log:
                continue
            # /clock runs on the wall clock but never ahead of the message it waits for
            clock = None if self._clock_pub is None else (lambda now, limit=log_time: min(clock_at(now), limit))
            if not self._wait_until(start_wall + (log_time - start_log) * 1e-9 / rate, clock):
                return
            try:  # never republish what a subscriber could not decode
                deserialize_message(data, self._classes[topic])
            except Exception as exc:
                raise PlayError(f"{self.path}: {topic} message at log time {log_time} ns does not decode as "
                                f"{self._source.topic_info[topic].type_name} ({' '.join(str(exc).split())[:120]})"
                                ) from None
            self._publishers[topic].publish(data)
            self.published += 1


# --------------------------------------------------------------------------- CLI
def _number(cast: type, minimum: float, strict: bool):
    """An argparse type: a finite number of type `cast`, above (strict) or at least `minimum`."""
    what = "an integer" if cast is int else "a number"
    bound = f"{'>' if strict else '>='} {minimum:g}"

    def parse(text: str) -> float:
        try:
            value = cast(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{quote(text)} is not {what}") from None
        if not (math.isfinite(value) and (value > minimum if strict else value >= minimum)):
            raise argparse.ArgumentTypeError(f"{quote(text)} must be {bound}")
        return value

    return parse


_positive = _number(float, 0.0, strict=True)
_not_negative = _number(float, 0.0, strict=False)
_not_negative_int = _number(int, 0, strict=False)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("bag", type=Path, metavar="BAG", help="MCAP recording (ROS 2 CDR messages)")
    p.add_argument("-r", "--rate", type=_positive, default=1.0, help="playback speed factor, > 0 (default 1)")
    p.add_argument("--topics", nargs="+", metavar="TOPIC", help="play only these recorded topics")
    p.add_argument("-l", "--loop", action="store_true", help="start over at the end, until Ctrl-C")
    p.add_argument("-m", "--remap", nargs="+", action="extend", default=[], metavar="OLD:=NEW",
                   help="publish recorded topic OLD as NEW, e.g. /vehicle/imu:=/imu")
    p.add_argument("--clock", type=_positive, nargs="?", const=DEFAULT_CLOCK_HZ, default=0.0, metavar="HZ",
                   help=f"publish /clock at HZ (default {DEFAULT_CLOCK_HZ:g} when given without a value); "
                        "off by default")
    p.add_argument("-d", "--delay", type=_not_negative, default=0.0, metavar="S",
                   help="sleep this long [s] before play (each loop) (default 0)")
    p.add_argument("--start-offset", type=_not_negative, default=0.0, metavar="S",
                   help="start this many seconds into the recording (default 0)")
    p.add_argument("--qos-profile-overrides-path", type=Path, metavar="FILE",
                   help="YAML file: recorded topic -> QoS profile (history, depth, reliability, ...)")
    p.add_argument("--wait-for-all-acked", type=_not_negative_int, default=None, metavar="TIMEOUT",
                   help="at the end, wait up to TIMEOUT ms for reliable subscribers to acknowledge (0 = forever)")
    p.add_argument("--wait-for-subscriber", action="append", default=[], metavar="TOPIC",
                   help="start only once TOPIC (published name) has a subscriber; repeatable")
    add_size_limit_options(p)
    p.add_argument("--ros-args", nargs=argparse.REMAINDER, default=None, metavar="ARGS",
                   help="the rest of the command line goes to rclpy as --ros-args ARGS")


def run(args: argparse.Namespace) -> int:
    import rclpy
    from rclpy.signals import uninstall_signal_handlers

    remaps = dict(parse_remap(text) for text in args.remap)
    overrides = load_qos_overrides(args.qos_profile_overrides_path) if args.qos_profile_overrides_path else None
    # Only what the user gave after --ros-args reaches rcl: the remaps above are applied by the
    # player, not handed to rcl as global remap rules.
    ros_args = ["--ros-args", *args.ros_args] if args.ros_args is not None else []
    try:
        rclpy.init(args=ros_args)
    except Exception as exc:  # rcl's argument parser
        raise PlayError(f"--ros-args: {one_line(exc, QUOTE_LIMIT)}") from None
    try:
        try:
            node = rclpy.create_node("occupant_player")
        except Exception as exc:  # a bad node name or namespace from --ros-args
            raise PlayError(f"--ros-args: {one_line(exc, QUOTE_LIMIT)}") from None
        player = RecordingPlayer(
            node, args.bag, rate=args.rate, topics=args.topics, remaps=remaps, loop=args.loop,
            clock_hz=args.clock, delay_s=args.delay, start_offset_s=args.start_offset, qos_overrides=overrides,
            wait_acked_timeout_s=None if args.wait_for_all_acked is None else args.wait_for_all_acked / 1000.0,
            wait_for_subscribers=args.wait_for_subscriber, limits=size_limits_from_args(args),
        )
        for topic, reason in player.skipped.items():
            print(f"occupant play: leaving out {topic}: {reason}", file=sys.stderr)
        print(f"occupant play: {args.bag.name}: {len(player.topics)} topic(s) at rate {args.rate:g}", file=sys.stderr)
        try:
            count = player.play()
        except KeyboardInterrupt:
            player.stop.set()
            print(f"occupant play: stopped after {player.published} messages", file=sys.stderr)
            return 130
        print(f"occupant play: {count} messages published", file=sys.stderr)
        node.destroy_node()
        return 0
    finally:
        # joins rclpy's signal thread first, so its shutdown of the context on SIGINT/SIGTERM
        # cannot race this one (as the node executables do; docs/node.md)
        uninstall_signal_handlers()
        rclpy.try_shutdown()
