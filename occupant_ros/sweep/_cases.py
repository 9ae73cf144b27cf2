"""Where a sweep's cases come from: a directory of CSVs, a long table, or a design.

A *case* is one manoeuvre input (T, 6) (columns as ``model.SAMPLE_FIELDS``)
with its id, an optional crash time, optional fields that fix a variant
(``parameter_set``, ``occupant``, ``belt``, ``drive``) and metadata columns
carried into the results. A *source* knows its sorted case ids and hands out
small picklable *batches* (a slice of them) that load their cases where they
run, so a worker of a cluster reads or generates only its own cases.

A case that cannot be used (unreadable file, NaN, time not increasing) is not
an exception here: it comes back with its one-line reason and no samples.

What a partition runs on is a batch's *block* (``load_block``): the same cases in
columns, their samples one after another in one array taken from a small pool
(`SampleBuffers`), so a worker reuses that memory from partition to partition
instead of faulting in fresh pages for every one.
"""

from __future__ import annotations

import hashlib
import math
import os
import threading
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from ..errors import QUOTE_LIMIT, ConfigError, InputError, OccupantError, one_line, quote, quote_names, shorten
from ..model import N_SAMPLE, SAMPLE_FIELDS, Sample
from ..model.validity import samples_problem
from . import _factors as factors
from . import _occupants as occupants

# per-case fields that fix one dimension of the variants for that case
FIXED_FIELDS = ("parameter_set", "occupant", "belt", "drive")
LONG_REQUIRED = ("case_id", "t", "ax", "ay", "yaw_rate")
LONG_OPTIONAL = ("yaw_acc", "err")

CsvReader = Callable[[Path], Iterator[np.ndarray]]


@dataclass(frozen=True)
class Case:
    """One case. samples (T, 6) or None with error (one line) when unusable."""

    case_id: str
    samples: np.ndarray | None
    error: str | None = None
    crash_time: float = math.nan  # [s] on the case's time axis; NaN = not given
    fixed: Mapping[str, str] = field(default_factory=dict)
    meta: Mapping[str, Any] = field(default_factory=dict)
    overrides: tuple[tuple[str, float], ...] = ()  # model.yaml keys this case sets (a design's occupant)


class SampleBuffers:
    """A few reusable samples arrays (rows, 6): `take` one, `give` it back when done with it."""

    def __init__(self, keep: int = 2) -> None:
        self.keep = keep
        self._free: list[np.ndarray] = []
        self._lock = threading.Lock()

    def take(self, rows: int) -> np.ndarray:
        """A (rows, 6) float array of undefined content."""
        with self._lock:
            fits = [k for k, b in enumerate(self._free) if len(b) >= rows]
            if fits:
                return self._free.pop(fits[0])[:rows]  # the smallest that fits (the list is sorted by size)
        return np.empty((rows, N_SAMPLE))

    def give(self, array: np.ndarray) -> None:
        base = array if array.base is None else array.base
        if not isinstance(base, np.ndarray) or base.ndim != 2 or base.shape[1] != N_SAMPLE:
            return
        with self._lock:
            if all(b is not base for b in self._free):
                self._free.append(base)
                self._free.sort(key=len)
                del self._free[:-self.keep]  # keep the largest


BUFFERS = SampleBuffers()  # per process: a partition takes one, run_partition gives it back


@dataclass
class CaseBlock:
    """The cases of a batch in columns: what one partition runs on.

    samples (S, 6) holds the usable cases one after another; case i is
    samples[bounds[i, 0]:bounds[i, 1]], (0, 0) with errors[i] its reason when
    it cannot be used. crash_time (N,) [s] (NaN: not given); fixed: per
    FIXED_FIELDS name a column of values (None: not fixed for that case); meta:
    metadata columns; overrides: per case, model.yaml values of its own (a design's
    occupant). samples comes from BUFFERS: `release` returns it.
    max_step: the largest time step [s] within any case where the source knows
    it (a design's common time axis), else None.
    """

    ids: Sequence[str]
    samples: np.ndarray
    bounds: np.ndarray
    errors: Sequence[str | None]
    crash_time: np.ndarray
    fixed: Mapping[str, Sequence[str | None]]
    meta: Mapping[str, Sequence[Any]]
    max_step: float | None = None
    _err_signal: np.ndarray | None = field(default=None, repr=False)
    # per case, the model.yaml (key, value) pairs it sets on top of the sweep's (a design's occupant
    # factors, sweep/_occupants.py); None: no case sets any
    overrides: Sequence[tuple[tuple[str, float], ...]] | None = None

    def __len__(self) -> int:
        return len(self.ids)

    def err_signal(self) -> np.ndarray:
        """(N,) bool: case i's samples carry an ERR trigger signal (a finite err sample); kept after release."""
        if self._err_signal is None:
            finite = np.isfinite(self.samples[:, Sample.ERR])
            count = np.zeros(len(finite) + 1, dtype=np.int64)
            np.cumsum(finite, out=count[1:])
            self._err_signal = (count[self.bounds[:, 1]] - count[self.bounds[:, 0]]) > 0
        return self._err_signal

    def release(self) -> None:
        self.err_signal()
        BUFFERS.give(self.samples)
        self.samples = np.empty((0, N_SAMPLE))


