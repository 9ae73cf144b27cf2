"""An acceptance rule for replayed sets, in the style of Euro NCAP's 2026 virtual-testing verification.

Each channel of each recording is rated by ISO/TS 18571 (occupant_ros.evaluation.rating) from
`lead_s` before the manoeuvre onset to the end of its reference, and passes at a rating of at
least `channel_pass`. A group is one set's channel (head_x, t1_y, ...) over every recording
that has it; it passes when at least `group_share` of those recordings pass. A set passes when
every one of its groups passes, and fails when none can be judged. A diverged lane fails its
channels; a channel whose rating is undefined because of its reference (no variation in the
window: the x of a lane change) is not judged, and a group of such channels only is left out.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._replay import RecordingReplay
from .metrics import MetricsError, iso18571

DIVERGED = "diverged"


@dataclass(frozen=True)
class AcceptanceRule:
    lead_s: float = 0.2  # the rating starts this long before the onset [s]
    channel_pass: float = 0.5  # a channel passes at an ISO/TS 18571 overall rating of at least this [-]
    group_share: float = 0.75  # a group passes when at least this share of its recordings pass [-]


@dataclass
class GroupVerdict:
    """One set's channel over the recordings that have it."""

    set: str
    channel: str
    ratings: list[tuple[str, float | None, str]] = field(default_factory=list)  # (recording, rating, why undefined)

    def judged(self) -> list[tuple[str, float | None, str]]:
        """The recordings that count: rated ones, and diverged ones (which fail)."""
        return [r for r in self.ratings if r[1] is not None or r[2] == DIVERGED]

    def passes(self, rule: AcceptanceRule) -> list[bool]:
        return [r is not None and r >= rule.channel_pass for _, r, _ in self.judged()]

    def share(self, rule: AcceptanceRule) -> float:
        ok = self.passes(rule)
        return sum(ok) / len(ok) if ok else 0.0

    def passed(self, rule: AcceptanceRule) -> bool:
        return bool(self.judged()) and self.share(rule) >= rule.group_share


@dataclass
class Acceptance:
    """The verdict per set and group."""

    rule: AcceptanceRule
    groups: list[GroupVerdict]

    def sets(self) -> list[str]:
        return list(dict.fromkeys(g.set for g in self.groups))

    def judged(self, name: str) -> list[GroupVerdict]:
        """The set's groups with at least one judged recording."""
        return [g for g in self.groups if g.set == name and g.judged()]

    def set_passed(self, name: str) -> bool:
        own = self.judged(name)
        return bool(own) and all(g.passed(self.rule) for g in own)

    @property
    def passed(self) -> bool:
        return bool(self.groups) and all(self.set_passed(s) for s in self.sets())

    def as_dict(self) -> dict[str, Any]:
        rule = self.rule
        return {
            "rule": {"window_start_before_onset_s": rule.lead_s, "channel_pass_rating": rule.channel_pass,
                     "group_pass_share": rule.group_share},
            "passed": self.passed,
            "sets": [{"set": s, "passed": self.set_passed(s)} for s in self.sets()],
            "groups": [{"set": g.set, "channel": g.channel, "judged": bool(g.judged()),
                        "passed": g.passed(rule), "share": g.share(rule),
                        "recordings": [{"recording": name, "rating": r, "judged": r is not None or why == DIVERGED,
                                        "passed": r is not None and r >= rule.channel_pass,
                                        **({"note": why} if why else {})} for name, r, why in g.ratings]}
                       for g in self.groups],
        }


def _rating(rec: RecordingReplay, lane: int, channel: Any, start: float) -> tuple[float | None, str]:
    """ISO/TS 18571 overall rating of one lane's channel from `start` to the end of its reference."""
    keep = (channel.t >= start) & np.isfinite(channel.mean)
    t = channel.t[keep]
    if rec.diverged.get(rec.parameter_sets[lane]):
        return None, DIVERGED
    model = rec.plot_values[lane, :, channel.column]
    predicted = np.interp(t, rec.plot_t, model) if t.size else t
    try:
        return iso18571(t, channel.mean[keep], predicted).overall, ""
    except MetricsError as exc:
        return None, str(exc)


def accept(results: list[RecordingReplay], rule: AcceptanceRule = AcceptanceRule(),
           workers: int | None = None) -> Acceptance:
    """Rate every set's channels over the rule's window and judge them by the rule.

    The model is taken from the replay's plot grid (1 ms or finer over the reference span, which holds
    every reference time of a 1 kHz or 100 Hz reference), interpolated linearly where it does not.
    The ratings run on `workers` threads (default: one per CPU; the rating kernels release the GIL).
    """
    jobs = [(rec, lane, ch, float(rec.metadata.onset_s) - rule.lead_s)
            for rec in results for ch in rec.channels for lane in range(len(rec.parameter_sets))]
    with ThreadPoolExecutor(max_workers=max(1, workers or os.cpu_count() or 1)) as pool:
        ratings = list(pool.map(lambda job: _rating(*job), jobs))
    groups: dict[tuple[str, str], GroupVerdict] = {}
    for (rec, lane, ch, _), (rating, why) in zip(jobs, ratings):
        name = rec.parameter_sets[lane]
        groups.setdefault((name, ch.name), GroupVerdict(name, ch.name)).ratings.append((rec.name, rating, why))
    return Acceptance(rule, list(groups.values()))


__all__ = ["Acceptance", "AcceptanceRule", "GroupVerdict", "accept"]
