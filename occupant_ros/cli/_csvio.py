"""CSV manoeuvre input (streamed, validated) and result output.

Input columns: ``t`` [s], ``ax``, ``ay`` [m/s^2, vehicle frame at the sensor,
braking negative], ``yaw_rate`` [rad/s]; optional ``yaw_acc`` [rad/s^2] and
``err`` (0/1). Other columns are ignored. A sample is valid by
``model.validity``'s rule (the one the Stepper applies). Every problem is
refused with the file and line named (and the column, where one is at fault).
A record (a line, or the lines a quoted field spans) longer than
MAX_LINE_CHARS is refused before more of it is read.
"""

from __future__ import annotations

import csv
import math
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import IO

import numpy as np

from ..errors import InputError, quote, shorten
from ..model import N_SAMPLE, Sample, validity
from ..model.stepper import SimulationResult

REQUIRED = {"t": Sample.T, "ax": Sample.AX, "ay": Sample.AY, "yaw_rate": Sample.YAW_RATE}
OPTIONAL = {"yaw_acc": Sample.YAW_ACC, "err": Sample.ERR}
MAX_LINE_CHARS = 1 << 20  # characters in one CSV record (a 100 000-column header is 0.7 M)
OUTPUT_COLUMNS = (
    "t", "head_x", "head_y", "head_z", "t1_x", "t1_y", "t1_z", "chest_x", "chest_y", "chest_z",
    "belt_force", "err_force",
    "belt_locked", "theta1", "phi", "theta2",
)


class BoundedLines:
    """A text file's lines for csv.reader, refused once a record passes `max_chars`.

    Lines are read with readline(limit), so no more than max_chars + 1 characters
    of a record are ever held; call record_done() after each row csv.reader yields.
    """

    def __init__(self, fh: IO[str], path: Path, max_chars: int = MAX_LINE_CHARS) -> None:
        self._fh, self._path, self._max = fh, path, max_chars
        self._record = 0  # characters of the record being read
        self._start = 1  # its first line
        self.lines = 0

    def __iter__(self) -> BoundedLines:
        return self

    def __next__(self) -> str:
        line = self._fh.readline(self._max + 1 - self._record)
        if not line:
            raise StopIteration
        self.lines += 1
        self._record += len(line)
        if self._record > self._max:
            raise InputError(f"{self._path}: line {self._start}: a CSV record longer than {self._max} characters")
        return line

    def record_done(self) -> None:
        self._record = 0
        self._start = self.lines + 1


