"""Offline evaluation: a recording as model inputs, the model run over it, and its scores (ISO/TS 18571)."""

from ._acceptance import Acceptance, AcceptanceRule, accept
from ._inputs import (
    OUTPUT_COLUMNS,
    ReferenceChannel,
    parameter_set_names,
    recording_configs,
    recording_occupant,
    recording_overrides,
    reference_channels,
)
from ._ranking import SetStanding, identical_sets, standings
from ._replay import RecordingReplay, StreamingResampler, interpolate, replay_recording
from .metrics import ChannelMetrics, MetricsError, compare_channel, corridor_share, iso18571
from .rating import IsoRating

__all__ = [
    "OUTPUT_COLUMNS", "Acceptance", "AcceptanceRule", "SetStanding", "accept", "identical_sets", "standings",
    "ChannelMetrics", "IsoRating", "MetricsError", "RecordingReplay", "ReferenceChannel",
    "StreamingResampler", "compare_channel", "corridor_share", "interpolate", "iso18571", "parameter_set_names",
    "recording_configs", "recording_occupant", "recording_overrides", "reference_channels", "replay_recording",
]