def block_of(cases: Sequence[Case]) -> CaseBlock:
    """Cases as a block (their samples copied into one pooled array)."""
    bounds = np.zeros((len(cases), 2), dtype=np.int64)
    total = 0
    for i, c in enumerate(cases):
        if c.samples is not None:
            bounds[i] = total, total + len(c.samples)
            total += len(c.samples)
    samples = BUFFERS.take(total)
    for c, (a, b) in zip(cases, bounds):
        if c.samples is not None:
            samples[a:b] = c.samples
    fixed_names = sorted({k for c in cases for k in c.fixed})
    meta_names = sorted({k for c in cases for k in c.meta})
    return CaseBlock([c.case_id for c in cases], samples, bounds, [c.error for c in cases],
                     np.array([c.crash_time for c in cases], dtype=float),
                     {k: [c.fixed.get(k) for c in cases] for k in fixed_names},
                     {k: [c.meta.get(k) for c in cases] for k in meta_names},
                     overrides=[c.overrides for c in cases] if any(c.overrides for c in cases) else None)


class CaseBatch(Protocol):
    def load(self) -> list[Case]: ...
    def load_block(self) -> CaseBlock: ...


class CaseSource(Protocol):
    """Sorted, unique case ids and batches of them."""

    description: str
    meta_columns: Mapping[str, str]  # name -> "float" | "str"

    def __len__(self) -> int: ...
    def case_id(self, index: int) -> str: ...
    def batch(self, start: int, stop: int) -> CaseBatch: ...
    def fingerprint(self) -> str: ...


def _digest(*parts: Any) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(repr(p).encode())
        h.update(b"\0")
    return h.hexdigest()[:16]


# --- per-case table ---------------------------------------------------------------
@dataclass(frozen=True)
class CaseTable:
    """Per-case values: crash_time, fixed fields, metadata, by case id; overrides: the model.yaml
    (key, value) pairs of a case's occupant columns (occupant_names, the design's occupant factors)."""

    crash_time: Mapping[str, float]
    fixed: Mapping[str, Mapping[str, str]]
    meta: Mapping[str, Mapping[str, Any]]
    meta_columns: Mapping[str, str]
    fingerprint: str
    overrides: Mapping[str, tuple[tuple[str, float], ...]] = field(default_factory=dict)
    occupant_names: frozenset[str] = frozenset()
    meta_units: Mapping[str, str] = field(default_factory=dict)

    def apply(self, case_id: str) -> dict[str, Any]:
        return dict(crash_time=self.crash_time.get(case_id, math.nan), fixed=self.fixed.get(case_id, {}),
                    meta=self.meta.get(case_id, {}), overrides=self.overrides.get(case_id, ()))


EMPTY_TABLE = CaseTable({}, {}, {}, {}, "none")


def _read_table(path: Path):
    """A Parquet or CSV file as a pyarrow Table (InputError on any problem)."""
    import pyarrow as pa
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq

    if not path.is_file():
        raise InputError(f"{path}: no such file")
    try:
        if path.suffix.lower() == ".parquet":
            return pq.read_table(path)
        return pacsv.read_csv(path)
    except (pa.ArrowException, OSError) as exc:
        raise InputError(f"{path}: cannot read as {'Parquet' if path.suffix == '.parquet' else 'CSV'} "
                         f"({' '.join(str(exc).split())[:200]})") from None


