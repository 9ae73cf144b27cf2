"""The ranking of parameter sets across replayed recordings, and which sets are the same set.

Sets are ranked by their mean ISO/TS 18571 overall rating over every rated recording x
channel (then by mean corridor share); sets never rated come last. Two sets with the same
parameter values (the same set in two files, say) run the same model and score the same:
they share one rank, and the later ones say which set they equal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..config import parameter_set_values
from ._replay import RecordingReplay
from .rating import grade


@dataclass
class SetStanding:
    """One parameter set across all recordings: what the first page ranks."""

    label: str
    ratings: list[tuple[str, str, float]] = field(default_factory=list)  # (recording, channel, ISO overall)
    peak_errors_mm: list[float] = field(default_factory=list)  # |model - reference| peak, displacement channels
    timing_errors_ms: list[float] = field(default_factory=list)
    shares: list[float] = field(default_factory=list)
    diverged: list[str] = field(default_factory=list)
    rank: int = 0  # 1 = best; sets with the same values share one
    same_as: str | None = None  # the first-ranked set with the same parameter values

    @property
    def mean_iso(self) -> float:
        return float(np.mean([r for _, _, r in self.ratings])) if self.ratings else math.nan

    @property
    def worst(self) -> tuple[str, str, float] | None:
        return min(self.ratings, key=lambda r: r[2]) if self.ratings else None

    def count(self, *grades: str) -> int:
        return sum(1 for _, _, r in self.ratings if grade(r) in grades)


def identical_sets(results: list[RecordingReplay]) -> dict[str, str]:
    """label -> the first label (in command-line order) whose lane ran with the same parameter values,
    for every set that is not the first of its values."""
    first_of: dict[tuple[Any, ...], str] = {}
    same: dict[str, str] = {}
    for rec in results:
        for label, cfg in zip(rec.parameter_sets, rec.configs):
            key = (rec.model, tuple(sorted(parameter_set_values(rec.model, cfg.parameters).items())))
            owner = first_of.setdefault(key, label)
            if owner != label:
                same.setdefault(label, owner)
        if rec.configs:
            break  # the values of a set are the same in every recording
    return same


def _collect(st: SetStanding, rec: RecordingReplay) -> None:
    if rec.diverged.get(st.label):
        st.diverged.append(rec.name)
    for ch in rec.channels:
        m = rec.metrics.get((st.label, ch.name))
        if m is None:
            continue
        if m.iso is not None:
            st.ratings.append((rec.name, ch.name, m.iso.overall))
        if ch.unit == "m":
            st.peak_errors_mm.append(abs(m.peak_error) * 1000.0)
        if m.time_of_peak_error_s is not None:  # undefined where the reference has no peak
            st.timing_errors_ms.append(abs(m.time_of_peak_error_s) * 1000.0)
        if m.corridor_share is not None:
            st.shares.append(m.corridor_share)


def standings(results: list[RecordingReplay]) -> list[SetStanding]:
    """Every set of `results`, best first, each with its rank (shared by sets of the same values)."""
    labels = list(dict.fromkeys(label for rec in results for label in rec.parameter_sets))
    table = {label: SetStanding(label) for label in labels}
    for rec in results:
        for label in rec.parameter_sets:
            _collect(table[label], rec)
    same = identical_sets(results)

    def key(st: SetStanding) -> tuple[float, float, int, int]:
        owner = table[same.get(st.label, st.label)]  # an equal set sorts right after the one it equals
        iso = owner.mean_iso
        share = float(np.mean(owner.shares)) if owner.shares else 0.0
        return (-(iso if math.isfinite(iso) else -1.0), -share, labels.index(owner.label), labels.index(st.label))

    ranked = sorted(table.values(), key=key)
    for i, st in enumerate(ranked, 1):
        st.same_as = same.get(st.label)
        st.rank = table[st.same_as].rank if st.same_as is not None else i
    return ranked


__all__ = ["SetStanding", "identical_sets", "standings"]
