"""`occupant calibrate`: fit both families and the shared restraint to every published target.

Stage 1 calibrates the double-pendulum family together with the restraint
characteristics (the car's belt and the driver's arms are one hardware for
both models); stage 2 calibrates the single-pendulum family's muscles with
that restraint fixed. Both stages score against config/calibration_targets.yaml
(docs/tuning.md). The run starts from a base configuration directory (default:
the thesis-protocol configuration) and writes model.yaml and
parameter_sets.yaml into --output-dir, each atomically and only at the end.
"""

from __future__ import annotations

import argparse
import hashlib
import math
import sys
from pathlib import Path
from typing import Any

from ..config import (
    LOCK_SENSINGS,
    NECK_REFERENCES,
    load_model_config,
    load_parameter_sets,
    parameter_set_values,
    parse_model_yaml,
)
from ..errors import ConfigError, TuningError, quote
from ..loading import parse_yaml, read_text
from ..outputs import check_output_path
from ..paths import config_dir
from ..tuning import SwarmSettings, read_base, search_bounds
from ..tuning.calibrated_files import calibrated_sets_tree, edit_model_yaml, run_stamp, write_calibrated
from ..tuning.calibration import (
    RESTRAINT_BOUNDS,
    RESTRAINT_UNITS,
    SEARCH_DT,
    CalibrationResult,
    Problem,
    belt_table,
    calibrate,
    configured_restraint,
    make_layout,
    start_position,
)
from ..tuning.search import FAMILY_LETTERS, MODEL_PREFIX
from ..tuning.targets import STUDIES, load_targets
from ._options import add_body_option, body_overrides

CALIBRATION_BASE_DIR = "calibration_base"  # under the config directory
OPTION_SOURCE = {
    "neck.reference": "assumed: set by occupant calibrate --neck-reference, chosen before the run, not fitted "
                      "(docs/validation/calibration.md); vehicle = the thesis's spring on theta2 against the vehicle "
                      "(thesis §3.1.1), torso = on (theta2 - theta1) - (theta2_0 - theta1_0) (docs/model.md)",
    "belt.lock_sensing": "assumed: set by occupant calibrate --lock-sensing, chosen before the run, not fitted "
                         "(docs/validation/calibration.md); per_component = thesis §3.1.2 reading, resultant = the "
                         "horizontal acceleration's magnitude (docs/model.md)",
}
CALIBRATED_SOURCE = "calibrated: occupant calibrate against config/calibration_targets.yaml (docs/validation/calibration.md)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--output-dir", type=Path, required=True, metavar="DIR",
                   help="directory to write model.yaml and parameter_sets.yaml into (config/ ships them)")
    p.add_argument("--from", dest="base_dir", type=Path, default=None, metavar="DIR",
                   help="base configuration (model.yaml, parameter_sets.yaml) to start from "
                        f"(default: the config directory's {CALIBRATION_BASE_DIR}/)")
    p.add_argument("--targets", type=Path, default=None, metavar="TARGETS.yaml",
                   help="calibration targets (default: config/calibration_targets.yaml)")
    p.add_argument("--exclude-study", choices=STUDIES, default=None,
                   help="leave this study's figures and recordings out (cross-validation)")
    add_body_option(p, note=": the figures and recordings are evaluated on it; the calibrated values stay "
                            "those of the reference body, scaled to the preset (docs/model.md, Occupant size)")
    p.add_argument("--neck-reference", choices=NECK_REFERENCES, default=None,
                   help="neck spring reference for the run and the written model.yaml (default: the base's)")
    p.add_argument("--lock-sensing", choices=LOCK_SENSINGS, default=None,
                   help="retractor lock sensing for the run and the written model.yaml (default: the base's)")
    p.add_argument("--particles", type=int, default=20, help="swarm size (default %(default)s)")
    p.add_argument("--iterations", type=int, default=30,
                   help="swarm evaluations incl. the initial one, per stage (default %(default)s)")
    p.add_argument("--seed", type=int, default=0, help="random seed; same seed -> same result (default %(default)s)")


def _check_dir(option: str, path: Path) -> None:
    if not path.is_dir():
        raise TuningError(f"{option} {path}: not a directory")


