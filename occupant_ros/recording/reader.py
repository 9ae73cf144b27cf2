"""Streaming reader for recordings that follow the convention.

`open_recording` reads only the header, summary and metadata when it opens a
file; `Recording.messages` decodes one MCAP chunk at a time, so memory does not
grow with the length of the recording. Every failure to read the file (I/O,
truncation, corruption, undecodable messages) surfaces as one RecordingError
whose message names the file.
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Iterable, Iterator
from contextlib import contextmanager, redirect_stderr
from pathlib import Path
from typing import IO, Any

import numpy as np
from mcap.reader import McapReader, make_reader
from mcap.records import Channel, Schema
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory

from occupant_ros.errors import RecordingError
from occupant_ros.recording import convention as cv

# Layout of one vehicle sample, identical to occupant_ros.model.SAMPLE_FIELDS (docs/architecture.md).
VEHICLE_SAMPLE_FIELDS = ("t", "ax", "ay", "yaw_rate", "yaw_acc", "err")


def _describe(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 160 else text[:157] + "..."


class Recording:
    """An open recording. Use through `open_recording`; not valid after the `with` block."""

    def __init__(self, path: Path, stream: IO[bytes]) -> None:
        self.path = path
        self._stream = stream
        # File content is untrusted and passes through third-party parsers (mcap, zstd, the
        # rosidl msg parser, CDR) that raise many unrelated exception types on bad bytes;
        # at this boundary every one of them means "this file cannot be read".
        try:
            self._decoders = DecoderFactory()
            self._reader: McapReader = make_reader(stream, validate_crcs=True, decoder_factories=[self._decoders])
            header = self._reader.get_header()
            summary = self._reader.get_summary()
            self._prepare_decoders(summary)
            records = [m for m in self._reader.iter_metadata() if m.name == cv.METADATA_NAME]
            self._topic_types = self._read_topic_types(summary)
        except RecordingError:
            raise
        except Exception as exc:
            raise self.error(f"not a readable MCAP file ({_describe(exc)})") from None
        if header.profile != cv.PROFILE:
            raise self.error(f"MCAP profile is {header.profile!r}, expected {cv.PROFILE!r}")
        if not records:
            raise self.error(f"no '{cv.METADATA_NAME}' metadata record")
        if len(records) > 1:
            raise self.error(f"{len(records)} '{cv.METADATA_NAME}' metadata records, expected one")
        self.metadata: cv.DatasetMetadata = cv.DatasetMetadata.from_record(records[0].metadata, where=str(path))

    def error(self, what: str) -> RecordingError:
        return RecordingError(f"{self.path}: {what}")

    def _prepare_decoders(self, summary: Any) -> None:
        # Parse every schema now (the factory caches the decoders): a bad schema fails at open,
        # and the vendored msg parser's stderr chatter about it is not shown to the user.
        if summary is None:
            return
        with redirect_stderr(io.StringIO()):
            for channel in summary.channels.values():
                schema = summary.schemas.get(channel.schema_id)
                if schema is not None:
                    self._decoders.decoder_for(channel.message_encoding, schema)

    def _read_topic_types(self, summary: Any) -> dict[str, str]:
        if summary is not None:
            return {
                ch.topic: (summary.schemas[ch.schema_id].name if ch.schema_id in summary.schemas else "")
                for ch in summary.channels.values()
            }
        # No summary section: scan the records (headers only are kept, messages are dropped).
        self._stream.seek(0)
        schemas: dict[int, str] = {}
        channels: list[Channel] = []
        for record in StreamReader(self._stream, skip_magic=False).records:
            if isinstance(record, Schema):
                schemas[record.id] = record.name
            elif isinstance(record, Channel):
                channels.append(record)
        return {ch.topic: schemas.get(ch.schema_id, "") for ch in channels}

    def topics(self) -> dict[str, str]:
        """Topic -> ROS type name (e.g. 'sensor_msgs/msg/Imu')."""
        return dict(self._topic_types)

    def require(self, topic: str, type_name: str | None = None) -> None:
        """RecordingError listing the topics present unless `topic` exists (with `type_name`)."""
        if topic not in self._topic_types:
            present = ", ".join(sorted(self._topic_types)) or "none"
            raise self.error(f"missing required topic {topic} (topics present: {present})")
        if type_name is not None and self._topic_types[topic] != type_name:
            raise self.error(f"topic {topic} has type {self._topic_types[topic]!r}, expected {type_name!r}")

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[tuple[str, int, Any]]:
        """(topic, log_time_ns, decoded message) in log-time order, decoded one chunk at a time."""
        wanted = None if topics is None else list(topics)
        for topic in wanted or ():
            self.require(topic)
        iterator = self._reader.iter_decoded_messages(topics=wanted, log_time_order=True)
        while True:
            try:
                item = next(iterator)
            except StopIteration:
                return
            except RecordingError:
                raise
            except Exception as exc:  # untrusted bytes, see __init__
                raise self.error(f"corrupt message data ({_describe(exc)})") from None
            yield item.channel.topic, item.message.log_time, item.decoded_message


@contextmanager
def open_recording(path: str | os.PathLike[str]) -> Iterator[Recording]:
    """Open a recording for reading; the file is closed when the block ends."""
    path = Path(path)
    try:
        stream = open(path, "rb")
    except OSError as exc:
        raise RecordingError(f"{path}: cannot open: {exc.strerror or exc}") from None
    with stream:
        yield Recording(path, stream)


def _field_error(rec: Recording, topic: str, exc: Exception) -> RecordingError:
    return rec.error(f"{topic} messages do not have the fields of {rec.topics().get(topic)} ({_describe(exc)})")


def stamp_seconds(message: Any) -> float:
    """Header stamp of a stamped message as float seconds."""
    stamp = message.header.stamp
    return stamp.sec + stamp.nanosec * 1e-9


def read_vehicle_samples(rec: Recording) -> Iterator[np.ndarray]:
    """Stream vehicle samples [t, ax, ay, yaw_rate, yaw_acc, err] (shape (6,)) from /vehicle/imu.

    t is the absolute header stamp in seconds (the caller subtracts its start).
    ax, ay: specific force x/y of the level, identity-mounted IMU, which equal the
    vehicle's acceleration (gravity acts on z only). yaw_acc: latest
    /vehicle/accel angular.z at or before the sample (NaN before the first one or
    without that topic). err: latched /vehicle/err_command (0 before the first
    command; NaN when the recording has no such topic). An IMU sample is emitted
    only after every message with the same log time has been seen, so ties in
    log time between topics do not depend on their order in the file.
    """
    rec.require(cv.IMU_TOPIC, cv.IMU_TYPE)
    present = rec.topics()
    has_accel = present.get(cv.ACCEL_TOPIC) == cv.ACCEL_TYPE
    has_err = present.get(cv.ERR_TOPIC) == cv.BOOL_TYPE
    topics = [cv.IMU_TOPIC] + [cv.ACCEL_TOPIC] * has_accel + [cv.ERR_TOPIC] * has_err
    yaw_acc = math.nan
    err = 0.0 if has_err else math.nan
    pending: tuple[int, float, float, float, float] | None = None  # log time, t, ax, ay, yaw rate
    previous_t = -math.inf

    def emit(p: tuple[int, float, float, float, float]) -> np.ndarray:
        nonlocal previous_t
        _, t, ax, ay, yaw_rate = p
        if not all(math.isfinite(v) for v in (t, ax, ay, yaw_rate)):
            raise rec.error(f"{cv.IMU_TOPIC} sample at t={t!r} has non-finite values")
        if t <= previous_t:
            raise rec.error(f"{cv.IMU_TOPIC} stamps not strictly increasing at t={t!r} (previous {previous_t!r})")
        previous_t = t
        return np.array([t, ax, ay, yaw_rate, yaw_acc, err], dtype=float)

    for topic, log_time, msg in rec.messages(topics):
        if pending is not None and log_time > pending[0]:
            yield emit(pending)
            pending = None
        try:
            if topic == cv.IMU_TOPIC:
                f = msg.linear_acceleration
                imu = (log_time, stamp_seconds(msg), float(f.x), float(f.y), float(msg.angular_velocity.z))
                if pending is not None:
                    yield emit(pending)
                pending = imu
            elif topic == cv.ACCEL_TOPIC:
                yaw_acc = float(msg.accel.angular.z)
            else:
                err = 1.0 if msg.data else 0.0
        except (AttributeError, TypeError, ValueError) as exc:  # schema in the file lacks the fields
            raise _field_error(rec, topic, exc) from None
    if pending is not None:
        yield emit(pending)


def read_reference_channels(rec: Recording) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """All /reference/* and /volunteer/* channels as topic -> (t [s] (n,), xyz (n, 3)).

    These channels are a few hundred samples each, so they are loaded whole
    (the vehicle stream, which can be long, is streamed by read_vehicle_samples).
    """
    wanted = {
        topic: type_name
        for topic, type_name in rec.topics().items()
        if cv.is_reference_topic(topic) and type_name in (cv.POINT_TYPE, cv.VECTOR_TYPE)
    }
    times: dict[str, list[float]] = {topic: [] for topic in wanted}
    values: dict[str, list[tuple[float, float, float]]] = {topic: [] for topic in wanted}
    if wanted:
        for topic, _, msg in rec.messages(sorted(wanted)):
            try:
                v = msg.point if wanted[topic] == cv.POINT_TYPE else msg.vector
                times[topic].append(stamp_seconds(msg))
                values[topic].append((float(v.x), float(v.y), float(v.z)))
            except (AttributeError, TypeError, ValueError) as exc:  # schema in the file lacks the fields
                raise _field_error(rec, topic, exc) from None
    return {
        topic: (np.asarray(times[topic], dtype=float), np.asarray(values[topic], dtype=float).reshape(-1, 3))
        for topic in wanted
    }