def read_samples(path: Path, chunk: int = 10000, max_gap: float = math.inf,
                 max_line_chars: int = MAX_LINE_CHARS) -> Iterator[np.ndarray]:
    """Yield validated sample blocks (n <= chunk, 6) from a manoeuvre CSV.

    A UTF-8 byte-order mark is skipped. Times must increase, by at most
    `max_gap` [s] between rows; a record may hold at most `max_line_chars`
    characters; every refusal names the file and its line.
    """
    try:
        fh = open(path, newline="", encoding="utf-8-sig")
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror})") from None
    with fh:
        lines = BoundedLines(fh, path, max_line_chars)
        reader = csv.reader(lines)
        try:
            header = next(reader)
        except StopIteration:
            raise InputError(f"{path}: empty file, expected a header line") from None
        except (csv.Error, UnicodeDecodeError) as exc:
            raise InputError(f"{path}: line 1: not CSV text ({shorten(str(exc))})") from None
        lines.record_done()
        header = [h.strip() for h in header]
        known = {**REQUIRED, **OPTIONAL}
        missing = [c for c in REQUIRED if c not in header]
        if missing:
            have = shorten(", ".join(header))
            raise InputError(f"{path}: missing column {missing[0]!r} (have: {have})")
        counts = Counter(h for h in header if h in known)
        dup = sorted(h for h, k in counts.items() if k > 1)
        if dup:
            raise InputError(f"{path}: column {dup[0]!r} appears twice")
        cols = [(header.index(n), i, n) for n, i in known.items() if n in header]
        block = np.full((chunk, N_SAMPLE), math.nan)
        line_of = np.zeros(chunk, dtype=np.int64)  # each block row's line, for the refusals
        n = 0
        t_prev = -math.inf
        line = 1
        try:
            for row in reader:
                lines.record_done()
                line = reader.line_num
                if not row or all(not c.strip() for c in row):
                    continue
                if len(row) != len(header):
                    _checked(path, block, n, line_of, t_prev, max_gap)  # an earlier line's fault first
                    raise InputError(f"{path}: line {line}: {len(row)} fields, header has {len(header)}")
                for src, dst, name in cols:
                    text = row[src].strip()
                    try:
                        block[n, dst] = float(text)
                    except ValueError:
                        _checked(path, block, n, line_of, t_prev, max_gap)
                        raise InputError(f"{path}: line {line}, column {name!r}: {quote(text)} is not a number") \
                            from None
                line_of[n] = line
                n += 1
                if n == chunk:
                    t_prev = _checked(path, block, n, line_of, t_prev, max_gap)
                    yield block.copy()
                    block[:] = math.nan
                    n = 0
        except csv.Error as exc:
            raise InputError(f"{path}: line {reader.line_num}: malformed CSV ({shorten(str(exc))})") from None
        except UnicodeDecodeError:
            raise InputError(f"{path}: near line {line + 1}: not UTF-8 text") from None
        except OSError as exc:
            raise InputError(f"{path}: cannot read after line {line} ({exc.strerror or exc})") from None
        if n:
            _checked(path, block, n, line_of, t_prev, max_gap)
            yield block[:n].copy()
        elif t_prev == -math.inf:
            raise InputError(f"{path}: no data rows")


_COLUMN_OF_REFUSAL = {validity.INFINITE: "yaw_acc", validity.ERR_NOT_BINARY: "err", validity.NOT_AFTER: "t",
                      validity.GAP: "t"}


def _checked(path: Path, block: np.ndarray, n: int, line_of: np.ndarray, t_prev: float, max_gap: float) -> float:
    """model.validity's rule over the block's first n rows, after a row at t_prev (-inf: none);
    InputError naming the line and column. Returns the block's last time."""
    if n == 0:
        return t_prev
    started = t_prev != -math.inf
    row, code = validity.first_refusal(block, 0, n, started, t_prev if started else 0.0, max_gap)
    if code:
        sample = block[row]
        prev = float(block[row - 1, Sample.T]) if row > 0 else t_prev
        if code == validity.NOT_FINITE:
            name = next(k for k, c in REQUIRED.items() if not math.isfinite(sample[c]))
        else:
            name = _COLUMN_OF_REFUSAL[code]
        value = float(sample[{**REQUIRED, **OPTIONAL}[name]])
        if code == validity.NOT_AFTER:
            reason = f"time {value!r} does not increase"
        elif code == validity.ERR_NOT_BINARY:
            reason = f"{quote(value)} must be 0 or 1"
        elif code == validity.GAP:
            reason = validity.gap_message(value - prev, max_gap)
        else:
            reason = f"{quote(value)} is not a finite number"
        raise InputError(f"{path}: line {int(line_of[row])}, column {name!r}: {reason}")
    return float(block[n - 1, Sample.T])


def write_rows(fh: IO[str], res: SimulationResult, lane: int = 0) -> None:
    """Append result rows of one lane as CSV (columns OUTPUT_COLUMNS)."""
    table = np.column_stack([
        res.t, res.head[lane], res.t1[lane], res.chest[lane], res.belt_force[lane], res.err_force[lane],
        res.locked[lane].astype(float), res.q[lane],
    ])
    np.savetxt(fh, table, delimiter=",", fmt="%.9g")