def run(args: argparse.Namespace) -> int:
    settings = _swarm_settings(args.particles, args.iterations)
    out = Path(args.output_dir)
    _check_dir("--output-dir", out)
    base = Path(args.base_dir) if args.base_dir is not None else config_dir() / CALIBRATION_BASE_DIR
    _check_dir("--from", base)
    targets = load_targets(args.targets)
    model_path, sets_path = base / "model.yaml", base / "parameter_sets.yaml"
    inputs = [model_path, sets_path, *([targets.path] if targets.path else [])]
    for name in ("model.yaml", "parameter_sets.yaml"):
        check_output_path(out / name, inputs)  # --output-dir equal to --from would replace the base
    if args.exclude_study is not None:
        targets = targets.without_study(args.exclude_study)
        _log(f"leaving out {args.exclude_study}: {len(targets.figures)} figures, {len(targets.traces)} recordings")
    model_text = read_text(model_path, error=ConfigError)
    parse_model_yaml(parse_yaml(model_text, str(model_path), ConfigError))
    base_tree = read_base(sets_path)
    base_config = load_model_config("double", model_yaml=model_path, parameter_sets_yaml=sets_path)
    # the body is what the figures are evaluated on, not a model option written to model.yaml
    body = body_overrides(args)
    options = _model_options(args)
    results = _calibrate_stages(targets, model_path, sets_path, base_tree, base_config, {**body, **options},
                                settings, args.seed)
    new_model_text = edit_model_yaml(model_text, _model_leaves(base_config, results["double"].restraint, options))
    sets = {model: {name: {k: _rounded(v, search_bounds(base_tree, model)[k]) for k, v in values.items()}
                    for name, values in zip(_set_names(model, res), res.sets)}
            for model, res in results.items()}
    provenance = _provenance(args, targets, base, options, settings, results)
    tree = calibrated_sets_tree(base_tree, sets, provenance)
    write_calibrated(out / "model.yaml", new_model_text, out / "parameter_sets.yaml", tree, inputs)
    _log(f"wrote {out / 'model.yaml'} and {out / 'parameter_sets.yaml'} "
         f"({', '.join(n for fam in sets.values() for n in fam)})")
    return 0


def _log(msg: str) -> None:
    print(f"occupant calibrate: {msg}", file=sys.stderr, flush=True)


def _swarm_settings(particles: Any, iterations: Any) -> SwarmSettings:
    if isinstance(particles, bool) or not isinstance(particles, int) or particles < 2:
        raise TuningError(f"--particles must be at least 2, got {quote(particles)}")
    if isinstance(iterations, bool) or not isinstance(iterations, int) or iterations < 1:
        raise TuningError(f"--iterations must be at least 1, got {quote(iterations)}")
    return SwarmSettings(particles=particles, iterations=iterations)


def _model_options(args: argparse.Namespace) -> dict[str, str]:
    """The model.yaml options the command line chooses for the run and the written file."""
    options = {}
    if args.neck_reference is not None:
        options["neck.reference"] = args.neck_reference
    if args.lock_sensing is not None:
        options["belt.lock_sensing"] = args.lock_sensing
    return options


def _calibrate_stages(targets, model_path: Path, sets_path: Path, base_tree: dict[str, Any], base_config,
                      overrides: dict[str, Any], settings: SwarmSettings, seed: int) -> dict[str, CalibrationResult]:
    """Stage 1 (double: family + restraint), then stage 2 (single: family, stage 1's restraint fixed)."""
    shipped = load_parameter_sets(sets_path)
    base_restraint = configured_restraint(base_config)
    if math.isnan(base_restraint["chest_stiffness"]):  # a table that is not derived: start mid-range
        base_restraint["chest_stiffness"] = sum(RESTRAINT_BOUNDS["chest_stiffness"]) / 2.0
    results: dict[str, CalibrationResult] = {}
    fixed = None
    for model in ("double", "single"):
        # the problem's configurations take the base directory's model.yaml (restraint shape, geometry)
        problem = Problem(targets, model, model_yaml=model_path, model_overrides=overrides, dt=SEARCH_DT)
        bounds = search_bounds(base_tree, model)
        layout = make_layout(model, bounds, problem.base_config, fixed)
        fam = list(shipped[model].values())
        start = start_position(layout, base_restraint, parameter_set_values(model, fam[0]),
                               parameter_set_values(model, fam[-1]))
        res = calibrate(problem, bounds, settings, seed, start=start, fixed_restraint=fixed, log=_log)
        results[model] = res
        fixed = res.restraint
        _log(f"{model}: objective {res.value:.4f} (start {res.initial_value:.4f}) in {res.seconds:.1f} s; "
             + ", ".join(f"{k} {v:.4g} {RESTRAINT_UNITS[k]}" for k, v in res.restraint.items()))
    return results


