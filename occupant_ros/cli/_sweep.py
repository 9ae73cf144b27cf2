"""`occupant sweep`: screen many cases; one summary row per case x parameter set x variant.

Exit codes: 0 done; 2 bad options, design or cases path (before any work);
3 done, but some cases failed (each recorded with its reason in results.parquet).
"""

from __future__ import annotations

import argparse
import hashlib
import math
import re
import sys
import time
from pathlib import Path

from ..config import BELTS, DEFAULT_BELT, DEFAULT_DRIVE, DEFAULT_OCCUPANT, DRIVES, OCCUPANTS
from ..errors import InputError
from ..outputs import atomic_output
from ._csvio import OUTPUT_COLUMNS, read_samples, write_rows
from ._options import add_model_option, add_override_option, add_parameter_sets_option, overrides_from_args


def add_arguments(p: argparse.ArgumentParser) -> None:
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--cases", type=Path, metavar="CASES",
                     help="a directory of case CSVs (occupant simulate's input format, id = file name), or one "
                          ".parquet/.csv table in long form: case_id, t, ax, ay, yaw_rate, optional yaw_acc, err")
    src.add_argument("--design", type=Path, metavar="DESIGN.yaml",
                     help="generate the cases from the built-in manoeuvres (docs/sweep.md)")
    p.add_argument("--case-table", type=Path, metavar="FILE",
                   help="per-case table (.parquet/.csv): case_id, optional crash_time [s], parameter_set, "
                        "occupant, belt, drive, the occupant's body, sex, stature, mass, bmi, back_angle "
                        "(as a design's factors); other columns are copied into the results")
    p.add_argument("--output", type=Path, required=True, metavar="OUT_DIR",
                   help="results directory; rerunning with the same one resumes")
    g = p.add_argument_group("model")
    add_model_option(g)
    add_parameter_sets_option(g, note="; the --parameter-set names and a design's or case table's "
                                      "parameter_set values are its sets")
    sets = g.add_mutually_exclusive_group()
    sets.add_argument("--parameter-set", nargs="+", metavar="NAME", default=None,
                      help="parameter sets to run every case with (default: the model's middle set)")
    sets.add_argument("--family", action="store_true", help="every parameter set of the model")
    g.add_argument("--occupant", nargs="+", choices=OCCUPANTS, default=[DEFAULT_OCCUPANT],
                   help="occupants (variants; default: %(default)s)")
    g.add_argument("--belt", nargs="+", choices=BELTS, default=[DEFAULT_BELT], help="belts (default: %(default)s)")
    g.add_argument("--drive", nargs="+", choices=DRIVES, default=[DEFAULT_DRIVE], help="drives (default: %(default)s)")
    add_override_option(g, note=" (applies to every run)")
    p.add_argument("--threshold", type=float, default=0.15,
                   help="flag runs whose head excursion exceeds this [m] (default: %(default)s)")
    run = p.add_mutually_exclusive_group()
    run.add_argument("--workers", type=int, metavar="N", help="start a local Dask cluster of N worker processes")
    run.add_argument("--scheduler", metavar="ADDRESS", help="use a running Dask scheduler, e.g. tcp://HOST:8786")
    p.add_argument("--partition-size", type=int, default=500, metavar="CASES",
                   help="cases per partition file (default: %(default)s)")
    p.add_argument("--keep-trajectories", choices=("flagged",), default=None,
                   help="also write the full trajectories of the flagged runs to OUT_DIR/trajectories/")
    p.add_argument("--progress-interval", type=float, default=10.0, metavar="S",
                   help="seconds between progress lines when not on a terminal (default: %(default)s)")


