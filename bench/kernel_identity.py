"""Whether two codes' compiled sample step give the same numbers, bit for bit, over a broad set of cases.

A speed change to the kernel must not move any output: the calibrated validation documents
depend on them. This runs one code (the one on the import path: run it with
``PYTHONPATH=OTHER_TREE`` to take another checkout's) through the cases and saves every
output array to an .npz (``--save FILE``), or compares them with such a file (``--compare
FILE``, exit 1 on any difference; NaN equals NaN, and -0.0 is told from +0.0).

Cases: every parameter set of both families (single and double), passenger and driver, left-
and right-hand drive, standard belt and ERR (by time and by the input signal, on and off),
Verlet and RK4, 1 kHz, 333 Hz and 100 Hz input, the per-component lock sensor, braking, lane
changes and both combined from model/manoeuvres.py (with the yaw acceleration given or
derived), a diverging case, batches (serial and parallel loops), the live path
(Stepper.step_rows per sample), Stepper.summarize and Stepper.forecast (from several states, every
profile kind, collision times, forecast steps and variants; `--forecasts-only` runs just these).
Usage: python bench/kernel_identity.py [--forecasts-only] --save FILE | --compare FILE
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np

import occupant_ros
from occupant_ros.config import choose_parameter_sets, load_model_config
from occupant_ros.model import Profile, Stepper
from occupant_ros.model import layout as L
from occupant_ros.model._forecast import VARIANTS
from occupant_ros.model.manoeuvres import braking, combined, lane_change


def _inputs(rate: float) -> dict[str, np.ndarray]:
    """Manoeuvres at one input rate: braking, lane changes and combined, with the yaw acceleration derived
    (NaN, as the manoeuvres give it) or given, and one with the ERR switched by the input signal."""
    cases = {
        "braking_1.1g": braking(1.1, onset=0.5, length=3.0, rate=rate),
        "braking_0.3g": braking(0.3, onset=0.5, length=2.5, rate=rate),
        "lane_change_0.5g": lane_change(0.5, onset=0.3, length=3.0, rate=rate),
        "lane_change_0.8g_right": lane_change(0.8, onset=0.3, left_first=False, length=3.0, rate=rate),
        "combined_0.7g": combined(0.7, onset=0.4, length=3.0, rate=rate),
    }
    given = combined(0.5, onset=0.4, length=3.0, rate=rate)
    given[:, L.Sample.YAW_ACC] = np.gradient(given[:, L.Sample.YAW_RATE], given[:, L.Sample.T])
    cases["combined_yaw_acc_given"] = given
    signal = braking(0.9, onset=0.6, length=3.0, rate=rate)
    t = signal[:, L.Sample.T]
    signal[:, L.Sample.ERR] = np.where((t >= 0.4) & (t < 1.9), 1.0, 0.0)
    signal[t < 0.2, L.Sample.ERR] = np.nan  # "not provided" before the signal starts
    cases["braking_err_signal"] = signal
    return cases


def _configs() -> Iterator[tuple[str, list]]:
    """(name, configs): single sets and whole families under the option combinations."""
    for model in ("single", "double"):
        sets = [c.name for c in choose_parameter_sets(model, family=True)]
        for occupant in ("passenger", "driver"):
            for belt in ("standard", "err"):
                for method in ("verlet", "rk4"):
                    over = {"numerics.method": method}
                    if belt == "err":
                        over["err.activation_time"] = 0.7
                    yield (f"{model}_{occupant}_{belt}_{method}_family",
                           [load_model_config(model=model, parameter_set=s, occupant=occupant, belt=belt,
                                              overrides=over) for s in sets])
        yield (f"{model}_rhd_driver_err_signal", [load_model_config(model=model, occupant="driver", drive="rhd",
                                                                     belt="err")])
        yield (f"{model}_per_component_lock", [load_model_config(
            model=model, overrides={"belt.lock_sensing": "per_component"})])
        yield (f"{model}_vehicle_neck_no_seat", [load_model_config(
            model=model, overrides={"neck.reference": "vehicle", "seat.enabled": False})])


def _record(out: dict[str, np.ndarray], name: str, rows: np.ndarray) -> None:
    out[name] = np.asarray(rows, dtype=float)


def outputs() -> dict[str, np.ndarray]:
    """Every case's output arrays, by name."""
    res: dict[str, np.ndarray] = {}
    inputs = {rate: _inputs(rate) for rate in (1000.0, 333.0, 100.0)}
    for name, cfgs in _configs():
        st = Stepper(cfgs)
        for rate, cases in inputs.items():
            for case, s in cases.items():
                if rate != 1000.0 and not name.endswith("family"):
                    continue  # the option variants at 1 kHz only
                st.reset()
                _record(res, f"{name}/{rate:g}Hz/{case}", st._advance(s[None]))  # the rows run() reads
    _extras(res, inputs[1000.0])
    return res