def _model_leaves(base_config, r: dict[str, float], options: dict[str, str]) -> dict[str, tuple[Any, str]]:
    """The model.yaml leaves the run writes: the calibrated restraint r (with the belt table derived
    from its chest stiffness) and the chosen options, each with its source."""
    elongation, force = belt_table(base_config, r["chest_stiffness"])
    derived = (f"{CALIBRATED_SOURCE}: the chest under the belt at {r['chest_stiffness'] / 1000:.4g} N/mm, "
               f"within the 10-25 N/mm of quasi-static belt loading; the table derived from it (docs/model.md, "
               f"Belt characteristic): webbing 7 % strain at 11.1 kN over the belt path plus 0.8 m to the "
               f"retractor, in series with the chest")
    leaves = {
        "belt.force_elongation.elongation": (elongation, derived),
        "belt.force_elongation.force": (force, derived),
        "belt.film_spool_slack": (r["film_spool_slack"], CALIBRATED_SOURCE),
        "arms.stiffness": (r["arms_stiffness"], CALIBRATED_SOURCE),
        "arms.damping": (r["arms_damping"], CALIBRATED_SOURCE),
        "arms.force_limit": (r["arms_force_limit"], CALIBRATED_SOURCE),
        "muscles.torso_torque_limit": (r["torso_torque_limit"], CALIBRATED_SOURCE),
    }
    for key, value in options.items():
        leaves[key] = (value, OPTION_SOURCE[key])
    return leaves


def _set_names(model: str, res: CalibrationResult) -> list[str]:
    return [f"{MODEL_PREFIX[model]}{FAMILY_LETTERS[j]}" for j in range(len(res.sets))]


def _provenance(args: argparse.Namespace, targets, base: Path, options: dict[str, str], settings: SwarmSettings,
                results: dict[str, CalibrationResult]) -> dict[str, Any]:
    """Per model, what the calibrated sets came from: the run, the targets, the search and its result."""
    stamp = run_stamp()
    digest = hashlib.sha256(targets.path.read_bytes()).hexdigest() if targets.path else None
    provenance: dict[str, Any] = {}
    for model, res in results.items():
        provenance[model] = {
            **stamp,
            "targets": {"file": targets.path.name if targets.path else None, "sha256": digest,
                        "excluded_study": args.exclude_study},
            "base": f"{base.name}/ (model.yaml, parameter_sets.yaml)",
            "model_options": dict(options) or "as in the base",
            "body": args.body or "the reference body",
            "family": "set j = A^(1 - j/6) G^(j/6) per muscle parameter; set j follows corridor fraction j/6",
            "stage": "1: family + restraint" if model == "double" else "2: family, restraint of stage 1 fixed",
            "seed": args.seed,
            "swarm": {"particles": settings.particles, "iterations": settings.iterations,
                      "c1": settings.c1, "c2": settings.c2, "chi": round(settings.chi, 6),
                      "vmax_fraction_of_range": settings.vmax_fraction,
                      "search_bounds": {**{k: [float(a), float(b)] for k, (a, b) in
                                           zip(res.layout.names, zip(res.layout.lower, res.layout.upper))}}},
            "restraint": {k: round(v, 6) for k, v in res.restraint.items()},
            "restraint_units": dict(RESTRAINT_UNITS),
            "objective": round(res.value, 6),
            "initial_objective": round(res.initial_value, 6),
            "family_figures": {k: round(float(v[0]), 5) for k, v in res.score.figures.items()},
            "wall_time_s": round(res.seconds, 1),
            "reference_note": "published figures (calibration_targets.yaml) and reconstructed recordings (bags/)",
        }
    return provenance


def _rounded(v: float, bound: tuple[float, float]) -> float:
    return min(max(float(f"{v:.6g}"), bound[0]), bound[1])

