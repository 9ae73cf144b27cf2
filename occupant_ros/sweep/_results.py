"""Result tables: one row per case x parameter set x variant; partition files, the merge, flags, summary.

Every file goes through outputs.AtomicFile: written to a temporary beside its
target and renamed into place, so a file that exists is complete.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

import numpy as np

from ..errors import QUOTE_LIMIT, OutputError, one_line
from ..model import SUMMARY_FIELDS, Summary
from ..model.validity import err_trigger
from ..outputs import atomic_output, write_text_atomic
from ._occupants import BODY_FACTORS

ID_COLUMNS = ("case_index", "case_id", "parameter_set", "occupant", "belt", "drive", "variant", "model")


def schema(meta_columns: tuple[tuple[str, str], ...]):
    import pyarrow as pa

    fields = [pa.field("case_index", pa.int64())] + [pa.field(n, pa.string()) for n in ID_COLUMNS[1:]]
    fields += [pa.field("crash_time", pa.float64()), pa.field("n_samples", pa.int64())]
    for name in SUMMARY_FIELDS:
        fields.append(pa.field(name, pa.bool_() if name == "diverged" else pa.float64()))
    fields += [pa.field("head_excursion", pa.float64()), pa.field("excursion_basis", pa.string()),
               pa.field("err_trigger", pa.string()), pa.field("error", pa.string())]
    taken = {f.name for f in fields}
    for name, kind in meta_columns:
        if name not in taken:
            fields.append(pa.field(name, pa.float64() if kind == "float" else pa.string()))
    return pa.schema(fields)


def _unit(name: str) -> str:
    if name.endswith("_time"):
        return "s"
    if name == "belt_force_peak":
        return "N"
    return "-" if name == "diverged" else "m"


# the unit of every fixed column ("-": none); meta columns take theirs from the source
UNITS = {**{n: "-" for n in ID_COLUMNS}, "crash_time": "s", "n_samples": "-",
         **{n: _unit(n) for n in SUMMARY_FIELDS}, "head_excursion": "m", "excursion_basis": "-", "err_trigger": "-",
         "error": "-"}


def units(meta_columns: tuple[tuple[str, str], ...], meta_units: Mapping[str, str]) -> dict[str, str]:
    """{column: unit} of a result table ("?": a metadata column of unknown unit)."""
    return {**UNITS, **{n: meta_units.get(n, "?") for n, _ in meta_columns if n not in UNITS}}


def _err_triggers(part, rows) -> list[str | None]:
    """model.validity.err_trigger of every row: its variant's belt and ERR time, the case's err signal."""
    signal = rows.block.err_signal()
    times: dict = {}
    out: list[str | None] = []
    for v, p, e in zip(rows.variant, rows.pos.tolist(), rows.error):
        if v.belt != "err" or e is not None:
            out.append(None)
            continue
        if v not in times:
            times[v] = part.settings.config(v).err.activation_time
        out.append(err_trigger(v.belt, times[v], bool(signal[p])))
    return out


def results_table(part, rows, summaries: np.ndarray):
    """The partition's rows (plan.Rows) and their summaries (R, N_SUMMARY) as a Table."""
    import pyarrow as pa

    sch = schema(part.meta_columns)
    block, pos = rows.block, rows.pos
    n = len(pos)
    ids = block.ids
    cols: dict[str, Any] = {
        "case_index": part.start + pos,
        "case_id": [ids[p] for p in pos.tolist()],
        "parameter_set": [v.parameter_set for v in rows.variant],
        "occupant": [v.occupant for v in rows.variant],
        "belt": [v.belt for v in rows.variant],
        "drive": [v.drive for v in rows.variant],
        "variant": [v.label for v in rows.variant],
        "model": [part.settings.model] * n,
        "crash_time": block.crash_time[pos],
        "n_samples": rows.n_samples,
    }
    failed = np.array([e is not None for e in rows.error], dtype=bool)
    for k, name in enumerate(SUMMARY_FIELDS):
        if k == Summary.DIVERGED:
            cols[name] = pa.array(summaries[:, k] == 1.0, mask=failed)
        else:
            cols[name] = summaries[:, k]
    at_impact = summaries[:, Summary.HEAD_XY_CRASH]
    known = np.isfinite(at_impact)
    cols["head_excursion"] = np.where(known, at_impact, summaries[:, Summary.HEAD_XY_PEAK])
    cols["excursion_basis"] = [None if f else ("impact" if k else "peak") for f, k in zip(failed, known)]
    cols["err_trigger"] = _err_triggers(part, rows)
    cols["error"] = list(rows.error)
    for name, kind in part.meta_columns:
        if name in cols:
            continue
        values = block.meta.get(name)
        default = math.nan if kind == "float" else None
        cols[name] = [default] * n if values is None else [default if (v := values[p]) is None else v
                                                          for p in pos.tolist()]
    return pa.table({f.name: pa.array(cols[f.name], type=f.type) for f in sch}, schema=sch)