def read_case_table(path: Path) -> CaseTable:
    """The optional per-case table: case_id, then crash_time, parameter_set, occupant, belt, drive, any other."""
    import pyarrow as pa

    table = _read_table(path)
    if "case_id" not in table.column_names:
        raise InputError(f"{path}: missing column 'case_id' (have: {quote_names(table.column_names)})")
    ids = _case_ids(table, path)
    seen: set[str] = set()
    for row, v in enumerate(ids, 1):  # one pass: the first id seen again
        if v in seen:
            raise InputError(f"{path}: row {row}: case_id {quote(v)} appears twice")
        seen.add(v)
    crash: dict[str, float] = {}
    fixed: dict[str, dict[str, str]] = {i: {} for i in ids}
    meta: dict[str, dict[str, Any]] = {i: {} for i in ids}
    meta_columns: dict[str, str] = {}
    body = {name: table.column(name).to_pylist() for name in table.column_names if name in occupants.BODY_FACTORS}
    for name in table.column_names:
        if name == "case_id" or name in body:
            continue
        col = table.column(name)
        if name == "crash_time":
            if not (pa.types.is_integer(col.type) or pa.types.is_floating(col.type) or pa.types.is_null(col.type)):
                raise InputError(f"{path}: column 'crash_time' must be numbers [s]")
            for i, v in zip(ids, col.to_pylist()):
                v = math.nan if v is None else float(v)
                if math.isinf(v):
                    raise InputError(f"{path}: case {i}: crash_time {quote(v)} is not finite")
                crash[i] = v
        elif name in FIXED_FIELDS:
            for i, v in zip(ids, col.to_pylist()):
                if v is not None and str(v) != "":
                    fixed[i][name] = str(v)
        else:
            numeric = pa.types.is_integer(col.type) or pa.types.is_floating(col.type) or pa.types.is_boolean(col.type)
            meta_columns[name] = "float" if numeric else "str"
            for i, v in zip(ids, col.to_pylist()):
                meta[i][name] = (math.nan if v is None else float(v)) if numeric else (None if v is None else str(v))
    overrides = _occupant_columns(path, ids, body, meta, meta_columns)
    st = path.stat()
    return CaseTable(crash, fixed, meta, meta_columns, _digest(str(path.resolve()), st.st_size, st.st_mtime_ns),
                     overrides, frozenset(body), {n: factors.FACTORS[n][0] for n in meta_columns if n in factors.FACTORS})


def _occupant_columns(path: Path, ids: Sequence[str], given: Mapping[str, list], meta: dict[str, dict[str, Any]],
                      meta_columns: dict[str, str]) -> dict[str, tuple[tuple[str, float], ...]]:
    """A case table's occupant columns (`given`: name -> values by row) checked by the design factors'
    rules (sweep/_factors.py, sweep/_occupants.py); their values and the derived body (stature, mass and
    sex of a preset, the mass of a bmi) added to meta and meta_columns; per case id, its overrides."""
    if not given:
        return {}
    try:
        cols = {}
        for name, values in given.items():
            checked = [factors.value(f"{path}: case {quote(i)}: {name}", name, v) for i, v in zip(ids, values)]
            cols[name] = np.array(checked, dtype=float if factors.FACTORS[name][1] == "float" else object)
        occupants.check_combination(f"{path}: occupant columns", set(given), drawn=False)
    except ConfigError as exc:
        raise InputError(str(exc)) from None
    occupants.derive(cols)
    for name, col in cols.items():
        kind = factors.FACTORS[name][1]
        meta_columns[name] = "float" if kind == "float" else "str"
        for i, v in zip(ids, col.tolist()):
            meta[i][name] = float(v) if kind == "float" else str(v)
    per_case = occupants.overrides(cols, len(ids)) or [()] * len(ids)
    return dict(zip(ids, per_case))


def check_table_occupants(where: Path, table: CaseTable, settings) -> None:
    """InputError (one line, before any work) when the table's occupant columns set a key --body/--set
    sets too, or give a body the model refuses: every distinct body of the table is built."""
    bodies = [dict(b) for b in sorted(set(table.overrides.values()))]
    occupants.check_bodies(str(where), "the case table's occupant columns", "a case's body", table.occupant_names,
                           bodies, settings)


# --- a directory of per-case CSVs -----------------------------------------------------
@dataclass(frozen=True)
class _FileBatch:
    files: tuple[tuple[str, str], ...]  # (case id, path)
    table: CaseTable
    read_csv: CsvReader

    def load(self) -> list[Case]:
        out = []
        for case_id, path in self.files:
            extra = self.table.apply(case_id)
            try:
                blocks = list(self.read_csv(Path(path)))
            except OccupantError as exc:
                out.append(Case(case_id, None, " ".join(str(exc).split()), **extra))
                continue
            s = np.concatenate(blocks) if len(blocks) != 1 else blocks[0]
            problem = samples_problem(s)
            out.append(Case(case_id, None if problem else s, problem, **extra))
        return out

    def load_block(self) -> CaseBlock:
        return block_of(self.load())


