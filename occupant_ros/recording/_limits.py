"""Size caps on what an MCAP file makes the reader hold: a decompressed chunk and one message.

A few kilobytes of zstd can claim gigabytes. Before the mcap reader decompresses anything,
`check_sizes` walks the file's records and streams each chunk through a decompressor that
keeps one block at a time, counting what it yields, and refuses the file when a chunk
decompresses (or says it does) to more than `SizeLimits.chunk_bytes` or a message holds
more than `SizeLimits.message_bytes` (docs/security.md).
"""

from __future__ import annotations

import io
import struct
from collections.abc import Iterable
from dataclasses import dataclass
from typing import IO

import lz4.frame
import zstandard
from mcap.opcode import Opcode

from ..errors import RecordingError

CHUNK_BYTES = 256 << 20  # B, one decompressed chunk (writers make 1-4 MiB; 64x rosbag2's 4 MiB default)
MESSAGE_BYTES = 64 << 20  # B, one message payload (a raw 4K RGB image is 25 MB)

_HEAD = struct.Struct("<BQ")  # record opcode and length
_CHUNK_FIXED = struct.Struct("<QQQII")  # start time, end time, uncompressed size, crc, compression length
_MESSAGE_FIXED = 2 + 4 + 8 + 8  # channel id, sequence, log time, publish time
_BLOCK = 1 << 20


@dataclass(frozen=True)
class SizeLimits:
    """Largest decompressed chunk and message payload a file may hold [B]."""

    chunk_bytes: int = CHUNK_BYTES
    message_bytes: int = MESSAGE_BYTES


DEFAULT_LIMITS = SizeLimits()


class SizeExceeded(RecordingError):
    """A chunk or message of the file is larger than its SizeLimits allow."""


def _read(src: IO[bytes], n: int) -> bytes:
    parts, left = [], n
    while left > 0:
        block = src.read(min(left, _BLOCK))
        if not block:
            break
        parts.append(block)
        left -= len(block)
    return b"".join(parts)


def _skip(src: IO[bytes], n: int, total: int, cap: int, where: str) -> int:
    """Read and drop n bytes (fewer at the end of src); the running total, refused past cap."""
    while n > 0:
        block = src.read(min(n, _BLOCK))
        if not block:
            break
        n -= len(block)
        total += len(block)
        if total > cap:
            raise SizeExceeded(f"{where} decompresses to more than {cap} bytes (the chunk size limit)")
    return total


def _check_message(length: int, limits: SizeLimits, where: str) -> None:
    if length - _MESSAGE_FIXED > limits.message_bytes:
        raise SizeExceeded(f"{where} holds a message of {length - _MESSAGE_FIXED} bytes, "
                           f"more than {limits.message_bytes} (the message size limit)")


def _decompressed(compression: str, data: bytes, cap: int, where: str) -> IO[bytes] | None:
    """A stream of the chunk's records as the mcap reader would decompress them (None: it cannot)."""
    if compression == "zstd":
        size = zstandard.frame_content_size(data)  # what the reader would allocate at once
        if size > cap:
            raise SizeExceeded(f"{where} says it decompresses to {size} bytes, more than {cap} (the chunk size limit)")
        return zstandard.ZstdDecompressor().stream_reader(io.BytesIO(data), read_across_frames=False)
    if compression == "lz4":
        size = lz4.frame.get_frame_info(data).get("content_size", 0)
        if size > cap:
            raise SizeExceeded(f"{where} says it decompresses to {size} bytes, more than {cap} (the chunk size limit)")
        return lz4.frame.LZ4FrameFile(io.BytesIO(data))
    if compression == "":
        return io.BytesIO(data)
    return None


def _check_chunk(stream: IO[bytes], length: int, limits: SizeLimits, where: str) -> None:
    """The chunk record whose body starts at the stream's position, `length` bytes long."""
    cap = limits.chunk_bytes
    fixed = stream.read(_CHUNK_FIXED.size)
    if len(fixed) < _CHUNK_FIXED.size:
        return  # truncated: the reader reports it
    _, _, declared, _, name_length = _CHUNK_FIXED.unpack(fixed)
    if declared > cap:
        raise SizeExceeded(f"{where} says it decompresses to {declared} bytes, more than {cap} (the chunk size limit)")
    if name_length > length:
        return
    compression = stream.read(name_length).decode("utf-8", "replace")
    raw = stream.read(8)
    if len(raw) < 8:
        return
    (records_length,) = struct.unpack("<Q", raw)
    if records_length > cap:
        raise SizeExceeded(f"{where} holds {records_length} compressed bytes, more than {cap} (the chunk size limit)")
    src = _decompressed(compression, stream.read(records_length), cap, where)
    if src is None:
        return
    with src:
        total = 0
        while True:
            head = _read(src, _HEAD.size)
            total += len(head)
            if len(head) < _HEAD.size or total > cap:
                break
            opcode, record_length = _HEAD.unpack(head)
            if opcode == Opcode.MESSAGE:
                _check_message(record_length, limits, where)
            total = _skip(src, record_length, total, cap, where)
        if total > cap:
            raise SizeExceeded(f"{where} decompresses to more than {cap} bytes (the chunk size limit)")


def check_sizes(stream: IO[bytes], data_end: int, chunk_offsets: Iterable[int], limits: SizeLimits) -> None:
    """SizeExceeded unless every chunk and message of the file fits `limits`.

    Walks the data section's records from the magic up to `data_end` (top-level messages
    and chunks), then the chunks the summary's index points to (`chunk_offsets`) that the
    walk did not meet. Malformed records are left to the mcap reader to report.
    """
    seen = set()
    pos = 8  # after the magic
    while pos < data_end:
        stream.seek(pos)
        head = stream.read(_HEAD.size)
        if len(head) < _HEAD.size:
            break
        opcode, length = _HEAD.unpack(head)
        if opcode == Opcode.MESSAGE:
            _check_message(length, limits, f"the message record at byte {pos}")
        elif opcode == Opcode.CHUNK:
            seen.add(pos)
            _check_chunk(stream, length, limits, f"the chunk at byte {pos}")
        pos += _HEAD.size + length
    for offset in chunk_offsets:
        if offset in seen:
            continue
        stream.seek(offset)
        head = stream.read(_HEAD.size)
        if len(head) == _HEAD.size and head[0] == Opcode.CHUNK:
            _check_chunk(stream, _HEAD.unpack(head)[1], limits, f"the chunk at byte {offset}")


__all__ = ["CHUNK_BYTES", "DEFAULT_LIMITS", "MESSAGE_BYTES", "SizeExceeded", "SizeLimits", "check_sizes"]
