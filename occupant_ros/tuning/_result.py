"""What a tuning run produced: the tuned sets and how they were obtained."""

from __future__ import annotations

from dataclasses import dataclass

from ._recordings import TuningRecording
from ._swarm import SwarmSettings


@dataclass
class TunedSet:
    name: str
    values: dict[str, float]
    target: str
    objective: float
    initial_best: float
    rmse: dict[str, float]  # channel -> time-trace RMSE [m or N], mean over recordings
    spectrum_rmse: dict[str, float]
    peak_head_x_m: float  # max |head x| of the tuned set on the first recording's grid


@dataclass
class TuningResult:
    model: str
    target: str
    seed: int
    settings: SwarmSettings
    bounds: dict[str, tuple[float, float]]
    recordings: list[TuningRecording]
    weights: dict[tuple[str, str], float]  # renormalised, as used
    dropped: dict[str, str]  # channel -> reason
    sets: list[TunedSet]
    candidates: int  # sets tuned before selection (volunteers), else len(sets)
    seconds: float
    history: list[list[float]]  # per target, best-so-far per iteration