class DirectorySource:
    """Every ``*.csv`` in a directory, one case each (id: the file name without .csv).

    read_csv: the reader of `occupant simulate`'s input format (a callable
    yielding validated sample blocks), so both read the same format the same way.
    """

    def __init__(self, path: Path, read_csv: CsvReader, table: CaseTable = EMPTY_TABLE) -> None:
        path = Path(path)
        if not path.is_dir():
            raise InputError(f"{path}: no such directory")
        self.files = sorted((p for p in path.iterdir() if p.suffix.lower() == ".csv" and p.is_file()),
                            key=lambda p: p.stem)
        if not self.files:
            raise InputError(f"{path}: no *.csv case files in the directory")
        self.ids = [p.stem for p in self.files]
        dup = next((a for a, b in zip(self.ids, self.ids[1:]) if a == b), None)
        if dup is not None:
            raise InputError(f"{path}: two case files named {quote(dup)} (case ids come from the file names)")
        self.read_csv = read_csv
        self.table = table
        self.description = f"directory {path} ({len(self.files)} CSV files)"
        self.meta_columns = dict(table.meta_columns)
        self.meta_units = dict(table.meta_units)
        self._path = path

    def __len__(self) -> int:
        return len(self.files)

    def case_id(self, index: int) -> str:
        return self.ids[index]

    def batch(self, start: int, stop: int) -> _FileBatch:
        return _FileBatch(tuple((self.ids[i], str(self.files[i])) for i in range(start, stop)), self.table,
                          self.read_csv)

    def fingerprint(self) -> str:
        stats = [(p.name, p.stat().st_size, p.stat().st_mtime_ns) for p in self.files]
        return _digest("dir", str(self._path.resolve()), stats, self.table.fingerprint)


# --- one long table (Parquet or CSV) ----------------------------------------------------
def _cases_from_columns(ids: Sequence[str], cols: Mapping[str, np.ndarray], table: CaseTable) -> list[Case]:
    """Cases from long-form columns; rows of a case stay in file order."""
    order = np.argsort(np.asarray(ids, dtype=object), kind="stable")
    sorted_ids = np.asarray(ids, dtype=object)[order]
    out = []
    start = 0
    n = len(sorted_ids)
    while start < n:
        stop = start + 1
        while stop < n and sorted_ids[stop] == sorted_ids[start]:
            stop += 1
        rows = order[start:stop]
        s = np.full((len(rows), N_SAMPLE), math.nan)
        for k, name in enumerate(SAMPLE_FIELDS):
            if name in cols:
                s[:, k] = cols[name][rows]
        case_id = str(sorted_ids[start])
        problem = samples_problem(s)
        out.append(Case(case_id, None if problem else s, problem, **table.apply(case_id)))
        start = stop
    return out


def _float_column(table, name: str, path: Path) -> np.ndarray:
    import pyarrow as pa

    col = table.column(name)
    if not (pa.types.is_integer(col.type) or pa.types.is_floating(col.type) or pa.types.is_null(col.type)):
        raise InputError(f"{path}: column {quote(name)} must be numbers, is {col.type}")
    return col.to_numpy(zero_copy_only=False).astype(float)


def _case_ids(table, path: Path) -> list[str]:
    """The case_id column as text, one per row; InputError naming the first row that has none.

    Strings (valid UTF-8), binary that is UTF-8 text, integers and numbers are ids; a null,
    an empty string, bytes that are not UTF-8 and a column of lists or structs are not.
    """
    import pyarrow as pa
    import pyarrow.compute as pc

    col = table.column("case_id")
    if pa.types.is_dictionary(col.type):
        col = pc.cast(col, col.type.value_type)
    kind = col.type
    if pa.types.is_binary(kind) or pa.types.is_large_binary(kind):
        text = pa.large_string() if pa.types.is_large_binary(kind) else pa.string()
        col = pa.chunked_array([c.view(text) for c in col.chunks], text)
    elif not (pa.types.is_string(kind) or pa.types.is_large_string(kind) or pa.types.is_integer(kind)
              or pa.types.is_floating(kind) or pa.types.is_null(kind)):
        raise InputError(f"{path}: column 'case_id' must hold text or numbers, not {shorten(str(kind), 80)}")
    if col.null_count:
        row = pc.index(pc.is_null(col), True).as_py()
        raise InputError(f"{path}: row {row + 1}: case_id is empty")
    try:
        col.validate(full=True)  # string data must be UTF-8
    except pa.ArrowInvalid:
        raise InputError(f"{path}: row {_first_not_utf8(col) + 1}: case_id is not UTF-8 text") from None
    ids = pc.cast(col, pa.string()).to_pylist()
    if "" in ids:
        raise InputError(f"{path}: row {ids.index('') + 1}: case_id is empty")
    return ids


