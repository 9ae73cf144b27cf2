"""A design of experiments over the built-in manoeuvres, read from YAML.

```yaml
seed: 7              # random draws (required with `random`)
length: 4.0          # manoeuvre length [s] (default 4.0)
rate: 1000           # sample rate [Hz] (default 1000)
fixed:               # one value for every case
  manoeuvre: combined
grid:                # every combination of these lists
  severity_g: [0.4, 0.7, 1.0]
  occupant: [driver, passenger]
random:              # `draws` cases per grid point
  draws: 100
  onset: {uniform: [0.5, 1.5]}
  parameter_set: {choice: [DA, DD, DG]}
```

Case i is grid point i // draws with draw i % draws; draw d has the same values
at every grid point (common random numbers: grid points compare on the same
draws). The seed scheme: draws come in blocks of B = min(draws, 1024); block b
(draws b * B to b * B + B - 1) is drawn from ``numpy.random.default_rng([seed, b])``,
one random factor after another in name order, B values each
(``uniform(low, high, B)``, or ``integers(len(choices), size=B)`` for the index of a
choice); draw d is position d % B of block d // B. So a case depends only on the
design and its index, never on how the cases are split. The manoeuvres are
``model.manoeuvres.fill`` of the factor values.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError, quote
from ..loading import read_yaml
from ..model.manoeuvres import GENERATORS, KINDS, time_axis
from ..model.manoeuvres import fill as fill_manoeuvres
from . import _occupants as occupants
from ._cases import BUFFERS, FIXED_FIELDS, Case, CaseBlock
from ._factors import FACTORS, number, value

TOP_KEYS = ("seed", "length", "rate", "fixed", "grid", "random")
MAX_CASES = 10**9
DRAW_BLOCK = 1024  # draws per seeded generator (fewer when the design has fewer draws)


@dataclass(frozen=True)
class Design:
    """A validated design: fixed values, grid lists, random draws."""

    fixed: Mapping[str, Any]
    grid: tuple[tuple[str, tuple[Any, ...]], ...]
    random: tuple[tuple[str, str, tuple[Any, ...]], ...]  # (factor, "uniform" | "choice", args)
    draws: int
    seed: int
    length: float
    rate: float
    text: str  # canonical JSON of the above, for fingerprints

    @cached_property
    def names(self) -> frozenset[str]:
        """The factors the design gives (fixed, grid or random)."""
        return frozenset({*self.fixed, *(n for n, _ in self.grid), *(n for n, _, _ in self.random)})

    def values(self, name: str) -> list[Any]:
        """Every value factor `name` is given (fixed, grid options, random bounds or choices)."""
        values = [self.fixed[name]] if name in self.fixed else []
        values += [v for n, opts in self.grid if n == name for v in opts]
        values += [v for n, _, args in self.random if n == name for v in args]
        return values

    @property
    def n_grid(self) -> int:
        return math.prod(len(v) for _, v in self.grid)

    def __len__(self) -> int:
        return self.n_grid * self.draws

    def factors(self, index: int) -> dict[str, Any]:
        """Every factor value of case `index` (0 <= index < len(self))."""
        return {name: (float(col[0]) if FACTORS[name][1] == "float" else col[0])
                for name, col in self.columns(index, index + 1).items()}

    def case(self, index: int, width: int) -> Case:
        """Case `index` on its own (its samples a copy, not a pooled array)."""
        block = self.block(index, index + 1, width)
        try:
            return cases_of(block)[0]
        finally:
            block.release()

    def columns(self, start: int, stop: int) -> dict[str, np.ndarray]:
        """The factor values of cases [start, stop) as columns: float64 for numeric factors, object
        arrays of names for the others."""
        n = max(stop - start, 0)
        g, d = np.divmod(np.arange(start, start + n, dtype=np.int64), self.draws)

        def column(name: str, values: Sequence[Any]) -> np.ndarray:
            return np.array(values, dtype=float if FACTORS[name][1] == "float" else object)

        cols = {name: np.repeat(column(name, [v]), n) for name, v in self.fixed.items()}
        for name, options in reversed(self.grid):  # the last grid factor varies fastest
            g, k = np.divmod(g, len(options))
            cols[name] = column(name, options)[k]
        for name, values in self._draws(d).items():
            cols[name] = values
        occupants.derive(cols)
        return cols

    def _draws(self, d: np.ndarray) -> dict[str, np.ndarray]:
        """The random factors' values of draws d (N,) (the seed scheme of the module's text)."""
        if not self.random:
            return {}
        size = min(self.draws, DRAW_BLOCK)
        blocks, inverse = np.unique(d // size, return_inverse=True)
        drawn: dict[str, np.ndarray] = {}
        shapes = {"uniform": ((size,), float), "choice": ((size,), np.int64), "population": ((size, 2), float)}
        for name, kind, _ in self.random:
            shape, dtype = shapes[kind]
            drawn[name] = np.empty((len(blocks), *shape), dtype=dtype)
        for j, b in enumerate(blocks.tolist()):
            rng = np.random.default_rng([self.seed, b])
            for name, kind, args in self.random:
                if kind == "uniform":
                    drawn[name][j] = rng.uniform(args[0], args[1], size)
                elif kind == "choice":
                    drawn[name][j] = rng.integers(len(args), size=size)
                else:  # population: standard-normal pairs, truncated (population.Population.normals)
                    drawn[name][j] = occupants.population(args[0]).normals(rng, size)
        at = (inverse.reshape(-1), d % size)
        out = {}
        for name, kind, args in self.random:
            values = drawn[name][at]
            if kind == "population":
                out[name] = np.repeat(np.array(args, dtype=object), len(d))
                out[occupants.Z_KEY] = values
            else:
                out[name] = values if kind == "uniform" else np.array(args, dtype=object)[values]
        return out

    def fill(self, cols: Mapping[str, np.ndarray], out: np.ndarray) -> None:
        """The manoeuvres of factor columns (N,) into out (N, T, 6): samples() of each case, in one pass."""
        n = len(out)
        names = cols["manoeuvre"] if "manoeuvre" in cols else np.repeat(np.array(["combined"], dtype=object), n)
        kind = np.array([KINDS[k] for k in names], dtype=np.int64)
        by_kind = {k: kind == code for k, code in KINDS.items()}

        def default(param: str) -> np.ndarray:
            """The generators' own default of param, per case's manoeuvre."""
            out = np.full(n, math.nan)
            for k, mask in by_kind.items():
                p = inspect.signature(GENERATORS[k]).parameters.get(param)
                if p is not None and p.default is not None:
                    out[mask] = float(p.default)
            return out

        def given(name: str, param: str | None = None) -> np.ndarray:
            return cols[name] if name in cols else default(param or name)

        sev = cols.get("severity_g")
        lateral = given("severity_g")
        braking = lateral.copy()  # braking: severity_g; combined: braking_severity_g=None means severity_g
        if "lateral_share" in cols:
            total = sev if sev is not None else np.full(n, 0.5)
            share = cols["lateral_share"]
            lateral = np.where(by_kind["combined"], total * share, lateral)
            braking = np.where(by_kind["combined"], total * (1.0 - share), braking)
        left_first = cols["left_first"] >= 0.5 if "left_first" in cols else default("left_first") == 1.0
        err_time = cols["err_time"] if "err_time" in cols else np.full(n, math.nan)
        fill_manoeuvres(out, time_axis(self.length, self.rate), kind, braking, lateral, given("onset"),
                        given("duration"), given("rise"), left_first, given("speed"), err_time)

    def block(self, start: int, stop: int, width: int) -> CaseBlock:
        """Cases [start, stop) as a block, samples generated straight into a pooled array."""
        cols = self.columns(start, stop)
        n = max(stop - start, 0)
        axis = time_axis(self.length, self.rate)
        t = len(axis)
        samples = BUFFERS.take(n * t)
        self.fill(cols, samples.reshape(n, t, -1))
        ends = np.arange(1, n + 1, dtype=np.int64) * t
        fixed = {k: [str(v) for v in cols[k]] for k in FIXED_FIELDS if k in cols}
        meta = {k: (cols[k].tolist() if FACTORS[k][1] == "float" else [str(v) for v in cols[k]])
                for k in cols if k not in FIXED_FIELDS and k != "crash_time"}
        crash = cols["crash_time"] if "crash_time" in cols else np.full(n, math.nan)
        return CaseBlock([case_id(i, width) for i in range(start, start + n)], samples,
                         np.column_stack([ends - t, ends]), [None] * n, np.asarray(crash, dtype=float), fixed, meta,
                         float(np.max(np.diff(axis))) if t > 1 else 0.0,
                         _err_signal=~np.isnan(cols["err_time"]) if "err_time" in cols else np.zeros(n, dtype=bool),
                         overrides=occupants.overrides(cols, n))


def cases_of(block: CaseBlock) -> list[Case]:
    """A design block's cases one by one, each with a copy of its samples."""
    out = []
    for k, (a, b) in enumerate(block.bounds.tolist()):
        out.append(Case(block.ids[k], block.samples[a:b].copy(), block.errors[k], float(block.crash_time[k]),
                        {name: col[k] for name, col in block.fixed.items()},
                        {name: col[k] for name, col in block.meta.items()},
                        block.overrides[k] if block.overrides is not None else ()))
    return out


