"""Streaming reader for recordings that follow the convention.

`open_recording` checks the file's CRCs and reads the header, summary and
metadata when it opens a file; `Recording.messages` decodes one MCAP chunk at a
time, so memory does not grow with the length of the recording. `open_mcap`
gives the same checked view of any ROS 2 MCAP file with undecoded payloads
(for `occupant play`). Every failure to read the file (I/O, truncation,
corruption, undecodable messages) surfaces as one RecordingError whose message
names the file.
"""

from __future__ import annotations

import io
import math
import os
import struct
import zlib
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np
from mcap.opcode import Opcode
from mcap.reader import McapReader, make_reader
from mcap.records import Channel, Schema
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory

from occupant_ros.errors import QUOTE_LIMIT, RecordingError, one_line
from occupant_ros.recording import convention as cv
from occupant_ros.recording._limits import DEFAULT_LIMITS, SizeExceeded, SizeLimits, check_sizes

_MAGIC = b"\x89MCAP0\r\n"
_FOOTER_SIZE = 1 + 8 + 8 + 8 + 4  # opcode, length, summary_start, summary_offset_start, summary_crc
_DATA_END_SIZE = 1 + 8 + 4  # opcode, length, data_section_crc
_CRC_BLOCK = 1 << 20


def _crc32(stream: IO[bytes], start: int, end: int) -> int:
    stream.seek(start)
    crc, left = 0, end - start
    while left > 0:
        block = stream.read(min(_CRC_BLOCK, left))
        if not block:
            raise ValueError("file ends inside a CRC-covered section")
        crc = zlib.crc32(block, crc)
        left -= len(block)
    return crc


def verify_integrity(stream: IO[bytes]) -> int:
    """ValueError unless every CRC the file carries matches its bytes; the offset of the DataEnd record.

    MCAP's data-section CRC (DataEnd record) covers every byte from the magic to
    the end of the data section: header, schemas, channels, chunks, metadata and
    attachment records. The summary CRC (Footer) covers the summary section and
    the footer's offsets. A CRC of zero means "not written" (allowed by the
    format); then that section is not checked here. Chunk CRCs are checked by
    the mcap reader when a chunk is decompressed.
    """
    if not stream.seekable():
        raise ValueError("not a regular file (cannot seek)")
    size = stream.seek(0, io.SEEK_END)
    if size < 2 * len(_MAGIC) + _FOOTER_SIZE + _DATA_END_SIZE:
        raise ValueError(f"{size} bytes is too short for an MCAP file")
    stream.seek(0)
    if stream.read(len(_MAGIC)) != _MAGIC:
        raise ValueError("no MCAP magic at the start")
    footer_at = size - len(_MAGIC) - _FOOTER_SIZE
    stream.seek(footer_at)
    footer = stream.read(_FOOTER_SIZE + len(_MAGIC))
    if footer[_FOOTER_SIZE:] != _MAGIC:
        raise ValueError("no MCAP magic at the end (truncated?)")
    opcode, length, summary_start, summary_offset_start, summary_crc = struct.unpack("<BQQQI", footer[:_FOOTER_SIZE])
    if opcode != Opcode.FOOTER or length != _FOOTER_SIZE - 9:
        raise ValueError("no footer record before the end magic")
    if summary_start > footer_at or summary_offset_start > footer_at:
        raise ValueError("footer points outside the file")
    if summary_crc != 0:
        actual = _crc32(stream, summary_start or footer_at, footer_at + _FOOTER_SIZE - 4)
        if actual != summary_crc:
            raise ValueError(f"summary CRC mismatch (stored {summary_crc:#010x}, computed {actual:#010x})")
    data_end_at = (summary_start or footer_at) - _DATA_END_SIZE
    if data_end_at < len(_MAGIC):
        raise ValueError("no data section")
    stream.seek(data_end_at)
    opcode, length, data_crc = struct.unpack("<BQI", stream.read(_DATA_END_SIZE))
    if opcode != Opcode.DATA_END or length != 4:
        raise ValueError("no DataEnd record before the summary section")
    if data_crc != 0:
        actual = _crc32(stream, 0, data_end_at)
        if actual != data_crc:
            raise ValueError(f"data section CRC mismatch (stored {data_crc:#010x}, computed {actual:#010x})")
    return data_end_at


@dataclass(frozen=True)
class TopicInfo:
    """One channel of an MCAP file as rosbag2 describes a topic."""

    topic: str
    type_name: str  # schema name, e.g. sensor_msgs/msg/Imu ('' when the channel has no schema)
    message_encoding: str  # 'cdr' for ROS 2
    schema_encoding: str = ""  # 'ros2msg' for the convention
    metadata: Mapping[str, str] = field(default_factory=dict)  # offered_qos_profiles, topic_type_hash
    message_count: int | None = None  # from the summary statistics, when present


