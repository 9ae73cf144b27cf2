"""`occupant play`: publish a recording's messages on live ROS topics with their recorded timing.

Like `ros2 bag play --clock`: messages go out in log-time order, spaced by
their log times divided by --rate, and /clock (rosgraph_msgs/Clock) carries
the recording's time for nodes with use_sim_time. The stored CDR bytes are
published as they are (rclpy publishes `bytes` raw), so nothing is decoded
or re-encoded.
"""

from __future__ import annotations

import argparse
import importlib
import math
import sys
import threading
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

from ..errors import RecordingError

CLOCK_TOPIC = "/clock"
DEFAULT_QOS_DEPTH = 1000  # reliable history deep enough that a 1 kHz stream is not dropped
DEFAULT_CLOCK_RATE_HZ = 100.0
DEFAULT_DELAY_S = 0.5  # lets DDS discovery match subscribers before the first message
SUBSCRIBER_WAIT_S = 10.0
ACK_WAIT_S = 2.0


class PlayError(RecordingError):
    """A recording cannot be played (unreadable, unknown message type, bad option)."""


@dataclass(frozen=True)
class TopicInfo:
    topic: str  # as recorded
    type_name: str  # e.g. sensor_msgs/msg/Imu
    message_encoding: str


def parse_remap(text: str) -> tuple[str, str]:
    """OLD:=NEW from the command line."""
    old, sep, new = text.partition(":=")
    if not sep or not old.strip() or not new.strip():
        raise PlayError(f"--remap {text!r}: expected OLD:=NEW")
    return old.strip(), new.strip()


def message_class(type_name: str) -> Any:
    """The Python message class of 'pkg/msg/Type' (PlayError if that package is not installed)."""
    parts = type_name.split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3 or not all(parts):
        raise PlayError(f"message type {type_name!r} is not pkg/msg/Type")
    try:
        return getattr(importlib.import_module(f"{parts[0]}.{parts[1]}"), parts[2])
    except (ImportError, AttributeError):
        raise PlayError(f"message type {type_name} is not installed") from None


class _Source:
    """Raw (undecoded) messages of an MCAP file, with the same 'one error naming the file' rule as the reader."""

    def __init__(self, path: Path) -> None:
        from mcap.reader import make_reader

        self.path = path
        try:
            self._stream: BinaryIO = open(path, "rb")
        except OSError as exc:
            raise PlayError(f"{path}: cannot open: {exc.strerror or exc}") from None
        try:
            self._reader = make_reader(self._stream, validate_crcs=True)
            self.topics = self._read_topics()
        except PlayError:
            self.close()
            raise
        except Exception as exc:  # untrusted bytes through third-party parsers: any failure = unreadable
            self.close()
            raise PlayError(f"{path}: not a readable MCAP file ({_describe(exc)})") from None

    def _read_topics(self) -> dict[str, TopicInfo]:
        summary = self._reader.get_summary()
        if summary is not None:
            return {
                ch.topic: TopicInfo(ch.topic, summary.schemas[ch.schema_id].name if ch.schema_id in summary.schemas
                                    else "", ch.message_encoding)
                for ch in summary.channels.values()
            }
        from mcap.records import Channel, Schema
        from mcap.stream_reader import StreamReader

        self._stream.seek(0)
        schemas: dict[int, str] = {}
        found: dict[str, TopicInfo] = {}
        for record in StreamReader(self._stream, skip_magic=False).records:
            if isinstance(record, Schema):
                schemas[record.id] = record.name
            elif isinstance(record, Channel):
                found[record.topic] = TopicInfo(record.topic, schemas.get(record.schema_id, ""), record.message_encoding)
        self._stream.seek(0)
        return found

    def messages(self, topics: Iterable[str]) -> Iterator[tuple[str, int, bytes]]:
        iterator = self._reader.iter_messages(topics=list(topics), log_time_order=True)
        while True:
            try:
                _, channel, message = next(iterator)
            except StopIteration:
                return
            except Exception as exc:  # see __init__
                raise PlayError(f"{self.path}: corrupt message data ({_describe(exc)})") from None
            yield channel.topic, message.log_time, bytes(message.data)

    def close(self) -> None:
        self._stream.close()