def swept(design: Design) -> str:
    """One line naming what a design varies (and what it fixes)."""
    def values(v: Sequence[Any]) -> str:
        return "[" + ", ".join(f"{x:g}" if isinstance(x, float) else str(x) for x in v) + "]"

    parts = []
    if design.grid:
        parts.append("grid " + " x ".join(f"{n} {values(v)}" for n, v in design.grid))
    if design.random:
        parts.append(f"random ({design.draws} draws, seed {design.seed}) " + ", ".join(
            f"{n} {kind} {values(args)}" for n, kind, args in design.random))
    if design.fixed:
        parts.append("fixed " + ", ".join(f"{n} {values([v])[1:-1]}" for n, v in design.fixed.items()))
    return "; ".join(parts) or "nothing (one case of the defaults)"


def case_id(index: int, width: int) -> str:
    return f"case{index:0{width}d}"


def parse_design(tree: Any, where: str = "design") -> Design:
    """Validate a design mapping (ConfigError naming the key)."""
    if not isinstance(tree, dict):
        raise ConfigError(f"{where}: expected a mapping with keys {', '.join(TOP_KEYS)}")
    for key in tree:
        if key not in TOP_KEYS:
            raise ConfigError(f"{where}: unknown key {quote(key)} (known: {', '.join(TOP_KEYS)})")
    length = number(f"{where}.length", tree.get("length", 4.0))
    rate = number(f"{where}.rate", tree.get("rate", 1000.0))
    if not 0.0 < length <= 3600.0 or not 1.0 <= rate <= 1e5 or length * rate > 1e7:
        raise ConfigError(f"{where}: length must be in (0, 3600] s and rate in [1, 1e5] Hz, "
                          f"with at most 1e7 samples a case")
    seen: set[str] = set()

    def claim(key: str, name: str) -> None:
        if name in seen:
            raise ConfigError(f"{where}.{key}.{quote(name, bare=True)}: factor given twice")
        seen.add(name)

    fixed = {}
    for name, v in _section(tree, where, "fixed").items():
        claim("fixed", name)
        fixed[name] = value(f"{where}.fixed.{quote(name, bare=True)}", name, v)
    grid = []
    for name, v in _section(tree, where, "grid").items():
        claim("grid", name)
        if not isinstance(v, list) or not v:
            raise ConfigError(f"{where}.grid.{quote(name, bare=True)}: expected a non-empty list")
        grid.append((name, tuple(value(f"{where}.grid.{quote(name, bare=True)}[{i}]", name, x) for i, x in enumerate(v))))
    rnd = _section(tree, where, "random")
    draws, random = 1, []
    if rnd:
        draws = _integer(f"{where}.random.draws", rnd.get("draws"), 1, "expected a positive integer")
        seed = _integer(f"{where}.seed", tree.get("seed"), 0, "random draws need a non-negative integer seed")
        for name in sorted(k for k in rnd if k != "draws"):
            claim("random", name)
            random.append(_random_factor(f"{where}.random.{quote(name, bare=True)}", name, rnd[name]))
    else:
        seed = _integer(f"{where}.seed", tree.get("seed", 0), 0, "expected a non-negative integer")
    occupants.check_combination(where, seen, any(kind == "population" for _, kind, _ in random))
    text = json.dumps(dict(fixed=fixed, grid=grid, random=random, draws=draws, seed=seed, length=length, rate=rate),
                      sort_keys=True)
    design = Design(fixed, tuple(grid), tuple(random), draws, seed, length, rate, text)
    if len(design) > MAX_CASES:
        raise ConfigError(f"{where}: {len(design)} cases, more than {MAX_CASES}")
    return design