def _scan_topics(reader: McapReader, stream: IO[bytes], summary: Any) -> dict[str, TopicInfo]:
    """Topic -> TopicInfo from the summary, or from the records when the file has no summary."""
    if summary is not None:
        schemas = summary.schemas
        channels = list(summary.channels.values())
        counts = summary.statistics.channel_message_counts if summary.statistics is not None else None
    else:  # scan the records (headers only are kept, messages are dropped)
        stream.seek(0)
        schemas, channels, counts = {}, [], None
        for record in StreamReader(stream, skip_magic=False).records:
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels.append(record)
    found: dict[str, TopicInfo] = {}
    for ch in channels:
        schema = schemas.get(ch.schema_id)
        found[ch.topic] = TopicInfo(
            topic=ch.topic,
            type_name=schema.name if schema is not None else "",
            message_encoding=ch.message_encoding,
            schema_encoding=schema.encoding if schema is not None else "",
            metadata=dict(ch.metadata),
            message_count=None if counts is None else int(counts.get(ch.id, 0)),
        )
    return found


class McapFile:
    """An MCAP file with checked CRCs: its topics and undecoded messages. Use through `open_mcap`."""

    def __init__(self, path: Path, stream: IO[bytes], decoder_factories: Iterable[Any] = (),
                 limits: SizeLimits = DEFAULT_LIMITS) -> None:
        self.path = path
        self._stream = stream
        # File content is untrusted and passes through third-party parsers (mcap, zstd, the
        # rosidl msg parser, CDR) that raise many unrelated exception types on bad bytes;
        # at this boundary every one of them means "this file cannot be read".
        try:
            data_end = verify_integrity(stream)
            stream.seek(0)
            self._reader: McapReader = make_reader(stream, validate_crcs=True, decoder_factories=decoder_factories)
            self.header = self._reader.get_header()
            self.summary = self._reader.get_summary()
            indexed = () if self.summary is None else [c.chunk_start_offset for c in self.summary.chunk_indexes]
            check_sizes(stream, data_end, indexed, limits)  # before anything is decompressed
            self.topic_info = _scan_topics(self._reader, stream, self.summary)
        except SizeExceeded as exc:  # a RecordingError that does not name the file yet
            raise self.error(str(exc)) from None
        except RecordingError:
            raise
        except Exception as exc:
            raise self.error(f"not a readable MCAP file ({one_line(exc, QUOTE_LIMIT)})") from None
        if self.header.profile != cv.PROFILE:
            raise self.error(f"MCAP profile is {self.header.profile!r}, expected {cv.PROFILE!r}")

    def error(self, what: str) -> RecordingError:
        return RecordingError(f"{self.path}: {what}")

    def topics(self) -> dict[str, str]:
        """Topic -> ROS type name (e.g. 'sensor_msgs/msg/Imu')."""
        return {topic: info.type_name for topic, info in self.topic_info.items()}

    def time_range_ns(self) -> tuple[int, int] | None:
        """(first, last) message log time [ns] from the summary statistics, if the file has them."""
        stats = None if self.summary is None else self.summary.statistics
        if stats is None or stats.message_count == 0:
            return None
        return stats.message_start_time, stats.message_end_time

    def require(self, topic: str, type_name: str | None = None) -> None:
        """RecordingError listing the topics present unless `topic` exists (with `type_name`)."""
        types = self.topics()
        if topic not in types:
            present = ", ".join(sorted(types)) or "none"
            raise self.error(f"missing required topic {topic} (topics present: {present})")
        if type_name is not None and types[topic] != type_name:
            raise self.error(f"topic {topic} has type {types[topic]!r}, expected {type_name!r}")

    def _iterate(self, iterator: Iterator[Any]) -> Iterator[Any]:
        while True:
            try:
                item = next(iterator)
            except StopIteration:
                return
            except RecordingError:
                raise
            except Exception as exc:  # untrusted bytes, see __init__
                raise self.error(f"corrupt message data ({one_line(exc, QUOTE_LIMIT)})") from None
            yield item

    def raw_messages(self, topics: Iterable[str] | None = None) -> Iterator[tuple[str, int, bytes]]:
        """(topic, log_time_ns, serialized payload) in log-time order, one chunk at a time."""
        wanted = None if topics is None else list(topics)
        for topic in wanted or ():
            self.require(topic)
        for _, channel, message in self._iterate(self._reader.iter_messages(topics=wanted, log_time_order=True)):
            yield channel.topic, message.log_time, bytes(message.data)


