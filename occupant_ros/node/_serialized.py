"""Serialized (CDR) messages on the sample path: inputs read from bytes, outputs packed into bytes.

rclpy converts every message between its Python object and C on take and on
publish: for an Imu (three numpy covariance arrays) and seven small outputs a
sample, that conversion is most of what the node's Python does. The input
thread therefore takes serialized messages and reads the few fields the model
needs; every output is published from a buffer that rclpy's own
`serialize_message` made once, in which only the stamp and the values change.

Layouts (ROS 2 Jazzy, rmw_fastrtps_cpp: plain CDR, XCDR1). A serialized message
is a 4-byte encapsulation header (00 01 = little-endian CDR) and the payload;
alignment counts from the payload start. A header is stamp (int32 sec, uint32
nanosec), then frame_id (uint32 length with the terminating NUL, the bytes);
float64 fields after it are 8-aligned. Input messages in any other encoding
go through rclpy's `deserialize_message`. Output offsets are not computed
here: they are found in rclpy's serialization of a template whose slots hold
unique sentinel values, and a layout that depends on the values is refused.

rclpy's `serialize_message` leaves the CDR alignment padding as the heap had it
(fragments of strings and pointers of this process). Every output is made by
`serialize`, which zeroes every byte that holds no field (`zero_padding`, laid out
from the message type's rosidl description), so the bytes published are a
function of the message alone.
"""

from __future__ import annotations

import random
import struct
import sys
from collections.abc import Callable, Sequence
from typing import Any

from rclpy.serialization import deserialize_message, serialize_message
from rosidl_parser.definition import AbstractNestedType, AbstractSequence, AbstractString, BasicType, NamespacedType

ENCAPSULATION_CDR_LE = b"\x00\x01"
ENCAPSULATION_CDR_BE = b"\x00\x00"
PAYLOAD = 4  # bytes of encapsulation header before the payload

# sensor_msgs/Imu after the header: orientation (4 d), its covariance (9 d), angular_velocity (3 d),
# its covariance (9 d), linear_acceleration (3 d), its covariance (9 d); `conversion.read_imu` reads it
IMU_TAIL = 8 * (4 + 9 + 3 + 9 + 3 + 9)
IMU_ANGULAR = 8 * (4 + 9)
# geometry_msgs/AccelStamped after the header: accel.linear (3 d), accel.angular (3 d)
ACCEL_TAIL = 8 * 6


def deserialize(data: bytes, msg_type: Any) -> Any:
    """rclpy's own deserialization: the path for bytes `conversion`'s readers do not take."""
    return deserialize_message(bytes(data), msg_type)


# -- outputs ------------------------------------------------------------------------------------
# CDR size of each basic type [bytes]; it is also the alignment (XCDR1 aligns at most to 8)
_BASIC_SIZE = {"boolean": 1, "octet": 1, "char": 1, "int8": 1, "uint8": 1, "int16": 2, "uint16": 2,
               "int32": 4, "uint32": 4, "float": 4, "int64": 8, "uint64": 8, "double": 8}
Spans = list[list[int]]  # [start, end) byte ranges, counted from the payload start
# a member's layout: (attribute, None for one value | False an array | True a sequence, element),
# element: the size of a basic type, STRING_ELEMENT or MESSAGE_ELEMENT
Layout = tuple[tuple[str, bool | None, int], ...]
STRING_ELEMENT, MESSAGE_ELEMENT = 0, -1
_LAYOUTS: dict[type, Layout] = {}


def _element(t: Any) -> int:
    if isinstance(t, BasicType):
        size = _BASIC_SIZE.get(t.typename)
        if size is not None:
            return size
    elif isinstance(t, AbstractString):  # not a wstring: AbstractWString is a sibling class
        return STRING_ELEMENT
    elif isinstance(t, NamespacedType):
        return MESSAGE_ELEMENT
    raise ValueError(f"no CDR layout here for {getattr(t, 'typename', type(t).__name__)}")


def _layout(cls: type) -> Layout:
    """The members of a message class in serialization order, from its rosidl description (cached)."""
    layout = _LAYOUTS.get(cls)
    if layout is None:
        members = []
        for name, t in zip(cls.get_fields_and_field_types(), cls.SLOT_TYPES, strict=True):  # type: ignore[attr-defined]
            if isinstance(t, AbstractNestedType):
                members.append((name, isinstance(t, AbstractSequence), _element(t.value_type)))
            else:
                members.append((name, None, _element(t)))
        layout = _LAYOUTS[cls] = tuple(members)
    return layout