def _section(tree: Mapping[str, Any], where: str, name: str) -> dict:
    sec = tree.get(name) or {}
    if not isinstance(sec, dict):
        raise ConfigError(f"{where}.{quote(name, bare=True)}: expected a mapping of factors")
    return sec


def _integer(where: str, v: Any, lowest: int, expected: str) -> int:
    """v, an integer of at least `lowest` (a bool is not one); ConfigError `where: expected, got v`."""
    if isinstance(v, bool) or not isinstance(v, int) or v < lowest:
        raise ConfigError(f"{where}: {expected}, got {quote(v)}")
    return v


def _random_factor(w: str, name: str, spec: Any) -> tuple[str, str, tuple[Any, ...]]:
    """One factor of `random` (w: where it is): (name, kind, args)."""
    kinds = ("uniform", "choice", "population") if name == "body" else ("uniform", "choice")
    if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in kinds:
        raise ConfigError(f"{w}: expected {{uniform: [low, high]}} or {{choice: [a, b, ...]}}"
                          + (" or {population: NAME}" if name == "body" else ""))
    kind, args = next(iter(spec.items()))
    if kind == "population":
        return name, kind, occupants.parse_population(w, args)
    if not isinstance(args, list) or not args:
        raise ConfigError(f"{w}.{kind}: expected a non-empty list")
    if kind == "choice":
        return name, kind, tuple(value(f"{w}.choice[{i}]", name, x) for i, x in enumerate(args))
    if FACTORS.get(name, ("", ""))[1] != "float":
        raise ConfigError(f"{w}: uniform draws need a numeric factor")
    if len(args) != 2:
        raise ConfigError(f"{w}.uniform: expected [low, high]")
    lo, hi = (value(f"{w}.uniform[{i}]", name, x) for i, x in enumerate(args))
    if not lo <= hi:
        raise ConfigError(f"{w}.uniform: low {quote(lo)} is above high {quote(hi)}")
    return name, kind, (lo, hi)