class Recording(McapFile):
    """An open recording with its `dataset` metadata. Use through `open_recording`."""

    def __init__(self, path: Path, stream: IO[bytes], limits: SizeLimits = DEFAULT_LIMITS) -> None:
        self._decoders = DecoderFactory()
        super().__init__(path, stream, decoder_factories=[self._decoders], limits=limits)
        try:
            self._prepare_decoders()
            records = [m for m in self._reader.iter_metadata() if m.name == cv.METADATA_NAME]
        except RecordingError:
            raise
        except Exception as exc:  # see McapFile.__init__
            raise self.error(f"not a readable MCAP file ({one_line(exc, QUOTE_LIMIT)})") from None
        if not records:
            raise self.error(f"no '{cv.METADATA_NAME}' metadata record")
        if len(records) > 1:
            raise self.error(f"{len(records)} '{cv.METADATA_NAME}' metadata records, expected one")
        self.metadata: cv.DatasetMetadata = cv.DatasetMetadata.from_record(records[0].metadata, where=str(path))
        span = self.time_range_ns()
        if span is not None and self.metadata.onset_s > (span[1] - span[0]) * 1e-9:
            raise self.error(
                f"onset_s {self.metadata.onset_s:g} s lies after the end of the recording "
                f"({(span[1] - span[0]) * 1e-9:g} s of messages)"
            )

    def _prepare_decoders(self) -> None:
        # Parse every schema now (the factory caches the decoders): a bad schema fails at open.
        if self.summary is None:
            return
        for channel in self.summary.channels.values():
            schema = self.summary.schemas.get(channel.schema_id)
            if schema is not None:
                self._decoders.decoder_for(channel.message_encoding, schema)

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[tuple[str, int, Any]]:
        """(topic, log_time_ns, decoded message) in log-time order, decoded one chunk at a time."""
        wanted = None if topics is None else list(topics)
        for topic in wanted or ():
            self.require(topic)
        for item in self._iterate(self._reader.iter_decoded_messages(topics=wanted, log_time_order=True)):
            yield item.channel.topic, item.message.log_time, item.decoded_message


@contextmanager
def _opened(path: str | os.PathLike[str]) -> Iterator[tuple[Path, IO[bytes]]]:
    path = Path(path)
    try:
        stream = open(path, "rb")
    except OSError as exc:
        raise RecordingError(f"{path}: cannot open: {exc.strerror or exc}") from None
    with stream:
        yield path, stream


@contextmanager
def open_recording(path: str | os.PathLike[str], limits: SizeLimits = DEFAULT_LIMITS) -> Iterator[Recording]:
    """Open a recording for reading; the file is closed when the block ends."""
    with _opened(path) as (p, stream):
        yield Recording(p, stream, limits)


@contextmanager
def open_mcap(path: str | os.PathLike[str], limits: SizeLimits = DEFAULT_LIMITS) -> Iterator[McapFile]:
    """Open any ROS 2 MCAP file (no `dataset` record needed) for its topics and raw messages."""
    with _opened(path) as (p, stream):
        yield McapFile(p, stream, limits=limits)


def _field_error(rec: Recording, topic: str, exc: Exception) -> RecordingError:
    return rec.error(f"{topic} messages do not have the fields of {rec.topics().get(topic)} ({one_line(exc, QUOTE_LIMIT)})")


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
    # imported here, not at the top: writing and inspecting recordings must not load the model
    # (tools/make_recordings.py builds the reference data and never imports it)
    from ..model import validity

    rec.require(cv.IMU_TOPIC, cv.IMU_TYPE)
    present = rec.topics()
    has_accel = present.get(cv.ACCEL_TOPIC) == cv.ACCEL_TYPE
    has_err = present.get(cv.ERR_TOPIC) == cv.BOOL_TYPE
    topics = [cv.IMU_TOPIC] + [cv.ACCEL_TOPIC] * has_accel + [cv.ERR_TOPIC] * has_err
    yaw_acc = math.nan
    err = 0.0 if has_err else math.nan
    pending: tuple[int, float, float, float, float] | None = None  # log time, t, ax, ay, yaw rate
    previous_t = -math.inf
    first_t: float | None = None

    def emit(p: tuple[int, float, float, float, float]) -> np.ndarray:
        nonlocal previous_t, first_t
        _, t, ax, ay, yaw_rate = p
        code = validity.refusal(t, ax, ay, yaw_rate, yaw_acc, err, first_t is not None, previous_t, math.inf)
        if code == validity.NOT_AFTER:
            raise rec.error(f"{cv.IMU_TOPIC} stamps not strictly increasing at t={t!r} (previous {previous_t!r})")
        if code:
            sample = (t, ax, ay, yaw_rate, yaw_acc, err)
            raise rec.error(f"{cv.IMU_TOPIC} sample at t={t!r}: "
                            f"{validity.refusal_message(code, sample, previous_t, math.inf)}")
        previous_t = t
        if first_t is None:
            first_t = t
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
    span = 0.0 if first_t is None else previous_t - first_t
    if rec.metadata.onset_s > span:
        raise rec.error(f"onset_s {rec.metadata.onset_s:g} s lies after the last {cv.IMU_TOPIC} sample ({span:g} s)")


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
