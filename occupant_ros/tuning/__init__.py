"""Tuning parameter sets by particle swarm optimisation [thesis §3.4]: search, swarm, objective, output file."""

from ._objective import CHANNELS, THESIS_WEIGHTS, ObjectiveValue, evaluate
from ._recordings import TuningRecording, load_recording
from ._result import TunedSet, TuningResult
from ._sets_file import merged_tree, read_base, render_parameter_sets, write_parameter_sets
from ._swarm import Swarm, SwarmSettings
from .search import (
    FAMILY_SIZE,
    TARGETS,
    Target,
    build_targets,
    corridor_fraction_traces,
    search_bounds,
    select_family,
    simulate_on_grid,
    tune,
)

__all__ = [
    "CHANNELS", "FAMILY_SIZE", "TARGETS", "THESIS_WEIGHTS", "ObjectiveValue",
    "Swarm", "SwarmSettings", "Target", "TunedSet", "TuningRecording",
    "TuningResult", "build_targets", "corridor_fraction_traces", "evaluate", "load_recording", "merged_tree",
    "read_base", "render_parameter_sets", "search_bounds", "select_family", "simulate_on_grid", "tune",
    "write_parameter_sets",
]
