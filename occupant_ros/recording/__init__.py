"""Volunteer and prediction recordings: MCAP files with ROS 2 CDR messages (docs/recording-convention.md)."""

from occupant_ros.recording._limits import CHUNK_BYTES, DEFAULT_LIMITS, MESSAGE_BYTES, SizeExceeded, SizeLimits
from occupant_ros.recording._writer import RecordingWriter
from occupant_ros.recording.convention import DatasetMetadata, ErrSettings, Provenance, Subjects
from occupant_ros.recording.reader import (
    McapFile,
    Recording,
    TopicInfo,
    open_mcap,
    open_recording,
    read_reference_channels,
    read_vehicle_samples,
    verify_integrity,
)

__all__ = [
    "CHUNK_BYTES",
    "DEFAULT_LIMITS",
    "MESSAGE_BYTES",
    "DatasetMetadata",
    "ErrSettings",
    "McapFile",
    "Provenance",
    "Recording",
    "RecordingWriter",
    "SizeExceeded",
    "SizeLimits",
    "Subjects",
    "TopicInfo",
    "open_mcap",
    "open_recording",
    "read_reference_channels",
    "read_vehicle_samples",
    "verify_integrity",
]
