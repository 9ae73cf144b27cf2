"""`occupant simulate`: run a CSV (or built-in) manoeuvre through the model."""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..model import Sample, Stepper
from ..model.manoeuvres import GENERATORS
from ..model.validity import err_trigger
from ..outputs import atomic_output, check_output_path
from ._csvio import OUTPUT_COLUMNS, read_samples, write_rows
from ._options import add_model_options, config_from_args


def add_arguments(p: argparse.ArgumentParser) -> None:
    src = p.add_mutually_exclusive_group()
    src.add_argument("--input", type=Path, metavar="IN.csv",
                     help="manoeuvre CSV: t [s], ax, ay [m/s^2], yaw_rate [rad/s], optional yaw_acc, err")
    src.add_argument("--manoeuvre", choices=sorted(GENERATORS), help="use a built-in manoeuvre instead of --input")
    p.add_argument("--output", type=Path, metavar="OUT.csv", help="result CSV (written only if the run succeeds)")
    p.add_argument("--severity", type=float, default=None, help="built-in manoeuvre severity [g]")
    p.add_argument("--onset", type=float, default=1.0, help="built-in manoeuvre onset [s] (default 1.0)")
    p.add_argument("--duration", type=float, default=2.0, help="built-in manoeuvre duration [s] (default 2.0)")
    p.add_argument("--rate", type=float, default=1000.0, help="built-in manoeuvre sample rate [Hz] (default 1000)")
    p.add_argument("--print-config", action="store_true", help="print the resolved configuration and exit")
    add_model_options(p)


def run(args: argparse.Namespace) -> int:
    cfg = config_from_args(args)
    if args.print_config:
        _print_config(cfg)
        return 0
    if args.output is None:
        raise InputError("--output OUT.csv is required (or --print-config)")
    if args.input is None and args.manoeuvre is None:
        raise InputError("give --input IN.csv or --manoeuvre KIND")
    if args.manoeuvre is not None:
        kw = dict(onset=args.onset, duration=args.duration, rate=args.rate, length=args.onset + args.duration + 1.0)
        if args.severity is not None:
            kw["severity_g"] = args.severity
        if not all(math.isfinite(v) and v >= 0 for v in kw.values() if isinstance(v, float)) or args.rate <= 0:
            raise InputError("--onset, --duration, --severity and --rate must be finite and non-negative")
        blocks = iter([GENERATORS[args.manoeuvre](**kw)])
    inputs = [] if args.input is None else [args.input]
    check_output_path(args.output, inputs)  # refused before any work
    stepper = Stepper(cfg)
    if args.input is not None:
        blocks = read_samples(args.input, max_gap=stepper.max_sample_gap)
    err_signal = False
    with atomic_output(args.output, inputs=inputs) as fh:
        fh.write(",".join(OUTPUT_COLUMNS) + "\n")
        for block in blocks:
            err_signal |= bool(np.isfinite(block[:, Sample.ERR]).any())
            res = stepper.run(block)
            if res.diverged.any():
                k = int(np.argmax(res.diverged[0]))
                raise InputError(f"the model diverged at t = {res.t[k]:.4f} s (input beyond the model's validity?)")
            write_rows(fh, res)
    if err_trigger(cfg.belt_kind, cfg.err.activation_time, err_signal) == "none":
        print("occupant simulate: warning: belt=err but no 'err' column and no err.activation_time: "
              "the ERR never fired", file=sys.stderr)
    return 0


def _print_config(cfg) -> None:
    import yaml

    d = asdict(cfg)
    d.pop("source", None)
    print(yaml.safe_dump(d, sort_keys=False).rstrip())