@contextmanager
def atomic_binary(path: Path) -> Iterator[IO[bytes]]:
    """A binary stream whose file replaces `path` only when the block succeeds (outputs.AtomicFile)."""
    with atomic_output(path, binary=True) as fh:
        yield fh


def partition_path(out_dir: Path, k: int) -> Path:
    return Path(out_dir) / "partitions" / f"part-{k:05d}.parquet"


def write_partition(out_dir: Path, k: int, table) -> Path:
    import pyarrow.parquet as pq

    path = partition_path(out_dir, k)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_binary(path) as fh:
        # a CRC per page: damage inside the data is found on reading, not only a broken footer
        pq.write_table(table, fh, write_page_checksum=True)
    return path


def read_partition(path: Path, expected_schema):
    """A partition file's table, every page checksum verified (pyarrow raises on any damage)."""
    import pyarrow.parquet as pq

    return pq.read_table(path, schema=expected_schema, page_checksum_verification=True)


def partition_done(out_dir: Path, k: int, expected_schema) -> bool:
    """A finished partition: the file exists, its footer has the expected schema and every page reads."""
    import pyarrow.parquet as pq

    path = partition_path(out_dir, k)
    if not path.is_file():
        return False
    try:
        if not pq.read_schema(path).equals(expected_schema):
            return False
        read_partition(path, expected_schema)
    except Exception:  # a foreign or damaged file (pyarrow raises several types) is redone, not trusted
        return False
    return True


class Totals:
    """Running counts and the excursions for the summary, fed partition by partition.

    population: the key columns of a population sweep's manoeuvre cases (PopulationTotals), or None."""

    def __init__(self, threshold: float, population: tuple[str, ...] | None = None) -> None:
        self.threshold = threshold
        self.population = None if population is None else PopulationTotals(population, threshold)
        self.rows = 0
        self.failed_cases: set[str] = set()
        self.diverged = 0
        self.flagged = 0
        self.excursions: list[np.ndarray] = []
        self.basis = {"impact": 0, "peak": 0}
        self.seen: dict[str, set[str]] = {k: set() for k in VARIANT_COLUMNS}  # the values the rows ran with
        self.err_never_fired = 0  # belt=err rows with nothing to trigger the ERR

    def add(self, table) -> None:
        self.rows += table.num_rows
        for k in VARIANT_COLUMNS:
            self.seen[k].update(table.column(k).unique().to_pylist())
        self.err_never_fired += table.column("err_trigger").to_pylist().count("none")
        err = table.column("error").to_pylist()
        ids = table.column("case_id").to_pylist()
        self.failed_cases.update(i for i, e in zip(ids, err) if e is not None)
        div = table.column("diverged").to_numpy(zero_copy_only=False)
        self.diverged += int(np.sum(div == True))  # noqa: E712 (nullable column: None is neither)
        exc = table.column("head_excursion").to_numpy(zero_copy_only=False)
        exc = exc[np.isfinite(exc)]
        self.excursions.append(exc)
        self.flagged += int(np.sum(exc > self.threshold))
        for b in table.column("excursion_basis").to_pylist():
            if b in self.basis:
                self.basis[b] += 1
        if self.population is not None:
            self.population.add(table)


# a design's occupant factors (sweep/_occupants.py): the population; every other column of a row is its case
OCCUPANT_COLUMNS = BODY_FACTORS  # who sits there: not a grouping column of the population summary
POPULATION_FILE = "population.csv"
POPULATION_COLUMNS = ("first_case_id", "runs", "failed", "head_excursion_p5", "head_excursion_p50",
                      "head_excursion_p95", "share_above_threshold")


def population_keys(sch) -> tuple[str, ...] | None:
    """What makes a manoeuvre case of a population sweep: the variant, the crash time and every design
    column that is not an occupant factor; None when the table has no occupant column."""
    meta = [n for n in sch.names if n not in {f.name for f in schema(())}]
    if not set(meta) & set(OCCUPANT_COLUMNS):
        return None
    return (*VARIANT_COLUMNS, "crash_time", *(n for n in meta if n not in OCCUPANT_COLUMNS))


