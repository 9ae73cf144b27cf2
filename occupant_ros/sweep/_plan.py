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
from ..errors import QUOTE_LIMIT, ConfigError, one_line, quote, quote_names
from ..model import N_SAMPLE, N_SUMMARY, SUMMARY_FIELDS, ModelConfig, Sample, Stepper, validity
from ..paths import config_dir
from ._cases import FIXED_FIELDS, CaseBatch, CaseBlock, CaseSource

CHOICES = {"occupant": OCCUPANTS, "belt": BELTS, "drive": DRIVES}


@dataclass(frozen=True, order=True)
class Variant:
    """One configuration a case runs with."""

    parameter_set: str
    occupant: str
    belt: str
    drive: str
    # model.yaml (key, value) overrides of this case's own occupant (a design's occupant factors)
    body: tuple[tuple[str, float], ...] = ()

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
    parameter_sets_file: str | None = None  # None: the bundled config/parameter_sets.yaml
    parameter_sets_sha256: str | None = None  # of that file's bytes (a changed file is another sweep)

    def variants(self, fixed: Mapping[str, str], body: tuple[tuple[str, float], ...] = ()) -> list[Variant]:
        """The distinct variants of a case whose per-case values `fixed` replace the lists; body:
        the case's own model.yaml overrides (its occupant), on top of the sweep's."""
        lists = dict(parameter_set=self.parameter_sets, occupant=self.occupants, belt=self.belts, drive=self.drives)
        for k, v in fixed.items():
            lists[k] = (v,)
        return sorted({Variant(s, o, b, d, body) for s in lists["parameter_set"] for o in lists["occupant"]
                       for b in lists["belt"] for d in lists["drive"]})

    def first_variant(self, body: tuple[tuple[str, float], ...] = ()) -> Variant:
        """The variant of each list's first value, with a case's own occupant overrides `body`."""
        return Variant(self.parameter_sets[0], self.occupants[0], self.belts[0], self.drives[0], body)

    def problem(self, v: Variant) -> str | None:
        """Why a variant (from a case's own values) cannot run, or None."""
        sets = _set_names(self.model, self.parameter_sets_file)
        if v.parameter_set not in sets:
            return f"unknown parameter set {quote(v.parameter_set)} for the {self.model} pendulum ({quote_names(sets)})"
        for name in ("occupant", "belt", "drive"):
            value = getattr(v, name)
            if value not in CHOICES[name]:
                return f"unknown {name} {quote(value)} ({', '.join(CHOICES[name])})"
        if v.body:
            try:
                self.config(v)
            except ConfigError as exc:
                return one_line(exc, QUOTE_LIMIT)
        return None

    def config(self, v: Variant) -> ModelConfig:
        """The variant's configuration: load_model_config with the sweep's overrides, then the case's own."""
        overrides = self.overrides if not v.body else tuple(sorted({**dict(self.overrides), **dict(v.body)}.items()))
        return _config(self.model, v.parameter_set, v.occupant, v.belt, v.drive, overrides, self.parameter_sets_file)


@lru_cache(maxsize=8)
def _set_names(model: str, parameter_sets_file: str | None = None) -> tuple[str, ...]:
    return tuple(load_parameter_sets(None if parameter_sets_file is None else Path(parameter_sets_file)).get(model, {}))


@lru_cache(maxsize=4096)  # a partition of drawn occupants: one configuration per case and variant
def _config(model: str, parameter_set: str, occupant: str, belt: str, drive: str,
            overrides: tuple[tuple[str, Any], ...], parameter_sets_file: str | None = None) -> ModelConfig:
    model_yaml, bundled_sets = _bundled_files()
    return load_model_config(model=model, parameter_set=parameter_set, occupant=occupant, belt=belt, drive=drive,
                             overrides=dict(overrides), model_yaml=model_yaml,
                             parameter_sets_yaml=bundled_sets if parameter_sets_file is None else Path(parameter_sets_file))


@lru_cache(maxsize=1)
def _bundled_files() -> tuple[Path, Path]:
    """config/model.yaml and config/parameter_sets.yaml, looked up once per process (the lookup
    costs more than a drawn occupant's configuration)."""
    return config_dir() / "model.yaml", config_dir() / "parameter_sets.yaml"


