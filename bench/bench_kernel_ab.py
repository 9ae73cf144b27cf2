"""The compiled sample loop of this tree against another tree's, in one process: same-run ratios.

On a shared machine two bench runs minutes apart differ by more than a kernel change moves
them; this loads the other tree's sample loop (``--base DIR``: a checkout or an export of
another commit, e.g. `git worktree add /tmp/base main`; the module of its occupant_ros/model
that defines `run_lanes_serial`, and what it imports) beside this one, runs the same packed
arrays through both `run_lanes_serial` loops alternately, and prints the CPU time of each
(this thread's, a low quantile of the rounds), their ratio and whether the output rows are
bit for bit the same. Cases: bench_model's 4 s manoeuvre (Verlet and RK4) and the 7-set
double family at 1 kHz from mid-manoeuvre, as bench_forecast runs it.
Usage: python bench/bench_kernel_ab.py --base DIR [--rounds N]
"""

from __future__ import annotations

import argparse
import importlib
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path
from types import ModuleType

import numpy as np

from occupant_ros.config import choose_parameter_sets, load_model_config
from occupant_ros.model import Stepper, _loop
from occupant_ros.model import layout as L
from occupant_ros.model.manoeuvres import combined


def load_loop(tree: Path, scratch: Path) -> ModuleType:
    """The module of another tree that defines run_lanes_serial, in package `_ab_model`: a copy of its
    model directory in scratch, whose modules its relative imports load beside it (the package's
    __init__ is not run). A copy, so that numba neither reads the other tree's cache (compiled under
    that tree's module names) nor writes into it: the other loop compiles here, on the first call."""
    model = scratch / "model"
    shutil.copytree(tree / "occupant_ros" / "model", model, ignore=shutil.ignore_patterns("__pycache__"))
    pkg = ModuleType("_ab_model")
    pkg.__path__ = [str(model)]
    sys.modules["_ab_model"] = pkg
    stem = next(f.stem for f in sorted(model.glob("*.py")) if "\ndef run_lanes_serial(" in f.read_text())
    return importlib.import_module(f"_ab_model.{stem}")


def rows(mod: ModuleType, st: Stepper, s: np.ndarray) -> np.ndarray:
    st.reset()
    out = np.empty((st.n, s.shape[1], L.N_OUT))
    mod.run_lanes_serial(st._x, st._aux, st._p, s, out)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", type=Path, help="the other tree (its occupant_ros/model sample loop is loaded)")
    ap.add_argument("--rounds", type=int, default=40)
    a = ap.parse_args()
    if a.base is None:
        print("bench_kernel_ab.py: no --base tree given: nothing compared")
        return 0  # `make bench` runs every script without arguments
    scratch = tempfile.TemporaryDirectory(prefix="bench_kernel_ab_")
    base = load_loop(a.base.resolve(), Path(scratch.name))
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}; base {a.base}")
    one = np.ascontiguousarray(combined(length=4.0, rate=1000.0)[None])
    family = [load_model_config(model="double", parameter_set=c.name, belt="err")
              for c in choose_parameter_sets("double", family=True)]
    cases = [
        ("4 s manoeuvre, verlet (bench_model)", Stepper(load_model_config(
            belt="err", overrides={"err.activation_time": 0.8})), one),
        ("4 s manoeuvre, rk4", Stepper(load_model_config(
            belt="err", overrides={"err.activation_time": 0.8, "numerics.method": "rk4"})), one),
        ("family of 7, 2.1 s at 1 kHz", Stepper(family),
         np.ascontiguousarray(combined(severity_g=0.5, onset=0.2, duration=2.0, length=2.1)[None])),
    ]
    for name, st, s in cases:
        same = np.array_equal(rows(_loop, st, s), rows(base, st, s), equal_nan=True)
        times: dict[str, list[int]] = {"this": [], "base": []}
        for _ in range(a.rounds):
            for label, mod in (("this", _loop), ("base", base)):
                c0 = time.thread_time_ns()
                rows(mod, st, s)
                times[label].append(time.thread_time_ns() - c0)
        q = {k: sorted(v)[len(v) // 5] / 1e6 for k, v in times.items()}  # 20th percentile [ms]
        steps = st.n * s.shape[1]
        print(f"{name}: this {q['this']:.3f} ms ({q['this'] * 1e6 / steps:.0f} ns per lane-sample), "
              f"base {q['base']:.3f} ms, ratio {q['this'] / q['base']:.3f}, outputs bit for bit the same: {same}")
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