class PopulationTotals:
    """Head excursions grouped by manoeuvre case (the rows that differ only in the occupant)."""

    def __init__(self, keys: tuple[str, ...], threshold: float) -> None:
        self.keys = keys
        self.threshold = threshold
        self.groups: dict[tuple, list] = {}  # key -> [first case id, excursions]

    def add(self, table) -> None:
        cols = [[None if isinstance(v, float) and math.isnan(v) else v for v in table.column(k).to_pylist()]
                for k in self.keys]
        ids = table.column("case_id").to_pylist()
        exc = table.column("head_excursion").to_numpy(zero_copy_only=False)
        for i, key in enumerate(zip(*cols)):
            group = self.groups.get(key)
            if group is None:
                group = self.groups[key] = [ids[i], []]
            group[1].append(exc[i])

    def rows(self) -> list[dict[str, Any]]:
        """One row per manoeuvre case, in order of its first case: the keys, then POPULATION_COLUMNS
        (P5 / P50 / P95: numpy.quantile, linear; the share of the runs that ran above the threshold).
        Cases with as many runs are reduced in one numpy call."""
        groups = list(self.groups.items())
        finite = []
        for _, (_, values) in groups:
            exc = np.asarray(values, dtype=float)
            finite.append(exc[np.isfinite(exc)])
        q = np.full((len(groups), 3), math.nan)
        share = np.full(len(groups), math.nan)
        by_size: dict[int, list[int]] = {}
        for g, ok in enumerate(finite):
            by_size.setdefault(len(ok), []).append(g)
        for size, idx in by_size.items():
            if size:
                runs = np.stack([finite[g] for g in idx])
                q[idx] = np.quantile(runs, [0.05, 0.5, 0.95], axis=1).T
                share[idx] = np.mean(runs > self.threshold, axis=1)
        return [{**dict(zip(self.keys, key)), "first_case_id": first, "runs": len(ok),
                 "failed": len(values) - len(ok), "head_excursion_p5": float(q[g, 0]),
                 "head_excursion_p50": float(q[g, 1]), "head_excursion_p95": float(q[g, 2]),
                 "share_above_threshold": float(share[g])}
                for g, ((key, (first, values)), ok) in enumerate(zip(groups, finite))]


def flagged_mask(table, threshold: float) -> np.ndarray:
    exc = table.column("head_excursion").to_numpy(zero_copy_only=False)
    return np.isfinite(exc) & (exc > threshold)


VARIANT_COLUMNS = ("parameter_set", "occupant", "belt", "drive")
FLAGGED_COLUMNS = ("case_index", "case_id", "parameter_set", "variant", "head_excursion", "excursion_basis",
                   "head_xy_peak", "head_xy_peak_time", "head_xy_crash", "crash_time", "diverged", "occupant",
                   "belt", "drive")
METADATA_KEY = b"occupant_ros.sweep"  # results.parquet's schema metadata: the sweep's manifest (JSON)


def flagged_columns(sch) -> list[str]:
    """flagged.csv's columns: FLAGGED_COLUMNS, then the cases' metadata (a design's factors)."""
    fixed = {f.name for f in schema(())}
    return list(FLAGGED_COLUMNS) + [n for n in sch.names if n not in fixed]


def merge(out_dir: Path, n_partitions: int, sch, threshold: float, manifest: Mapping[str, Any] | None = None) \
        -> Totals:
    """results.parquet and flagged.csv from the partition files, in partition order (streamed).
    manifest: what sweep.json says, stored in results.parquet's schema metadata (METADATA_KEY)."""
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq

    out_dir = Path(out_dir)
    totals = Totals(threshold, population_keys(sch))
    flag_names = flagged_columns(sch)
    meta = None if manifest is None else {METADATA_KEY: json.dumps(manifest, sort_keys=True).encode()}
    with atomic_binary(out_dir / "results.parquet") as res_fh, atomic_binary(out_dir / "flagged.csv") as flag_fh:
        writer = pq.ParquetWriter(res_fh, sch.with_metadata(meta) if meta else sch)
        flag_writer = None
        try:
            for k in range(n_partitions):
                path = partition_path(out_dir, k)
                try:
                    table = read_partition(path, sch)
                except Exception as exc:  # damaged after the resume check: name the partition, not an output
                    raise OutputError(f"{path}: damaged partition file ({one_line(exc, QUOTE_LIMIT)}); rerun "
                                     "to recompute it") from None
                writer.write_table(table.replace_schema_metadata(meta))
                totals.add(table)
                flagged = table.filter(flagged_mask(table, threshold)).select(flag_names)
                if flag_writer is None:
                    flag_writer = pacsv.CSVWriter(flag_fh, flagged.schema)
                flag_writer.write_table(flagged)
        finally:
            writer.close()
            if flag_writer is not None:
                flag_writer.close()
    return totals