def run(args: argparse.Namespace) -> int:
    started = time.perf_counter()  # the reported wall time counts from here: a compile is part of it
    from .. import sweep

    if not math.isfinite(args.threshold) or args.threshold < 0:
        raise InputError("--threshold must be a finite, non-negative length [m]")
    if args.workers is not None and args.workers < 1:
        raise InputError("--workers must be at least 1")
    if args.partition_size < 1:
        raise InputError("--partition-size must be at least 1")
    if not math.isfinite(args.progress_interval) or args.progress_interval < 0:
        raise InputError("--progress-interval must be a non-negative number of seconds")
    # everything that can be wrong with the inputs is found here, before any work starts
    if args.design is not None:
        if args.case_table is not None:
            raise InputError("--case-table goes with --cases; a design sets per-case values itself")
        design = sweep.load_design(args.design)
        source = sweep.DesignSource(design, name=f"design {args.design}",
                                    sha256=hashlib.sha256(args.design.read_bytes()).hexdigest())
    else:
        source = sweep.open_cases(args.cases, read_samples, args.case_table)
    settings = sweep.make_settings(args.model, args.parameter_set, args.family, args.occupant, args.belt,
                                   args.drive, overrides_from_args(args), args.parameter_sets)
    if isinstance(source, sweep.DesignSource):
        for name in sorted({str(v) for v in source.design.values("parameter_set")}):
            problem = settings.problem(sweep.Variant(name, settings.occupants[0], settings.belts[0],
                                                     settings.drives[0]))
            if problem:
                raise InputError(f"{args.design}: {problem}")
        _refuse_err_without_trigger(args.design, source.design, settings)
        sweep.check_occupants(args.design, source.design, settings)
    elif args.case_table is not None:
        sweep.check_table_occupants(args.case_table, source.table, settings)
    plan = sweep.Plan(source, settings, args.partition_size, command=["occupant", *getattr(args, "argv", [])])
    progress = sweep.Progress(plan.n_cases, sys.stderr, interval=args.progress_interval)
    outcome = sweep.execute(plan, args.output, threshold=args.threshold, workers=args.workers,
                            scheduler=args.scheduler, progress=progress, started=started)
    if outcome.skipped:
        print(f"occupant sweep: resumed: {outcome.skipped} of {plan.n_partitions} partitions were already done",
              file=sys.stderr)
    if args.keep_trajectories == "flagged":
        _write_trajectories(plan, args.output, args.threshold)
    print(outcome.summary, end="")
    if outcome.totals.err_never_fired:
        print(f"occupant sweep: warning: {outcome.totals.err_never_fired} belt=err rows had no ERR trigger (no err "
              "signal in the case, no err.activation_time): the ERR never fired", file=sys.stderr)
    if outcome.failed:
        print(f"occupant sweep: {outcome.failed} case(s) failed; their reasons are in the 'error' column of "
              f"{args.output / 'results.parquet'}", file=sys.stderr)
        return 3
    return 0


def _refuse_err_without_trigger(path: Path, design, settings) -> None:
    """A design whose belt=err runs have nothing to fire the ERR (no err_time factor, no
    err.activation_time) would only repeat the standard belt: refused, as simulate warns."""
    from .. import sweep
    from ..model.validity import err_trigger

    has_signal = "err_time" in design.names
    belts = set(settings.belts) | {str(v) for v in design.values("belt")}
    if "err" not in belts or has_signal:
        return
    configs = [settings.config(sweep.Variant(s, settings.occupants[0], "err", settings.drives[0]))
               for s in settings.parameter_sets]
    if any(err_trigger(c.belt_kind, c.err.activation_time, has_signal) == "none" for c in configs):
        raise InputError(f"{path}: belt err, but the design has no err_time factor and err.activation_time is not set: "
                         "the ERR would never fire (add err_time, or --set err.activation_time=SECONDS)")


def _write_trajectories(plan, out_dir: Path, threshold: float) -> None:
    import pyarrow.csv as pacsv

    from .. import sweep

    flagged = pacsv.read_csv(out_dir / "flagged.csv").to_pylist() if (out_dir / "flagged.csv").stat().st_size else []
    if not flagged:
        return
    import pyarrow.parquet as pq

    results = pq.read_table(out_dir / "results.parquet", columns=["case_index", "case_id", "parameter_set",
                                                                   "occupant", "belt", "drive", "variant"])
    keys = {(int(r["case_index"]), r["parameter_set"], r["variant"]) for r in flagged}
    rows = [r for r in results.to_pylist() if (r["case_index"], r["parameter_set"], r["variant"]) in keys]
    folder = out_dir / "trajectories"
    folder.mkdir(exist_ok=True)
    for row, res in sweep.trajectories(plan, rows):
        name = "__".join(_safe(x) for x in (row["case_id"], row["parameter_set"], row["occupant"], row["belt"],
                                              row["drive"]))
        with atomic_output(folder / f"{name}.csv") as fh:
            fh.write(",".join(OUTPUT_COLUMNS) + "\n")
            write_rows(fh, res)


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]", "_", str(text))