def forecast_outputs() -> dict[str, np.ndarray]:
    """The Stepper.forecast cases alone, by name."""
    res: dict[str, np.ndarray] = {}
    fam = Stepper([load_model_config(parameter_set=c.name, belt="err")
                   for c in choose_parameter_sets("double", family=True)])
    _forecasts(res, fam, _inputs(1000.0))
    return res


def _extras(res: dict[str, np.ndarray], cases: dict[str, np.ndarray]) -> None:
    """Divergence, batches, the live path, summaries and forecasts."""
    cfg = load_model_config(belt="err", overrides={"err.activation_time": 0.8})
    severe = braking(100.0, onset=0.2, rise=0.05, length=1.0)  # diverges: NaN rows after the flag
    for over in ({}, {"numerics.max_rate": 5.0}):
        cfg_d = load_model_config(belt="err", overrides={"err.activation_time": 0.8, **over})
        _record(res, f"diverging/100g{'_max_rate' if over else ''}", Stepper(cfg_d)._advance(severe[None]))
    # batches: one config repeated (the parallel loop from Stepper's threshold on), different inputs per lane
    batch = np.stack([braking(g, onset=0.3, length=2.0) for g in np.linspace(0.2, 1.2, 40)])
    for lanes in (4, 40):
        bs = Stepper(cfg, lanes=lanes)
        _record(res, f"batch/{lanes}_lanes", bs._advance(np.ascontiguousarray(batch[:lanes])))
    # the live path: one sample at a time through step_rows, after a run's first half
    fam = Stepper([load_model_config(parameter_set=c.name, belt="err")
                   for c in choose_parameter_sets("double", family=True)])
    s = cases["combined_0.7g"]
    live = np.empty((len(s), fam.n, L.N_OUT))
    for k, row in enumerate(s):
        live[k] = fam.step_rows(*row.tolist())
    _record(res, "live/step_rows_family", live)
    # summaries: runs sharing rows, several lanes, crash times inside and outside, serial and parallel
    runs = np.concatenate([cases["braking_1.1g"], cases["combined_0.7g"], cases["lane_change_0.5g"]])
    n1, n2 = len(cases["braking_1.1g"]), len(cases["combined_0.7g"])
    bounds = np.array([[0, n1], [n1, n1 + n2], [n1 + n2, len(runs)], [0, n1], [n1, n1 + n2]])
    lane = np.array([0, 3, 6, 2, 5])
    crash = np.array([1.2, np.nan, 2.0, 0.0005, 1.7005])
    for parallel in (False, True):
        _record(res, f"summarize/parallel_{parallel}", fam.summarize(runs, bounds, lane, crash, parallel=parallel))
    _forecasts(res, fam, cases)


FORECAST_FIELDS = ("head", "t1", "chest", "belt_force", "locked", "head_peak", "head_peak_time", "t1_peak",
                   "t1_peak_time", "chest_peak", "chest_peak_time", "belt_force_peak", "belt_force_peak_time",
                   "lock_time", "diverged", "samples")


