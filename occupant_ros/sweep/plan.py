"""What a sweep runs: cases x parameter sets x variants, split into partitions.

Partition k holds the cases with sorted positions [k * size, (k + 1) * size):
partitions depend only on the case list and the partition size, and every
run inside one is independent of the others, so the results do not depend on
how many workers run them or in which order they finish.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from .. import __version__
from ..config import BELTS, DRIVES, MODELS, OCCUPANTS, load_model_config, load_parameter_sets
from ..errors import ConfigError
from ..model import N_SAMPLE, N_SUMMARY, SUMMARY_FIELDS, ModelConfig, Sample, Stepper
from ..paths import config_dir
from .cases import Case, CaseBatch, CaseSource

CHOICES = {"occupant": OCCUPANTS, "belt": BELTS, "drive": DRIVES}


@dataclass(frozen=True, order=True)
class Variant:
    """One configuration a case runs with."""

    parameter_set: str
    occupant: str
    belt: str
    drive: str

    @property
    def label(self) -> str:
        return f"{self.occupant}/{self.belt}/{self.drive}"


@dataclass(frozen=True)
class RunSettings:
    """Everything but the cases: model, the variant lists, overrides. Small and picklable."""

    model: str
    parameter_sets: tuple[str, ...]
    occupants: tuple[str, ...]
    belts: tuple[str, ...]
    drives: tuple[str, ...]
    overrides: tuple[tuple[str, Any], ...] = ()

    def variants(self, fixed: Mapping[str, str]) -> list[Variant]:
        """The distinct variants of a case whose per-case values `fixed` replace the lists."""
        lists = dict(parameter_set=self.parameter_sets, occupant=self.occupants, belt=self.belts, drive=self.drives)
        for k, v in fixed.items():
            lists[k] = (v,)
        return sorted({Variant(s, o, b, d) for s in lists["parameter_set"] for o in lists["occupant"]
                       for b in lists["belt"] for d in lists["drive"]})

    def problem(self, v: Variant) -> str | None:
        """Why a variant (from a case's own values) cannot run, or None."""
        sets = _set_names(self.model)
        if v.parameter_set not in sets:
            return f"unknown parameter set {v.parameter_set!r} for the {self.model} pendulum ({', '.join(sets)})"
        for name in ("occupant", "belt", "drive"):
            value = getattr(v, name)
            if value not in CHOICES[name]:
                return f"unknown {name} {value!r} ({', '.join(CHOICES[name])})"
        return None

    def config(self, v: Variant) -> ModelConfig:
        return _config(self.model, v.parameter_set, v.occupant, v.belt, v.drive, self.overrides)


@lru_cache(maxsize=8)
def _set_names(model: str) -> tuple[str, ...]:
    return tuple(load_parameter_sets()[model])


@lru_cache(maxsize=256)
def _config(model: str, parameter_set: str, occupant: str, belt: str, drive: str,
            overrides: tuple[tuple[str, Any], ...]) -> ModelConfig:
    return load_model_config(model=model, parameter_set=parameter_set, occupant=occupant, belt=belt, drive=drive,
                             overrides=dict(overrides))


def make_settings(model: str, parameter_sets: Sequence[str] | None, family: bool, occupants: Sequence[str],
                  belts: Sequence[str], drives: Sequence[str], overrides: Mapping[str, Any]) -> RunSettings:
    """Validated settings (ConfigError before any work)."""
    if model not in MODELS:
        raise ConfigError(f"model: {model!r} is not one of {', '.join(MODELS)}")
    names = _set_names(model)
    if family:
        sets = names
    else:
        from ..config import DEFAULT_PARAMETER_SET

        sets = tuple(dict.fromkeys(parameter_sets or [DEFAULT_PARAMETER_SET[model]]))
    for s in sets:
        if s not in names:
            raise ConfigError(f"parameter set {s!r} is not a {model}-pendulum set ({', '.join(names)})")
    over = tuple(sorted((k, _hashable(v)) for k, v in overrides.items()))
    settings = RunSettings(model, tuple(sets), tuple(dict.fromkeys(occupants)), tuple(dict.fromkeys(belts)),
                           tuple(dict.fromkeys(drives)), over)
    for v in settings.variants({}):
        Stepper(settings.config(v))  # overrides and equilibrium checked now, not in a worker
    return settings


def _hashable(v: Any) -> Any:
    return tuple(_hashable(x) for x in v) if isinstance(v, list) else v


def code_fingerprint() -> str:
    """The model code and configuration files a result depends on."""
    h = hashlib.sha256(__version__.encode())
    model_dir = Path(__file__).resolve().parents[1] / "model"
    for path in sorted(model_dir.glob("*.py")) + sorted(config_dir().glob("*.yaml")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


@dataclass(frozen=True)
class Partition:
    """A picklable unit of work: its index, cases, and the settings."""

    index: int
    start: int  # position of the first case in the sorted source
    batch: CaseBatch
    settings: RunSettings
    meta_columns: tuple[tuple[str, str], ...]


class Plan:
    """A sweep: source x settings, partitioned."""

    def __init__(self, source: CaseSource, settings: RunSettings, partition_size: int = 500) -> None:
        if partition_size < 1:
            raise ConfigError("--partition-size must be at least 1")
        self.source = source
        self.settings = settings
        self.partition_size = partition_size
        self.n_cases = len(source)
        self.n_partitions = math.ceil(self.n_cases / partition_size)

    def partition(self, k: int) -> Partition:
        start = k * self.partition_size
        stop = min(start + self.partition_size, self.n_cases)
        return Partition(k, start, self.source.batch(start, stop), self.settings,
                         tuple(sorted(self.source.meta_columns.items())))

    def partition_cases(self, k: int) -> int:
        return min(self.partition_size, self.n_cases - k * self.partition_size)

    def fingerprint(self) -> str:
        h = hashlib.sha256()
        for part in (self.source.fingerprint(), repr(self.settings), self.partition_size, code_fingerprint()):
            h.update(repr(part).encode())
        return h.hexdigest()[:20]

    def describe(self) -> dict[str, Any]:
        s = self.settings
        return dict(cases=self.source.description, n_cases=self.n_cases, partition_size=self.partition_size,
                    n_partitions=self.n_partitions, model=s.model, parameter_sets=list(s.parameter_sets),
                    occupants=list(s.occupants), belts=list(s.belts), drives=list(s.drives),
                    overrides=[list(o) for o in s.overrides], fingerprint=self.fingerprint())


# --- running one partition --------------------------------------------------------
KEY_COLUMNS = ("case_id", "parameter_set", "variant")


def run_partition(part: Partition, parallel: bool = False, cases: list[Case] | None = None):
    """Results of one partition as a pyarrow Table, rows sorted by case, then variant.

    cases: the partition's cases if already loaded (part.batch.load()); the list is
    emptied once their samples are copied for the kernel, to free memory early.
    """
    from .results import results_table

    cases = part.batch.load() if cases is None else cases
    settings = part.settings
    rows: list[Row] = []
    lanes: dict[Variant, int] = {}
    for pos, case in enumerate(cases):
        n = 0 if case.samples is None else len(case.samples)
        for v in settings.variants(case.fixed):
            err = case.error or settings.problem(v)
            if err is None and v not in lanes:
                lanes[v] = len(lanes)
            rows.append(Row(pos, case.case_id, case.crash_time, case.meta, n, v, err))
    summaries = np.full((len(rows), N_SUMMARY), math.nan)
    if lanes:
        stepper = _stepper(settings, tuple(sorted(lanes, key=lanes.get)))
        gap = stepper.max_sample_gap
        # one copy of each used case's samples; runs are (start, stop) bounds into it
        used = sorted({r.pos for r in rows if r.error is None})
        where: dict[int, tuple[int, int]] = {}
        gap_error: dict[int, str] = {}
        total = 0
        for pos in used:
            s = cases[pos].samples
            dt = np.diff(s[:, Sample.T])
            if np.any(dt > gap):
                k = int(np.argmax(dt > gap)) + 1
                gap_error[pos] = f"sample {k}: gap of {float(dt[k - 1]):.6g} s exceeds numerics.max_sample_gap " \
                                 f"({gap:g} s)"
                continue
            where[pos] = (total, total + len(s))
            total += len(s)
        flat = np.empty((total, N_SAMPLE))
        for pos, (a, b) in where.items():
            flat[a:b] = cases[pos].samples
        cases.clear()  # the flat copy is all the kernel needs: free the cases now, also for the caller
        rows = [r if r.error is not None or r.pos not in gap_error else r._replace(error=gap_error[r.pos])
                for r in rows]
        good = [i for i, r in enumerate(rows) if r.error is None]
        if good:
            bounds = np.array([where[rows[i].pos] for i in good], dtype=np.int64)
            lane = np.array([lanes[rows[i].variant] for i in good], dtype=np.int64)
            crash = np.array([rows[i].crash_time for i in good])
            summaries[good] = stepper.summarize(flat, bounds, lane, crash, parallel=parallel)
    return results_table(part, rows, summaries)


class Row(NamedTuple):
    """One result row before its summary: case position in the partition, case values, variant, error."""

    pos: int
    case_id: str
    crash_time: float
    meta: Mapping[str, Any]
    n_samples: int
    variant: Variant
    error: str | None


@lru_cache(maxsize=4)
def _stepper(settings: RunSettings, variants: tuple[Variant, ...]) -> Stepper:
    # a worker reuses its stepper across partitions with the same variants
    return Stepper([settings.config(v) for v in variants])


SUMMARY_COLUMNS = SUMMARY_FIELDS
