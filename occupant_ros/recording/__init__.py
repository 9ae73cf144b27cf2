"""Volunteer and prediction recordings: MCAP files with ROS 2 CDR messages (docs/recording-convention.md)."""

from occupant_ros.recording.convention import DatasetMetadata, ErrSettings, Provenance, Subjects
from occupant_ros.recording.reader import (
    VEHICLE_SAMPLE_FIELDS,
    Recording,
    open_recording,
    read_reference_channels,
    read_vehicle_samples,
)
from occupant_ros.recording.writer import RecordingWriter

__all__ = [
    "VEHICLE_SAMPLE_FIELDS",
    "DatasetMetadata",
    "ErrSettings",
    "Provenance",
    "Recording",
    "RecordingWriter",
    "Subjects",
    "open_recording",
    "read_reference_channels",
    "read_vehicle_samples",
]