def _add(spans: Spans, a: int, b: int) -> None:
    if spans and spans[-1][1] == a:
        spans[-1][1] = b
    else:
        spans.append([a, b])


def _one(value: Any, element: int, o: int, spans: Spans) -> int:
    """One value from offset o: its data bytes into spans; returns the offset after it."""
    if element > 0:  # a basic type, aligned to its size
        o = (o + element - 1) & -element
        _add(spans, o, o + element)
        return o + element
    if element == STRING_ELEMENT:  # uint32 length with the NUL, the UTF-8 bytes, the NUL
        o = (o + 3) & -4
        end = o + 5 + len(value.encode("utf-8"))
        _add(spans, o, end)
        return end
    return _data_spans(value, o, spans)


def _data_spans(msg: Any, o: int, spans: Spans) -> int:
    for name, sequence, element in _layout(type(msg)):
        value = getattr(msg, name)
        if sequence is None:
            o = _one(value, element, o, spans)
            continue
        if sequence:  # uint32 count first
            o = (o + 3) & -4
            _add(spans, o, o + 4)
            o += 4
        if element > 0:  # basic values back to back, aligned once (not at all when there are none)
            n = len(value) * element
            if n:
                o = (o + element - 1) & -element
                _add(spans, o, o + n)
                o += n
        else:
            for v in value:
                o = _one(v, element, o, spans)
    return o


def zero_padding(data: bytes | bytearray, msg: Any) -> bytearray:
    """`data`, `msg` serialized as plain CDR, with every byte that holds no field of it zero.

    The message ends at its last field, padded with zeros to a multiple of 4 bytes (as DDS
    carries a payload): rclpy's serialization can run past it (8 more bytes of stale heap after
    empty double sequences, a JointState's velocity and effort), which deserializers ignore and
    rosbags refuses, or end short of that multiple, which the middleware then pads.
    """
    spans: Spans = []
    end = PAYLOAD + _data_spans(msg, 0, spans)
    if end > len(data):
        raise ValueError(f"{type(msg).__name__}: {len(data)} serialized bytes, the fields need {end}")
    out = bytearray((end + 3) & -4)
    out[:PAYLOAD] = data[:PAYLOAD]
    for a, b in spans:
        out[PAYLOAD + a:PAYLOAD + b] = data[PAYLOAD + a:PAYLOAD + b]
    return out


def serialize(msg: Any, check: bool = True) -> bytearray:
    """rclpy's serialization of `msg`, padding zeroed (`zero_padding`): the same bytes for the same message.

    check: the bytes must deserialize to the message rclpy's own bytes deserialize to (so no
    field byte was taken for padding; a message holding NaN never compares equal and is refused).
    The templates are checked once each; the 1 Hz diagnostics skip it (two deserializations,
    about 1 ms), their type's layout being the one the tests check against rosbags.
    """
    raw = serialize_message(msg)
    data = zero_padding(raw, msg)
    if check and deserialize_message(bytes(data), type(msg)) != deserialize_message(raw, type(msg)):
        raise ValueError(f"{type(msg).__name__}: zeroing the padding changed the message")
    return data


STAMP = "stamp"  # a builtin_interfaces/Time slot: (sec, nanosec)
XYZ = "xyz"  # three consecutive float64: a Vector3's or Point's x, y, z, or a double[] of three
Slot = tuple[str, Callable[[Sequence[Any]], None]]  # kind, setter writing the values into the template


def _sentinels(kind: str, rng: random.Random) -> tuple[Any, ...]:
    if kind == STAMP:
        return (rng.randrange(1 << 30, (1 << 31) - 1), rng.randrange(1 << 28, 999_999_999))
    # finite doubles of random mantissa and a mid-range exponent: no value a message would hold
    return tuple(struct.unpack("<d", struct.pack("<Q", (rng.getrandbits(52) | (0x3A5 << 52))))[0]
                 for _ in range(3))