def load_design(path: Path) -> Design:
    path = Path(path)
    tree = read_yaml(path, error=ConfigError)
    return parse_design(tree, where=str(path))


@dataclass(frozen=True)
class _DesignBatch:
    design: Design
    start: int
    stop: int
    width: int

    def load(self) -> list[Case]:
        block = self.load_block()
        try:
            return cases_of(block)
        finally:
            block.release()

    def load_block(self) -> CaseBlock:
        return self.design.block(self.start, self.stop, self.width)


class DesignSource:
    """The cases of a design, generated where a batch is loaded.

    sha256: of the design file's bytes, for the manifest (None: the design was not read from a file)."""

    def __init__(self, design: Design, name: str = "design", sha256: str | None = None) -> None:
        self.design = design
        self._width = len(str(max(len(design) - 1, 0)))
        self.description = f"{name} ({len(design)} cases)"
        names = design.names | occupants.derived(set(design.names))
        self.meta_columns = {n: ("float" if FACTORS[n][1] == "float" else "str")
                             for n in FACTORS if n in names and n not in FIXED_FIELDS and n != "crash_time"}
        self.meta_units = {n: FACTORS[n][0] for n in self.meta_columns}
        self.provenance = dict(design_sha256=sha256, design=json.loads(design.text), swept=swept(design))

    def __len__(self) -> int:
        return len(self.design)

    @property
    def samples_per_case(self) -> int:
        """Samples of every case (the design's common time axis)."""
        return int(round(self.design.length * self.design.rate)) + 1

    def case_id(self, index: int) -> str:
        return case_id(index, self._width)

    def batch(self, start: int, stop: int) -> _DesignBatch:
        return _DesignBatch(self.design, start, stop, self._width)

    def fingerprint(self) -> str:
        return hashlib.sha256(("design" + self.design.text).encode()).hexdigest()[:16]


__all__ = ["Design", "DesignSource", "load_design", "parse_design", "FACTORS"]