def _forecasts(res: dict[str, np.ndarray], fam: Stepper, cases: dict[str, np.ndarray]) -> None:
    """Stepper.forecast of a family and of one set from several states (before the manoeuvre, braking,
    the belt locked, a lane change), every profile kind, collision times from one step to the horizon,
    the model step and 10 ms forecast samples, both variants and each alone; every field. Also a family
    with the standard belt and lanes of both belts."""
    one = Stepper(load_model_config(model="single", belt="err", overrides={"err.activation_time": 0.9}))
    sets = [c.name for c in choose_parameter_sets("double", family=True)]
    standard = Stepper([load_model_config(parameter_set=s) for s in sets])  # no ERR: the ERR input unread
    mixed = Stepper([load_model_config(parameter_set=sets[0], belt=b) for b in ("standard", "err", "standard")])
    profiles = [Profile.hold(), Profile.ramp(9.0, 30.0), Profile.ramp(5.0, 80.0, delay=0.2),
                Profile.series([0.0, 0.5, 1.5], [-2.0, -8.0, -9.0], [0.0, 1.0, -1.0], [0.0, 0.1, -0.05]),
                Profile.series([0.1, 0.4], [-3.0, -6.0], [2.0, 0.5], [0.05, 0.0], yaw_acc=[0.1, -0.2])]
    for sname, st in (("family", fam), ("single", one), ("standard_belt", standard), ("mixed_belts", mixed)):
        for case, stop in (("braking_1.1g", 250), ("braking_1.1g", 700), ("braking_1.1g", 1400),
                           ("lane_change_0.5g", 900), ("combined_0.7g", 1100)):
            st.reset()
            st.run(cases[case][:stop])
            for ttc, step, variants in ((None, None, VARIANTS), (0.9, None, VARIANTS), (0.001, None, ("err",)),
                                        (0.4537, 0.01, VARIANTS), (1.5, 0.01, ("no_err",))):
                f = st.forecast(profiles, 1.5, ttc_s=ttc, step_s=step, variants=variants)
                key = f"forecast/{sname}/{case}@{stop}/ttc_{ttc}_step_{step}_{'+'.join(variants)}"
                res[f"{key}/t"] = np.array([f.t0, f.t_eval, f.horizon])
                for field in FORECAST_FIELDS:
                    _record(res, f"{key}/{field}", getattr(f, field))


def _differences(saved: dict[str, np.ndarray], now: dict[str, np.ndarray]) -> list[str]:
    bad = [f"{k}: only in the saved file" for k in saved.keys() - now.keys()]
    bad += [f"{k}: not in the saved file" for k in now.keys() - saved.keys()]
    for k in sorted(saved.keys() & now.keys()):
        a, b = saved[k], now[k]
        if a.shape != b.shape:
            bad.append(f"{k}: shape {a.shape} against {b.shape}")
        elif not (np.array_equal(a, b, equal_nan=True) and np.array_equal(np.signbit(a), np.signbit(b))):
            d = np.nanmax(np.abs(a - b)) if np.any(np.isfinite(a - b)) else np.nan
            bad.append(f"{k}: {np.sum(~((a == b) | (np.isnan(a) & np.isnan(b))))} values differ (max {d:.3g})")
    return bad


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--save", type=Path, help="write this code's outputs here (.npz)")
    g.add_argument("--compare", type=Path, help="compare this code's outputs with a saved .npz")
    ap.add_argument("--forecasts-only", action="store_true",
                    help="only the Stepper.forecast cases (seconds instead of minutes)")
    a = ap.parse_args()
    print(f"code: {Path(occupant_ros.__file__).parent}")
    now = forecast_outputs() if a.forecasts_only else outputs()
    values = sum(v.size for v in now.values())
    if a.save:
        np.savez_compressed(a.save, **now)
        print(f"saved {len(now)} arrays ({values} values) to {a.save}")
        return 0
    with np.load(a.compare) as f:
        saved = {k: f[k] for k in f.files}
    bad = _differences(saved, now)
    for line in bad:
        print(line)
    print(f"{len(now)} arrays, {values} values: " + (f"{len(bad)} differ" if bad else "bit for bit the same"))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