def make_settings(model: str, parameter_sets: Sequence[str] | None, family: bool, occupants: Sequence[str],
                  belts: Sequence[str], drives: Sequence[str], overrides: Mapping[str, Any],
                  parameter_sets_file: Path | None = None) -> RunSettings:
    """Validated settings (ConfigError before any work). parameter_sets_file: a parameter-set
    file (as `occupant tune` writes) instead of the bundled one; its sets' names are the choices."""
    from ..config import default_set_name

    if model not in MODELS:
        raise ConfigError(f"model: {quote(model)} is not one of {', '.join(MODELS)}")
    file, digest = None, None
    if parameter_sets_file is not None:
        path = Path(parameter_sets_file)
        try:
            digest = hashlib.sha256(path.read_bytes()).hexdigest()
        except OSError as exc:
            raise ConfigError(f"{path}: cannot read ({exc.strerror or exc})") from None
        file = str(path.resolve())
    names = _set_names(model, file)
    if not names:
        raise ConfigError(f"{parameter_sets_file}: no {model}-pendulum parameter set")
    where = "" if file is None else f" of {parameter_sets_file}"
    if family:
        sets = names
    else:
        sets = tuple(dict.fromkeys(parameter_sets or [default_set_name(model, list(names))]))
    for s in sets:
        if s not in names:
            raise ConfigError(f"parameter set {quote(s)} is not a {model}-pendulum set{where} ({quote_names(names)})")
    over = tuple(sorted((k, _hashable(v)) for k, v in overrides.items()))
    settings = RunSettings(model, tuple(sets), tuple(dict.fromkeys(occupants)), tuple(dict.fromkeys(belts)),
                           tuple(dict.fromkeys(drives)), over, file, digest)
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


# The most one partition's samples may take (bytes; 6 float64 columns per sample). A second
# partition loads while one runs, so a sweep's samples take at most twice this.
MAX_PARTITION_SAMPLE_BYTES = 2**30


class Plan:
    """A sweep: source x settings, partitioned."""

    def __init__(self, source: CaseSource, settings: RunSettings, partition_size: int = 500,
                 command: Sequence[str] | None = None) -> None:
        if partition_size < 1:
            raise ConfigError("--partition-size must be at least 1")
        self.command = None if command is None else list(command)  # recorded in the manifest
        self.source = source
        self.settings = settings
        self.partition_size = partition_size
        self.n_cases = len(source)
        self.n_partitions = math.ceil(self.n_cases / partition_size)
        per_case = getattr(source, "samples_per_case", None)  # known before loading for a design
        if per_case is not None:
            need = min(partition_size, self.n_cases) * per_case * N_SAMPLE * 8
            if need > MAX_PARTITION_SAMPLE_BYTES:
                raise ConfigError(
                    f"a partition of {min(partition_size, self.n_cases)} cases x {per_case} samples needs "
                    f"{need / 2**30:.3g} GiB of samples, more than {MAX_PARTITION_SAMPLE_BYTES // 2**30} GiB: "
                    "lower --partition-size or the design's length x rate")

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
        """The manifest (sweep.json, results.parquet's metadata): what was run, with which code, units."""
        from ._results import units

        s = self.settings
        meta = tuple(sorted(self.source.meta_columns.items()))
        return dict(cases=self.source.description, n_cases=self.n_cases, partition_size=self.partition_size,
                    n_partitions=self.n_partitions, model=s.model, parameter_sets=list(s.parameter_sets),
                    occupants=list(s.occupants), belts=list(s.belts), drives=list(s.drives),
                    overrides=[list(o) for o in s.overrides], parameter_sets_file=s.parameter_sets_file,
                    parameter_sets_sha256=s.parameter_sets_sha256, version=__version__, command=self.command,
                    **getattr(self.source, "provenance", {}),
                    units=units(meta, getattr(self.source, "meta_units", {})), fingerprint=self.fingerprint())


# --- running one partition --------------------------------------------------------
KEY_COLUMNS = ("case_id", "parameter_set", "variant")


class Rows(NamedTuple):
    """A partition's result rows before their summaries, in columns (R,): the case's position
    in the block, its variant and the row's error (None: it runs); block: the cases."""

    block: CaseBlock
    pos: np.ndarray
    variant: list[Variant]
    error: list[str | None]

    @property
    def n_samples(self) -> np.ndarray:
        b = self.block.bounds[self.pos]
        return b[:, 1] - b[:, 0]


