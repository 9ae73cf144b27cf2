"""CSV manoeuvre input (streamed, validated) and result output.

Input columns: ``t`` [s], ``ax``, ``ay`` [m/s^2, vehicle frame at the sensor,
braking negative], ``yaw_rate`` [rad/s]; optional ``yaw_acc`` [rad/s^2] and
``err`` (0/1). Other columns are ignored. Every problem is refused with the
file line and column named.
"""

from __future__ import annotations

import csv
import math
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO

import numpy as np

from ..errors import InputError
from ..model import N_SAMPLE, Sample
from ..model.stepper import SimulationResult

REQUIRED = {"t": Sample.T, "ax": Sample.AX, "ay": Sample.AY, "yaw_rate": Sample.YAW_RATE}
OPTIONAL = {"yaw_acc": Sample.YAW_ACC, "err": Sample.ERR}
OUTPUT_COLUMNS = (
    "t", "head_x", "head_y", "head_z", "t1_x", "t1_y", "t1_z", "chest_x", "chest_y", "chest_z",
    "belt_force", "err_force",
    "belt_locked", "theta1", "phi", "theta2",
)


def read_samples(path: Path, chunk: int = 10000) -> Iterator[np.ndarray]:
    """Yield validated sample blocks (n <= chunk, 6) from a manoeuvre CSV."""
    try:
        fh = open(path, newline="", encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror})") from None
    with fh:
        reader = csv.reader(fh)
        try:
            header = next(reader)
        except StopIteration:
            raise InputError(f"{path}: empty file, expected a header line") from None
        except (csv.Error, UnicodeDecodeError) as exc:
            raise InputError(f"{path}: line 1: not CSV text ({exc})") from None
        header = [h.strip() for h in header]
        missing = [c for c in REQUIRED if c not in header]
        if missing:
            raise InputError(f"{path}: missing column {missing[0]!r} (have: {', '.join(header)})")
        dup = {h for h in header if header.count(h) > 1 and h in {**REQUIRED, **OPTIONAL}}
        if dup:
            raise InputError(f"{path}: column {sorted(dup)[0]!r} appears twice")
        cols = [(header.index(n), i, n) for n, i in {**REQUIRED, **OPTIONAL}.items() if n in header]
        block = np.full((chunk, N_SAMPLE), math.nan)
        n = 0
        t_prev = -math.inf
        line = 1
        try:
            for row in reader:
                line += 1
                if not row or all(not c.strip() for c in row):
                    continue
                if len(row) != len(header):
                    raise InputError(f"{path}: line {line}: {len(row)} fields, header has {len(header)}")
                for src, dst, name in cols:
                    text = row[src].strip()
                    try:
                        v = float(text)
                    except ValueError:
                        raise InputError(f"{path}: line {line}, column {name!r}: {text!r} is not a number") from None
                    if not math.isfinite(v):
                        raise InputError(f"{path}: line {line}, column {name!r}: {text!r} is not a finite number")
                    if name == "err" and v not in (0.0, 1.0):
                        raise InputError(f"{path}: line {line}, column 'err': {text!r} must be 0 or 1")
                    block[n, dst] = v
                if block[n, Sample.T] <= t_prev:
                    raise InputError(f"{path}: line {line}, column 't': time {float(block[n, Sample.T])!r} does not increase")
                t_prev = block[n, Sample.T]
                n += 1
                if n == chunk:
                    yield block.copy()
                    block[:] = math.nan
                    n = 0
        except csv.Error as exc:
            raise InputError(f"{path}: line {line}: malformed CSV ({exc})") from None
        except UnicodeDecodeError:
            raise InputError(f"{path}: line {line}: not UTF-8 text") from None
        if n:
            yield block[:n].copy()
        elif t_prev == -math.inf:
            raise InputError(f"{path}: no data rows")


def write_rows(fh: IO[str], res: SimulationResult, lane: int = 0) -> None:
    """Append result rows of one lane as CSV (columns OUTPUT_COLUMNS)."""
    table = np.column_stack([
        res.t, res.head[lane], res.t1[lane], res.chest[lane], res.belt_force[lane], res.err_force[lane],
        res.locked[lane].astype(float), res.q[lane],
    ])
    np.savetxt(fh, table, delimiter=",", fmt="%.9g")


@contextmanager
def atomic_output(path: Path) -> Iterator[IO[str]]:
    """Write to a temporary file beside path; replace path only on success."""
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    except OSError as exc:
        raise InputError(f"{path}: cannot write ({exc.strerror})") from None
    try:
        with os.fdopen(fd, "w", newline="", encoding="utf-8") as fh:
            fh.write(",".join(OUTPUT_COLUMNS) + "\n")
            yield fh
        os.replace(tmp, path)
    except BaseException:
        with _suppress():
            os.unlink(tmp)
        raise


@contextmanager
def _suppress() -> Iterator[None]:
    try:
        yield
    except OSError:
        pass