def _describe(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 160 else text[:157] + "..."


class RecordingPlayer:
    """Publishes one recording through `node`'s publishers; call play() (blocking) from any thread.

    topics: recorded topic names to play (None = all with a ROS 2 CDR encoding).
    remaps: recorded name -> published name. stop: set it to end play early.
    """

    def __init__(
        self,
        node: Any,
        path: str | Path,
        rate: float = 1.0,
        topics: Sequence[str] | None = None,
        remaps: dict[str, str] | None = None,
        loop: bool = False,
        clock: bool = True,
        clock_rate_hz: float = DEFAULT_CLOCK_RATE_HZ,
        delay_s: float = DEFAULT_DELAY_S,
        wait_for_subscribers: Sequence[str] = (),
        qos_depth: int = DEFAULT_QOS_DEPTH,
    ) -> None:
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

        if not (isinstance(rate, (int, float)) and math.isfinite(rate) and rate > 0):
            raise PlayError(f"--rate must be a positive number, not {rate!r}")
        if not (math.isfinite(clock_rate_hz) and clock_rate_hz > 0):
            raise PlayError(f"--clock-rate must be a positive number, not {clock_rate_hz!r}")
        if not (math.isfinite(delay_s) and delay_s >= 0):
            raise PlayError(f"--delay must be >= 0, not {delay_s!r}")
        self.path = Path(path)
        self.node = node
        self.rate = float(rate)
        self.loop = loop
        self.delay_s = delay_s
        self.clock_period_ns = int(1e9 / clock_rate_hz)
        self.stop = threading.Event()
        self.published = 0
        self._source = _Source(self.path)
        try:
            available = self._source.topics
            if topics is not None:
                missing = [t for t in topics if t not in available]
                if missing:
                    present = ", ".join(sorted(available)) or "none"
                    raise PlayError(f"{self.path}: no topic {', '.join(missing)} (topics present: {present})")
                chosen = list(dict.fromkeys(topics))
            else:
                chosen = sorted(t for t, info in available.items() if info.message_encoding == "cdr")
            if not chosen:
                raise PlayError(f"{self.path}: no ROS 2 (CDR) topics to play")
            remaps = dict(remaps or {})
            unknown = [old for old in remaps if old not in chosen]
            if unknown:
                raise PlayError(f"--remap {', '.join(unknown)}: not among the played topics ({', '.join(chosen)})")
            qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=qos_depth,
                             reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
            self.topics = chosen
            self.output_names = {t: remaps.get(t, t) for t in chosen}
            for t in chosen:
                if available[t].message_encoding != "cdr":
                    raise PlayError(f"{self.path}: topic {t} is {available[t].message_encoding!r}, not ROS 2 CDR")
            classes = {t: message_class(available[t].type_name) for t in chosen}
            self._publishers = {t: node.create_publisher(classes[t], self.output_names[t], qos) for t in chosen}
            self._clock_pub = None
            if clock:
                from rosgraph_msgs.msg import Clock

                self._clock_cls = Clock
                self._clock_pub = node.create_publisher(Clock, CLOCK_TOPIC, 10)
            self._wait_for = list(wait_for_subscribers)
            by_output = {v: k for k, v in self.output_names.items()}
            bad = [w for w in self._wait_for if w not in by_output]
            if bad:
                raise PlayError(f"--wait-for-subscriber {', '.join(bad)}: not a played topic")
            self._wait_pubs = [self._publishers[by_output[w]] for w in self._wait_for]
        except BaseException:
            self._source.close()
            raise

    def _publish_clock(self, log_time_ns: int) -> None:
        if self._clock_pub is None:
            return
        from builtin_interfaces.msg import Time

        msg = self._clock_cls()
        msg.clock = Time(sec=log_time_ns // 1_000_000_000, nanosec=log_time_ns % 1_000_000_000)
        self._clock_pub.publish(msg)

    def _wait_until(self, deadline: float) -> bool:
        """Sleep until the monotonic deadline; False if stopped."""
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                return not self.stop.is_set()
            if self.stop.wait(min(left, 0.05)):
                return False

    def _wait_for_subscribers(self) -> None:
        deadline = time.monotonic() + SUBSCRIBER_WAIT_S
        for topic, pub in zip(self._wait_for, self._wait_pubs):
            while pub.get_subscription_count() == 0:
                if time.monotonic() > deadline:
                    raise PlayError(f"no subscriber on {topic} within {SUBSCRIBER_WAIT_S:g} s")
                if self.stop.wait(0.02):
                    return

    def play(self) -> int:
        """Publish until the end (or forever with loop, until stop is set); returns the messages published."""
        try:
            self._wait_for_subscribers()
            if self.delay_s and not self._wait_until(time.monotonic() + self.delay_s):
                return self.published
            while not self.stop.is_set():
                self._play_once()
                if not self.loop:
                    break
            for pub in self._publishers.values():
                from rclpy.duration import Duration

                pub.wait_for_all_acked(Duration(seconds=ACK_WAIT_S))
            return self.published
        finally:
            self._source.close()

    def _play_once(self) -> None:
        start_wall: float | None = None
        start_log = 0
        last_clock: int | None = None
        for topic, log_time, data in self._source.messages(self.topics):
            if start_wall is None:
                start_wall, start_log = time.monotonic(), log_time
            elif not self._wait_until(start_wall + (log_time - start_log) * 1e-9 / self.rate):
                return
            if last_clock is None or log_time - last_clock >= self.clock_period_ns:
                self._publish_clock(log_time)
                last_clock = log_time
            self._publishers[topic].publish(data)
            self.published += 1


# --------------------------------------------------------------------------- CLI
def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("bag", type=Path, metavar="BAG", help="MCAP recording (ROS 2 CDR messages)")
    p.add_argument("--rate", type=float, default=1.0, help="playback speed factor (default 1)")
    p.add_argument("--loop", action="store_true", help="start over at the end, until Ctrl-C")
    p.add_argument("--topics", nargs="+", metavar="TOPIC", help="play only these recorded topics")
    p.add_argument("--remap", action="append", default=[], metavar="OLD:=NEW",
                   help="publish recorded topic OLD as NEW, e.g. /vehicle/imu:=/imu; repeatable")
    p.add_argument("--no-clock", action="store_true", help="do not publish /clock")
    p.add_argument("--clock-rate", type=float, default=DEFAULT_CLOCK_RATE_HZ,
                   help="most /clock messages per second of recording time (default %(default)g)")
    p.add_argument("--delay", type=float, default=DEFAULT_DELAY_S,
                   help="wait this long [s] before the first message, for discovery (default %(default)g)")
    p.add_argument("--wait-for-subscriber", action="append", default=[], metavar="TOPIC",
                   help="start only once TOPIC (published name) has a subscriber; repeatable")


def run(args: argparse.Namespace) -> int:
    import rclpy

    remaps = dict(parse_remap(text) for text in args.remap)
    rclpy.init()
    try:
        node = rclpy.create_node("occupant_player")
        player = RecordingPlayer(
            node, args.bag, rate=args.rate, topics=args.topics, remaps=remaps, loop=args.loop,
            clock=not args.no_clock, clock_rate_hz=args.clock_rate, delay_s=args.delay,
            wait_for_subscribers=args.wait_for_subscriber,
        )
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
        rclpy.try_shutdown()