def run_partition(part: Partition, parallel: bool = False, block: CaseBlock | None = None):
    """Results of one partition as a pyarrow Table, rows sorted by case, then variant.

    block: the partition's cases if already loaded (part.batch.load_block()); its
    samples go back to the pool (CaseBlock.release) once the kernel is done with them.
    """
    from ._results import results_table

    return results_table(part, *compute_partition(part, parallel, block))


def compute_partition(part: Partition, parallel: bool = False, block: CaseBlock | None = None) \
        -> tuple[Rows, np.ndarray]:
    """run_partition up to its table: the rows and their summaries (R, N_SUMMARY)."""
    block = part.batch.load_block() if block is None else block
    try:
        rows = _rows(part.settings, block)
        return rows, _summaries(part.settings, rows, parallel)
    finally:
        block.release()


def _rows(settings: RunSettings, block: CaseBlock) -> Rows:
    """Every case x variant of the block, with the errors known before running."""
    names = [k for k in FIXED_FIELDS if k in block.fixed]
    columns = [block.fixed[k] for k in names]
    bodies = block.overrides
    per_fixed: dict[tuple, list[tuple[Variant, str | None]]] = {}  # the cases' own values -> variants
    pos: list[int] = []
    variants: list[Variant] = []
    errors: list[str | None] = []
    for i, case_error in enumerate(block.errors):
        body = bodies[i] if bodies is not None else ()
        key = (tuple(c[i] for c in columns), body)
        todo = per_fixed.get(key)
        if todo is None:
            fixed = {k: v for k, v in zip(names, key[0]) if v is not None}
            todo = per_fixed[key] = [(v, settings.problem(v)) for v in settings.variants(fixed, body)]
        for v, problem in todo:
            pos.append(i)
            variants.append(v)
            errors.append(case_error or problem)
    return Rows(block, np.array(pos, dtype=np.int64), variants, errors)


def _summaries(settings: RunSettings, rows: Rows, parallel: bool) -> np.ndarray:
    """(R, N_SUMMARY): the kernel's summaries of the rows that run, NaN for the others.

    A case whose samples have a gap over numerics.max_sample_gap gets that as
    the error of its rows that would run."""
    summaries = np.full((len(rows.pos), N_SUMMARY), math.nan)
    lanes: dict[Variant, int] = {}
    for v, e in zip(rows.variant, rows.error):
        if e is None and v not in lanes:
            lanes[v] = len(lanes)
    if not lanes:
        return summaries
    stepper = _stepper(settings, tuple(sorted(lanes, key=lanes.get)))
    block = rows.block
    runs = np.flatnonzero(np.array([e is None for e in rows.error], dtype=bool))
    for i, message in _gaps(block, np.unique(rows.pos[runs]), stepper.max_sample_gap).items():
        for r in np.flatnonzero(rows.pos == i):
            if rows.error[r] is None:
                rows.error[r] = message
    runs = np.array([r for r in runs if rows.error[r] is None], dtype=np.int64)
    if len(runs):
        case = rows.pos[runs]
        lane = np.array([lanes[rows.variant[r]] for r in runs], dtype=np.int64)
        summaries[runs] = stepper.summarize(block.samples, block.bounds[case], lane, block.crash_time[case],
                                            parallel=parallel)
    return summaries


def _gaps(block: CaseBlock, cases: np.ndarray, gap: float) -> dict[int, str]:
    """The cases (of `cases`, valid without a gap bound) that model.validity refuses with the bound
    `gap`: their error messages."""
    if not len(cases) or (block.max_step is not None and block.max_step <= gap):
        return {}
    out: dict[int, str] = {}
    s = block.samples
    for i in cases.tolist():
        a, b = (int(x) for x in block.bounds[i])
        row, code = validity.first_refusal(s, a, b, False, 0.0, gap)
        if code:
            message = validity.refusal_message(code, s[row], float(s[row - 1, Sample.T]), gap)
            out[i] = f"sample {row - a}: {message}"
    return out


@lru_cache(maxsize=4)
def _stepper(settings: RunSettings, variants: tuple[Variant, ...]) -> Stepper:
    # a worker reuses its stepper across partitions with the same variants
    return Stepper([settings.config(v) for v in variants])


SUMMARY_COLUMNS = SUMMARY_FIELDS