class Template:
    """One output message serialized once by rclpy; `fill` writes stamps and values at their byte offsets.

    `slots`: (kind, setter) pairs: STAMP slots take (sec, nanosec), XYZ slots three
    floats. The offsets are where rclpy's serialization put unique sentinel values
    written by the setters; each must occur exactly once, and serializing the
    template with zeros must give a message of the same length.
    """

    def __init__(self, msg: Any, slots: Sequence[Slot], seed: int = 0) -> None:
        self.msg_type = type(msg)
        self.kinds = tuple(kind for kind, _ in slots)
        rng = random.Random(seed)
        for _attempt in range(8):
            values = [_sentinels(kind, rng) for kind in self.kinds]
            for (_, setter), v in zip(slots, values):
                setter(v)
            data = serialize(msg)
            offsets = [self._find(data, kind, v) for kind, v in zip(self.kinds, values)]
            if all(o is not None for o in offsets):
                break
        else:
            raise ValueError(f"{self.msg_type.__name__}: no unique byte offset for every slot")
        for (kind, setter) in slots:
            setter((0, 0) if kind == STAMP else (0.0, 0.0, 0.0))
        zeroed = serialize(msg)
        if len(zeroed) != len(data) or data[:2] not in (ENCAPSULATION_CDR_LE, ENCAPSULATION_CDR_BE):
            raise ValueError(f"{self.msg_type.__name__}: the layout depends on the values")
        order = "<" if data[:2] == ENCAPSULATION_CDR_LE else ">"
        self.byte_order = "little" if order == "<" else "big"
        self.buffer = zeroed
        self.offsets: tuple[int, ...] = tuple(o for o in offsets if o is not None)
        self._stamp = struct.Struct(order + "iI")
        self._xyz = struct.Struct(order + "3d")
        self.stamp_offsets = tuple(o for o, k in zip(self.offsets, self.kinds) if k == STAMP)
        self.xyz_offsets = tuple(o for o, k in zip(self.offsets, self.kinds) if k == XYZ)

    def _find(self, data: bytes, kind: str, values: Sequence[Any]) -> int | None:
        pattern = (struct.pack("<iI", *values) if kind == STAMP else struct.pack("<3d", *values))
        if data[:2] == ENCAPSULATION_CDR_BE:
            pattern = struct.pack(">iI", *values) if kind == STAMP else struct.pack(">3d", *values)
        at = data.find(pattern)
        return at if at >= 0 and data.find(pattern, at + 1) < 0 else None

    def set_stamps(self, sec: int, nanosec: int) -> None:
        """Every STAMP slot to (sec, nanosec)."""
        for o in self.stamp_offsets:
            self._stamp.pack_into(self.buffer, o, sec, nanosec)

    def set_xyz(self, index: int, x: float, y: float, z: float) -> None:
        """The index-th XYZ slot (in the order given) to x, y, z."""
        self._xyz.pack_into(self.buffer, self.xyz_offsets[index], x, y, z)

    def data(self) -> bytes:
        """The serialized message as it stands (a copy: rclpy's raw publish takes bytes)."""
        return bytes(self.buffer)


class StampedXYZ:
    """A message of one header stamp and three float64 slots, as bytes.

    The slots are a Vector3's, a Point's or a force's x, y, z, or a JointState's
    three positions: `set_values(v)` writes three values into the message object
    (used once, to find their offsets). `buffer` is the serialized message;
    the stamp (int32 sec, uint32 nanosec) is at `stamp_offset`, the three
    values at `xyz_offset`, in this machine's byte order (the compiled sample
    path writes them there).
    """

    def __init__(self, msg: Any, set_values: Callable[[Sequence[float]], None]) -> None:
        def set_stamp(v: Sequence[int]) -> None:
            msg.header.stamp.sec, msg.header.stamp.nanosec = v

        self.template = Template(msg, [(STAMP, set_stamp), (XYZ, set_values)])
        self.buffer = self.template.buffer
        (self.stamp_offset,), (self.xyz_offset,) = self.template.stamp_offsets, self.template.xyz_offsets
        if self.template.byte_order != sys.byteorder:
            raise ValueError(f"{type(msg).__name__}: serialized {self.template.byte_order}-endian, "
                             "not in this machine's byte order (the compiled sample path writes native values)")


def raw_publisher(publisher: Any) -> Callable[[bytes | bytearray], None]:
    """The publisher handle's `publish_raw`: publish serialized data, without rclpy's per-call checks.

    rclpy's `Publisher.publish` checks the type, enters the handle (so a
    concurrent destroy waits until the call returns) and hands `bytes` to
    `publish_raw`, which copies them into the middleware's serialized message
    before it returns. This is that last call alone; it also takes a `bytearray`
    (a template's buffer, with no copy of it first). The caller owns the
    lifetime: the publisher must not be destroyed while a call runs (the node
    publishes the sample path holding the lock under which it destroys those
    publishers, or with the input thread joined).
    """
    return publisher.handle.publish_raw