def write_summary(out_dir: Path, totals: Totals, describe: dict[str, Any], elapsed: float) -> str:
    """summary.txt and the excursion histogram excursions.png; returns the summary text."""
    out_dir = Path(out_dir)
    exc = np.concatenate(totals.excursions) if totals.excursions else np.empty(0)
    ran = {k: ", ".join(sorted(totals.seen[k])) or "-" for k in VARIANT_COLUMNS}
    lines = [
        "occupant sweep summary",
        f"cases: {describe['cases']}",
        *([f"swept: {describe['swept']}"] if describe.get("swept") else []),
        f"model: {describe['model']}, parameter sets: {ran['parameter_set']}, occupants: {ran['occupant']}, "
        f"belts: {ran['belt']}, drives: {ran['drive']}",
        f"rows (case x set x variant): {totals.rows}",
        f"failed cases: {len(totals.failed_cases)}",
        f"diverged runs: {totals.diverged}",
        f"head excursion (horizontal; at impact where a crash time is given, else peak): "
        f"{totals.basis['impact']} at impact, {totals.basis['peak']} peak",
    ]
    if len(exc):
        q = np.quantile(exc, [0.0, 0.5, 0.9, 0.99, 1.0])
        lines.append("  min / median / p90 / p99 / max [m]: " + " / ".join(f"{v:.4f}" for v in q))
    lines.append(f"flagged (> {totals.threshold:g} m): {totals.flagged} rows (flagged.csv)")
    if totals.population is not None:
        lines += _population_summary(out_dir, totals.population)
    if totals.err_never_fired:
        lines.append(f"warning: {totals.err_never_fired} belt=err rows had no ERR trigger (no err signal in the "
                     "case, no err.activation_time): the ERR never fired, they equal the standard belt")
    lines.append(f"wall time of this run: {elapsed:.1f} s")
    text = "\n".join(lines) + "\n"
    write_text_atomic(out_dir / "summary.txt", text)
    _histogram(out_dir / "excursions.png", exc, totals.threshold)
    return text


SUMMARY_POPULATION_LINES = 20  # manoeuvre cases listed in summary.txt (all of them in population.csv)


def _population_summary(out_dir: Path, pop: PopulationTotals) -> list[str]:
    """population.csv, and the summary's lines: the share of the population above the threshold,
    and P5 / P50 / P95 of the head excursion per manoeuvre case."""
    rows = pop.rows()
    names = [*pop.keys, *POPULATION_COLUMNS]
    with atomic_output(out_dir / POPULATION_FILE) as fh:
        fh.write(",".join(names) + "\n")
        for r in rows:
            fh.write(",".join(_csv_cell(r[n]) for n in names) + "\n")
    runs = sum(r["runs"] for r in rows)
    above = sum(r["share_above_threshold"] * r["runs"] for r in rows if r["runs"])
    sizes = sorted({r["runs"] for r in rows})
    lines = [f"population: {len(rows)} manoeuvre cases (rows differing only in the occupant), "
             f"{sizes[0] if sizes else 0}-{sizes[-1] if sizes else 0} occupants each ({POPULATION_FILE})",
             f"  share of the population above {pop.threshold:g} m: "
             f"{100.0 * above / runs if runs else math.nan:.1f} % of {runs} runs"]
    shown = rows
    if len(rows) > SUMMARY_POPULATION_LINES:
        def largest(r: dict[str, Any]) -> tuple[float, float]:  # NaN (no run) last
            s, p95 = r["share_above_threshold"], r["head_excursion_p95"]
            return (-s if s == s else 1.0, -p95 if p95 == p95 else 1.0)

        shown = sorted(rows, key=largest)
        shown = shown[:SUMMARY_POPULATION_LINES // 2]
        lines.append(f"  the {len(shown)} cases with the largest share above the threshold:")
    lines.append(f"  head excursion P5 / P50 / P95 [m], share above {pop.threshold:g} m, per manoeuvre case:")
    varied = [k for k in pop.keys if len({r[k] for r in rows}) > 1]
    for r in shown:
        what = ", ".join(f"{k} {_csv_cell(r[k])}" for k in varied)
        lines.append(f"    {r['first_case_id']}{' (' + what + ')' if what else ''}: "
                     f"{r['head_excursion_p5']:.4f} / {r['head_excursion_p50']:.4f} / {r['head_excursion_p95']:.4f}, "
                     f"{100.0 * r['share_above_threshold']:.1f} % of {r['runs']}")
    return lines


def _csv_cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    text = str(v)
    return '"' + text.replace('"', '""') + '"' if any(c in text for c in ',"\n') else text


def _histogram(path: Path, exc: np.ndarray, threshold: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4), dpi=100)
    if len(exc):
        top = max(float(exc.max()), threshold) * 1.05
        ax.hist(exc * 1e3, bins=np.linspace(0.0, top * 1e3, 61), color="#4c72b0")
    ax.axvline(threshold * 1e3, color="#c44e52", linestyle="--", label=f"threshold {threshold * 1e3:g} mm")
    ax.set_xlabel("head excursion [mm] (at impact where known, else peak)")
    ax.set_ylabel("runs")
    ax.set_title(f"{len(exc)} runs, {int(np.sum(exc > threshold))} above the threshold")
    ax.legend()
    fig.tight_layout()
    with atomic_binary(path) as fh:
        fig.savefig(fh, format="png")
    plt.close(fig)
