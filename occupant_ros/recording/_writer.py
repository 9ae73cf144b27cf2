"""Write recordings that follow the convention (MCAP, ROS 2 CDR, `dataset` metadata record).

The file is laid out as rosbag2's MCAP storage plugin (Jazzy) writes one: profile
`ros2`, `ros2msg` schemas, `cdr` channels carrying `offered_qos_profiles` and
`topic_type_hash` metadata, and a `rosbag2` metadata record with the bag
metadata, next to the convention's `dataset` record. Chunk, data-section and
summary CRCs are all written, so a reader can detect any changed byte.

The file is written to a temporary beside `path` (occupant_ros.outputs) and
renamed over `path` only by a successful close(), so a failed or interrupted
write never replaces an existing recording and never leaves a half file under
the final name; `path` itself must be a regular file or a new name.
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType
from typing import Any

from mcap.writer import LIBRARY_IDENTIFIER, CompressionType
from mcap.writer import Writer as McapWriter

# The CDR encoder that mcap_ros2.writer.Writer uses; that Writer cannot attach channel metadata.
from mcap_ros2 import __version__ as _MCAP_ROS2_VERSION
from mcap_ros2._dynamic import EncoderFunction, serialize_dynamic

from occupant_ros.errors import QUOTE_LIMIT, OutputError, RecordingError, one_line, quote
from occupant_ros.outputs import AtomicFile
from occupant_ros.recording import convention as cv

# Small chunks keep readers streaming: a reader decompresses one chunk at a time.
CHUNK_SIZE_BYTES = 64 * 1024
_UNKNOWN_ORIENTATION = [-1.0] + [0.0] * 8  # REP 145: orientation_covariance[0] = -1 -> no orientation
_ZERO_COVARIANCE = [0.0] * 9  # 0 = covariance unknown


def _stamp(t: float) -> tuple[int, dict[str, int]]:
    """Nanoseconds and builtin_interfaces/Time of a time in seconds (rounded to the ns)."""
    ns = round(t * 1e9)
    return ns, {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


class RecordingWriter:
    """Writes one recording. Write messages in non-decreasing time so chunks do not overlap."""

    def __init__(self, path: str | os.PathLike[str], metadata: cv.DatasetMetadata,
                 inputs: Iterable[str | os.PathLike[str]] = ()) -> None:
        """`inputs`: files this recording is made from; `path` naming one of them is refused."""
        if not isinstance(metadata, cv.DatasetMetadata):
            raise RecordingError(f"{path}: metadata must be a DatasetMetadata, not {type(metadata).__name__}")
        self.path = Path(path)
        try:
            self._file = AtomicFile(self.path, binary=True, inputs=inputs)
        except OutputError as exc:
            raise RecordingError(str(exc)) from None
        self._stream = self._file.stream
        self._closed = False
        self._writer = McapWriter(
            self._stream, chunk_size=CHUNK_SIZE_BYTES, compression=CompressionType.ZSTD,
            enable_crcs=True, enable_data_crcs=True,
        )
        with self._writing():
            self._writer.start(profile=cv.PROFILE,
                               library=f"{LIBRARY_IDENTIFIER} mcap-ros2-support/{_MCAP_ROS2_VERSION}")
            self._writer.add_metadata(cv.METADATA_NAME, metadata.to_record())
        self._schemas: dict[str, int] = {}  # type -> schema id
        self._encoders: dict[str, EncoderFunction] = {}  # type -> CDR encoder
        self._channels: dict[str, tuple[int, str]] = {}  # topic -> (channel id, type), in creation order
        self._counts: dict[str, int] = {}
        self._time_range: tuple[int, int] | None = None

    # ------------------------------------------------------------------ messages
    def write_imu(self, t: float, ax: float, ay: float, yaw_rate: float, frame_id: str = cv.IMU_FRAME) -> None:
        """Vehicle IMU sample; ax, ay are accelerations [m/s²], stored as REP 145 specific force."""
        self._check_finite(cv.IMU_TOPIC, t=t, ax=ax, ay=ay, yaw_rate=yaw_rate)
        # Specific force = acceleration - gravity; gravity is -G along z up, so a level vehicle reads +G.
        message = {
            "header": self._header(t, frame_id),
            "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
            "orientation_covariance": _UNKNOWN_ORIENTATION,
            "angular_velocity": {"x": 0.0, "y": 0.0, "z": float(yaw_rate)},
            "angular_velocity_covariance": _ZERO_COVARIANCE,
            "linear_acceleration": {"x": float(ax), "y": float(ay), "z": cv.GRAVITY_MPS2},
            "linear_acceleration_covariance": _ZERO_COVARIANCE,
        }
        self._write(cv.IMU_TOPIC, cv.IMU_TYPE, t, message)

    def write_accel(self, t: float, ax: float, ay: float, yaw_acc: float, frame_id: str = cv.IMU_FRAME) -> None:
        """Vehicle acceleration [m/s²] and yaw acceleration [rad/s²] (AccelStamped)."""
        self._check_finite(cv.ACCEL_TOPIC, t=t, ax=ax, ay=ay, yaw_acc=yaw_acc)
        message = {
            "header": self._header(t, frame_id),
            "accel": {
                "linear": {"x": float(ax), "y": float(ay), "z": 0.0},
                "angular": {"x": 0.0, "y": 0.0, "z": float(yaw_acc)},
            },
        }
        self._write(cv.ACCEL_TOPIC, cv.ACCEL_TYPE, t, message)

    def write_err(self, t: float, on: bool) -> None:
        """ERR trigger (True) or release (False) at time t."""
        self._check_finite(cv.ERR_TOPIC, t=t)
        if not isinstance(on, bool):
            raise RecordingError(f"{self.path}: {cv.ERR_TOPIC} value must be a bool, not {quote(on)}")
        self._write(cv.ERR_TOPIC, cv.BOOL_TYPE, t, {"data": on})

    def write_point(
        self, topic: str, t: float, x: float, y: float, z: float, frame_id: str = cv.VEHICLE_FRAME
    ) -> None:
        """PointStamped [m] on any topic; NaN marks a component that was not recorded."""
        self._write_xyz(topic, cv.POINT_TYPE, "point", t, x, y, z, frame_id)

    def write_vector(
        self, topic: str, t: float, x: float, y: float, z: float, frame_id: str = cv.VEHICLE_FRAME
    ) -> None:
        """Vector3Stamped on any topic (belt force: x = tension [N]); NaN = not recorded."""
        self._write_xyz(topic, cv.VECTOR_TYPE, "vector", t, x, y, z, frame_id)

    def write_message(self, topic: str, type_name: str, t: float, message: dict[str, Any]) -> None:
        """Any convention type (MESSAGE_DEFINITIONS) as a dict of its fields, at time t [s] (its log time;
        the header stamp is the caller's). For the prediction topics (occupant_ros.topics)."""
        self._check_finite(topic, t=t)
        if type_name not in cv.MESSAGE_DEFINITIONS:
            raise RecordingError(f"{self.path}: {topic}: cannot write {quote(type_name)}, not a convention type")
        self._write(topic, type_name, t, message)

    def write_copy(self, topic: str, type_name: str, log_time_ns: int, message: Any) -> None:
        """A message read from another recording, every field as it was, at its log time [ns].

        For `occupant replay --output-bag`: re-encoding through write_imu would
        rewrite fields the model does not use (IMU z, covariances).
        """
        self._check_finite(topic)
        if type_name not in cv.MESSAGE_DEFINITIONS:
            raise RecordingError(f"{self.path}: {topic}: cannot copy {quote(type_name)}, not a convention type")
        if isinstance(log_time_ns, bool) or not isinstance(log_time_ns, int) or log_time_ns < 0:
            raise RecordingError(f"{self.path}: {topic} log time must be an integer >= 0 [ns], not {quote(log_time_ns)}")
        self._write_ns(topic, type_name, log_time_ns, message)

    def _write_xyz(
        self, topic: str, msg_type: str, field: str, t: float, x: float, y: float, z: float, frame_id: str
    ) -> None:
        self._check_finite(topic, t=t)
        self._check_not_inf(topic, x=x, y=y, z=z)
        message = {"header": self._header(t, frame_id), field: {"x": float(x), "y": float(y), "z": float(z)}}
        self._write(topic, msg_type, t, message)

    # ------------------------------------------------------------------ lifecycle
    def close(self) -> None:
        """Finish the file and move it to its final name."""
        if self._closed:
            return
        self._closed = True
        try:
            start, end = self._time_range or (0, 0)
            topics = [(topic, type_name, self._counts[topic]) for topic, (_, type_name) in self._channels.items()]
            bag = cv.rosbag2_serialized_metadata(self.path.name, start, end, topics)
            self._writer.add_metadata(cv.ROSBAG2_METADATA_NAME, {"serialized_metadata": bag})
            self._writer.finish()
        except OSError as exc:
            self._file.discard()
            raise RecordingError(f"{self.path}: cannot write ({exc.strerror or one_line(exc, QUOTE_LIMIT)})") from None
        except BaseException:
            self._file.discard()
            raise
        try:
            self._file.commit()
        except OutputError as exc:
            raise RecordingError(str(exc)) from None

    def abort(self) -> None:
        """Drop the partial file; an existing file at `path` stays as it was."""
        if not self._closed:
            self._closed = True
            self._file.discard()

    def __enter__(self) -> RecordingWriter:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()

    # ------------------------------------------------------------------ internals
    def _header(self, t: float, frame_id: str) -> dict[str, Any]:
        return {"stamp": _stamp(t)[1], "frame_id": frame_id}

    def _check_finite(self, topic: str, **values: float) -> None:
        if self._closed:
            raise RecordingError(f"{self.path}: writer is closed")
        if not isinstance(topic, str) or not topic.startswith("/"):
            raise RecordingError(f"{self.path}: topic {quote(topic)} must be a string starting with '/'")
        for name, value in values.items():
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
                raise RecordingError(f"{self.path}: {topic} {name} must be a finite number, not {quote(value)}")
        if "t" in values and values["t"] < 0:
            raise RecordingError(f"{self.path}: {topic} time must be >= 0, not {quote(values['t'])}")

    def _check_not_inf(self, topic: str, **values: float) -> None:
        for name, value in values.items():
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or math.isinf(value):
                raise RecordingError(f"{self.path}: {topic} {name} must be a number or NaN, not {quote(value)}")

    def _write(self, topic: str, type_name: str, t: float, message: dict[str, Any]) -> None:
        self._write_ns(topic, type_name, _stamp(t)[0], message)

    @contextmanager
    def _writing(self) -> Iterator[None]:
        """Writes to the file: a failed one (disk full, I/O error) drops the partial file, in one line."""
        try:
            yield
        except OSError as exc:
            self.abort()
            raise RecordingError(f"{self.path}: cannot write ({exc.strerror or one_line(exc, QUOTE_LIMIT)})") from None

    def _write_ns(self, topic: str, type_name: str, log_time: int, message: Any) -> None:
        with self._writing():
            self._write_message(topic, type_name, log_time, message)

    def _write_message(self, topic: str, type_name: str, log_time: int, message: Any) -> None:
        known = self._channels.get(topic)
        if known is not None and known[1] != type_name:
            raise RecordingError(f"{self.path}: topic {topic} already carries {known[1]}, not {type_name}")
        encoder = self._encoders.get(type_name)
        if encoder is None:
            definition = cv.MESSAGE_DEFINITIONS[type_name]
            encoder = serialize_dynamic(type_name, definition)[type_name]
            self._schemas[type_name] = self._writer.register_schema(
                type_name, cv.SCHEMA_ENCODING, definition.encode()
            )
            self._encoders[type_name] = encoder
        try:
            data = encoder(message)
        except Exception as exc:  # the dynamic encoder raises assorted types on a wrong field
            raise RecordingError(f"{self.path}: {topic}: cannot encode as {type_name} ({' '.join(str(exc).split())})") from None
        if known is None:
            channel_id = self._writer.register_channel(
                topic=topic, message_encoding=cv.MESSAGE_ENCODING, schema_id=self._schemas[type_name],
                metadata={
                    "offered_qos_profiles": cv.offered_qos_profiles_yaml([cv.offered_qos(topic)]),
                    "topic_type_hash": cv.TYPE_HASHES.get(type_name, ""),
                },
            )
            known = self._channels[topic] = (channel_id, type_name)
            self._counts[topic] = 0
        # sequence 0 and publish time = log time, as rosbag2 writes a message it recorded
        self._writer.add_message(known[0], log_time=log_time, data=data, publish_time=log_time, sequence=0)
        self._counts[topic] += 1
        lo, hi = self._time_range or (log_time, log_time)
        self._time_range = (min(lo, log_time), max(hi, log_time))