def _first_not_utf8(col) -> int:
    """Index of the first value of a string column whose bytes are not UTF-8 (-1: none)."""
    import pyarrow as pa

    row = 0
    for chunk in col.chunks:
        raw = chunk.view(pa.large_binary() if pa.types.is_large_string(chunk.type) else pa.binary())
        for value in raw.to_pylist():
            try:
                if value is not None:
                    value.decode("utf-8")
            except UnicodeDecodeError:
                return row
            row += 1
    return -1


@dataclass(frozen=True)
class _ParquetBatch:
    path: str
    ids: tuple[Any, ...]  # case_id values as stored (for the filter)
    table: CaseTable

    def load(self) -> list[Case]:
        import pyarrow.parquet as pq

        cols = [c for c in LONG_REQUIRED + LONG_OPTIONAL if c in pq.read_schema(self.path).names]
        t = pq.read_table(self.path, columns=cols, filters=[("case_id", "in", list(self.ids))])
        path = Path(self.path)
        data = {n: _float_column(t, n, path) for n in cols if n != "case_id"}
        return _cases_from_columns(_case_ids(t, path), data, self.table)

    def load_block(self) -> CaseBlock:
        return block_of(self.load())


@dataclass(frozen=True)
class _ArrayBatch:
    cases: tuple[Case, ...]

    def load(self) -> list[Case]:
        return list(self.cases)

    def load_block(self) -> CaseBlock:
        return block_of(self.cases)


class LongTableSource:
    """One table in long form: case_id, t, ax, ay, yaw_rate, optional yaw_acc, err.

    Parquet is read per batch (a filter on case_id), so memory follows the
    batch; a CSV table is read whole once.
    """

    def __init__(self, path: Path, table: CaseTable = EMPTY_TABLE) -> None:
        import pyarrow.parquet as pq

        path = Path(path)
        if not path.is_file():
            raise InputError(f"{path}: no such file")
        self.table = table
        self.meta_columns = dict(table.meta_columns)
        self.meta_units = dict(table.meta_units)
        self._path = path
        if path.suffix.lower() == ".parquet":
            try:
                names = pq.read_schema(path).names
            except Exception as exc:  # pyarrow raises several types for a bad footer
                raise InputError(f"{path}: not a Parquet file ({one_line(exc, QUOTE_LIMIT)})") from None
            self._check_columns(names)
            ids = pq.read_table(path, columns=["case_id"])
            uniq = {}
            strings = _case_ids(ids, path)  # first: it refuses what to_pylist cannot decode
            for v, s in zip(ids.column("case_id").to_pylist(), strings):
                uniq.setdefault(s, v)
            self.ids = sorted(uniq)
            self._raw = [uniq[i] for i in self.ids]
            self._cases = None
        else:
            t = _read_table(path)
            self._check_columns(t.column_names)
            cols = {n: _float_column(t, n, path) for n in t.column_names if n in SAMPLE_FIELDS}
            self._cases = _cases_from_columns(_case_ids(t, path), cols, table)
            self.ids = [c.case_id for c in self._cases]
        if not self.ids:
            raise InputError(f"{path}: no rows")
        self.description = f"table {path} ({len(self.ids)} cases)"

    def _check_columns(self, names: Sequence[str]) -> None:
        missing = [c for c in LONG_REQUIRED if c not in names]
        if missing:
            raise InputError(f"{self._path}: missing column {quote(missing[0])} (have: {quote_names(names)})")

    def __len__(self) -> int:
        return len(self.ids)

    def case_id(self, index: int) -> str:
        return self.ids[index]

    def batch(self, start: int, stop: int) -> CaseBatch:
        if self._cases is not None:
            return _ArrayBatch(tuple(self._cases[start:stop]))
        return _ParquetBatch(str(self._path), tuple(self._raw[start:stop]), self.table)

    def fingerprint(self) -> str:
        st = self._path.stat()
        return _digest("table", str(self._path.resolve()), st.st_size, st.st_mtime_ns, self.table.fingerprint)


def open_cases(path: Path, read_csv: CsvReader, case_table: Path | None = None) -> CaseSource:
    """The source a --cases path names: a directory of CSVs, or a .parquet/.csv long table."""
    path = Path(path)
    table = read_case_table(Path(case_table)) if case_table is not None else EMPTY_TABLE
    if path.is_dir():
        return DirectorySource(path, read_csv, table)
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file or directory")
    if path.suffix.lower() not in (".parquet", ".csv"):
        raise InputError(f"{path}: expected a directory of CSVs, a .parquet or a .csv table")
    return LongTableSource(path, table)
