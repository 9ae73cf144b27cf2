"""`occupant forecast`: how early the forecast knows the head excursion at impact, and what firing the ERR would do.

At every decision time from the start (default 0.3 s before onset) to impact (default 1.0 s
after onset, or the input's end), the family is forecast under each profile assumption; full
runs of the input say what happened. Writes, into --output DIR: forecast.csv (one row per
decision time, profile and set), err_decisions.csv, forecast.md (both tables, family means)
and forecast.png (error against lead time; predicted against realised ERR benefit).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from ..config import BELTS, DEFAULT_DRIVE, DEFAULT_OCCUPANT, DRIVES, OCCUPANTS, choose_parameter_sets, load_model_config
from ..errors import InputError, OutputError, quote
from ..evaluation.forecasting import ForecastStudy, forecast_study, onset_time
from ..model import Profile, Sample
from ..model.manoeuvres import GENERATORS
from ..outputs import atomic_output, check_output_path
from . import _options as options
from ._csvio import read_samples

# decision times start this long before the onset by default [s]: the ERR must fire about 0.2 s
# before the deceleration to help, so the table covers firing it then
START_BEFORE_ONSET_S = 0.3
# impact this long after the onset by default [s] (drivers who brake start 0.87 s before impact on average)
IMPACT_AFTER_ONSET_S = 1.0
DEFAULT_PROFILES = ("hold", "ramp:9.81:25")
# the most input samples read (10 min at 1 kHz)
MAX_INPUT_SAMPLES = 600_000


def add_arguments(p: argparse.ArgumentParser) -> None:
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--input", type=Path, metavar="IN.csv", help="manoeuvre CSV (as for `occupant simulate`)")
    src.add_argument("--recording", type=Path, metavar="BAG.mcap", help="a recording (docs/recording-convention)")
    src.add_argument("--manoeuvre", choices=sorted(GENERATORS), help="a built-in manoeuvre")
    p.add_argument("--output", type=Path, required=True, metavar="DIR", help="directory for the tables and plot")
    p.add_argument("--severity", type=float, default=None, help="built-in manoeuvre severity [g]")
    p.add_argument("--duration", type=float, default=2.0, help="built-in manoeuvre duration [s] (default 2.0)")
    p.add_argument("--rate", type=float, default=1000.0, help="built-in manoeuvre sample rate [Hz] (default 1000)")
    p.add_argument("--onset", type=float, default=None,
                   help="manoeuvre onset [s]: the built-in's (default 1.0); for a CSV the first sample reaching "
                        "1 m/s^2, for a recording its metadata, unless given")
    p.add_argument("--start", type=float, default=None,
                   help=f"first decision time [s] (default: {START_BEFORE_ONSET_S:g} s before onset)")
    p.add_argument("--impact", type=float, default=None,
                   help=f"impact time [s] (default: {IMPACT_AFTER_ONSET_S:g} s after onset, at most the input's end)")
    p.add_argument("--every", type=float, default=0.05, help="decision interval [s] (default 0.05)")
    p.add_argument("--profile", action="append", default=None, metavar="SPEC",
                   help="profile assumption, repeatable: hold, or ramp:DECEL:JERK[:DELAY] (m/s^2, m/s^3, s) "
                        f"(default: {' and '.join(DEFAULT_PROFILES)})")
    g = p.add_argument_group("model")
    options.add_model_option(g)
    options.add_parameter_sets_option(g)
    options.add_set_options(g, family=True)
    g.add_argument("--occupant", choices=OCCUPANTS, default=DEFAULT_OCCUPANT, help="(default: %(default)s; "
                   "a recording's own applies)")
    g.add_argument("--drive", choices=DRIVES, default=DEFAULT_DRIVE, help="(default: %(default)s)")
    g.add_argument("--belt", choices=BELTS, default="err", help="(default: %(default)s, so that the ERR can fire; "
                   "a recording's own applies)")
    options.add_override_option(g)
    options.add_size_limit_options(p)


def parse_profile(text: str) -> Profile:
    """hold | ramp:DECEL:JERK[:DELAY] as a Profile; InputError otherwise."""
    parts = text.split(":")
    if parts == ["hold"]:
        return Profile.hold()
    if parts[0] == "ramp" and len(parts) in (3, 4):
        try:
            values = [float(v) for v in parts[1:]]
        except ValueError:
            raise InputError(f"--profile {quote(text)}: DECEL, JERK and DELAY must be numbers") from None
        return Profile.ramp(*values)
    raise InputError(f"--profile {quote(text)}: expected hold or ramp:DECEL:JERK[:DELAY]")


def run(args: argparse.Namespace) -> int:
    if args.output.exists() and not args.output.is_dir():
        raise OutputError(f"--output {args.output}: exists and is not a directory")
    _write(args.output, study_from_args(args), [p for p in (args.input, args.recording) if p is not None])
    return 0


def study_from_args(args: argparse.Namespace) -> ForecastStudy:
    """The study the options describe (also for scripts that tabulate several)."""
    profiles = [parse_profile(s) for s in (args.profile or DEFAULT_PROFILES)]
    configs, sets, samples, onset = _inputs(args)
    start = onset - START_BEFORE_ONSET_S if args.start is None else args.start
    t_end = float(samples[-1, Sample.T])
    impact = min(onset + IMPACT_AFTER_ONSET_S, t_end) if args.impact is None else args.impact
    return forecast_study(configs, sets, samples, profiles, start, impact, args.every)


def _inputs(args: argparse.Namespace) -> tuple[list, list[str], np.ndarray, float]:
    """(configs, set labels, samples from time 0, onset [s]) for the chosen input."""
    choices = choose_parameter_sets(args.model, [args.parameter_sets] if args.parameter_sets else None,
                                    args.parameter_set, args.family)
    overrides = options.overrides_from_args(args)
    if args.recording is not None:
        return _recording_inputs(args, choices, overrides)
    configs = [load_model_config(model=args.model, parameter_set=c.name, occupant=args.occupant, belt=args.belt,
                                 drive=args.drive, overrides=overrides, parameter_sets_yaml=c.file) for c in choices]
    labels = [c.label for c in choices]
    if args.manoeuvre is not None:
        onset = 1.0 if args.onset is None else args.onset
        kw = dict(onset=onset, duration=args.duration, rate=args.rate, length=onset + args.duration + 1.0)
        if args.severity is not None:
            kw["severity_g"] = args.severity
        if not all(math.isfinite(v) and v >= 0 for v in kw.values()) or args.rate <= 0:
            raise InputError("--onset, --duration, --severity and --rate must be finite and non-negative")
        if kw["length"] * args.rate > MAX_INPUT_SAMPLES:
            raise InputError(f"the built-in manoeuvre would have more than {MAX_INPUT_SAMPLES} samples")
        return configs, labels, GENERATORS[args.manoeuvre](**kw), onset
    blocks, n = [], 0
    for block in read_samples(args.input, max_gap=min(c.max_sample_gap for c in configs)):
        n += len(block)
        if n > MAX_INPUT_SAMPLES:
            raise InputError(f"{args.input}: more than {MAX_INPUT_SAMPLES} samples")
        blocks.append(block)
    samples = np.concatenate(blocks)
    samples[:, Sample.T] -= samples[0, Sample.T]
    onset = onset_time(samples) if args.onset is None else args.onset
    return configs, labels, samples, onset


def _recording_inputs(args: argparse.Namespace, choices: list, overrides: dict):
    from ..evaluation import recording_configs
    from ..recording import convention as cv
    from ..recording import open_recording, read_vehicle_samples

    with open_recording(args.recording, options.size_limits_from_args(args)) as rec:
        meta = rec.metadata
        has_err = rec.topics().get(cv.ERR_TOPIC) == cv.BOOL_TYPE
        rows = []
        for row in read_vehicle_samples(rec):
            if len(rows) == MAX_INPUT_SAMPLES:
                raise InputError(f"{args.recording}: more than {MAX_INPUT_SAMPLES} samples")
            rows.append(row)
        if not rows:
            raise InputError(f"{args.recording}: {cv.IMU_TOPIC} has no messages")
    configs = recording_configs(meta, args.model, choices, args.drive, overrides, has_err_topic=has_err)
    samples = np.array(rows)
    samples[:, Sample.T] -= samples[0, Sample.T]  # time since the first IMU stamp, as replay and the metadata
    onset = float(meta.onset_s) if args.onset is None else args.onset
    return configs, [c.label for c in choices], samples, onset


# --------------------------------------------------------------------------- outputs
def accuracy_rows(study: ForecastStudy) -> list[list]:
    """forecast.csv rows: decision time, lead time, profile, set, predicted, realised, error [s, m]."""
    rows = []
    for k, t in enumerate(study.decision_times):
        for j, pr in enumerate(study.profiles):
            for i, name in enumerate(study.sets):
                rows.append([t, study.impact - t, pr.label, name, study.predicted[k, i, j], study.realised[i],
                             study.error[k, i, j]])
    return rows


def decision_rows(study: ForecastStudy) -> list[list]:
    """err_decisions.csv rows: decision time, lead time, profile, set, predicted and realised benefit [s, m]."""
    rows = []
    for k, t in enumerate(study.decision_times):
        for j, pr in enumerate(study.profiles):
            for i, name in enumerate(study.sets):
                rows.append([t, study.impact - t, pr.label, name, study.predicted_benefit[k, i, j],
                             study.realised_benefit[k, i]])
    return rows


def _mm(v: float) -> str:
    return "n/a" if not math.isfinite(v) else f"{v * 1e3:.1f}"


def accuracy_table(study: ForecastStudy) -> list[str]:
    """Markdown: per lead time, the family's mean error and largest |error| [mm] per profile."""
    head = "| lead time [s] | realised [mm] | " + " | ".join(
        f"{p.label}: mean error | {p.label}: max abs error" for p in study.profiles) + " |"
    lines = [head, "|" + "---|" * (2 + 2 * len(study.profiles))]
    for k, lead in enumerate(study.lead_times):
        cells = [f"{lead:.2f}", _mm(float(np.mean(study.realised)))]
        for j in range(len(study.profiles)):
            e = study.error[k, :, j]
            cells += [_mm(float(np.mean(e))), _mm(float(np.max(np.abs(e))))]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def decision_table(study: ForecastStudy) -> list[str]:
    """Markdown: per decision time, the family's mean predicted and realised ERR benefit [mm]."""
    head = "| decision [s] | lead time [s] | realised benefit [mm] | " + " | ".join(
        f"{p.label}: predicted benefit [mm]" for p in study.profiles) + " |"
    lines = [head, "|" + "---|" * (3 + len(study.profiles))]
    for k, t in enumerate(study.decision_times):
        cells = [f"{t:.3f}", f"{study.impact - t:.2f}", _mm(float(np.mean(study.realised_benefit[k])))]
        cells += [_mm(float(np.mean(study.predicted_benefit[k, :, j]))) for j in range(len(study.profiles))]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _write(directory: Path, study: ForecastStudy, inputs: list[Path]) -> None:
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"--output {directory}: cannot create ({exc.strerror or exc})") from None
    files = {name: check_output_path(directory / name, inputs)
             for name in ("forecast.csv", "err_decisions.csv", "forecast.md", "forecast.png")}
    _csv(files["forecast.csv"], "decision_s,lead_s,profile,set,predicted_m,realised_m,error_m",
         accuracy_rows(study), inputs)
    _csv(files["err_decisions.csv"], "decision_s,lead_s,profile,set,predicted_benefit_m,realised_benefit_m",
         decision_rows(study), inputs)
    text = ["# Forecast of the head excursion at impact", "",
            f"Impact at {study.impact:.3f} s; sets: {', '.join(study.sets)}. Head excursion: horizontal head "
            "displacement at impact; error: forecast minus the full run; family mean and largest over the sets.",
            "", "## Forecast error against lead time", "", *accuracy_table(study), "",
            "## ERR decision: predicted against realised benefit of firing at the decision time", "",
            *decision_table(study), "", "![forecast](forecast.png)", ""]
    with atomic_output(files["forecast.md"], inputs=inputs) as fh:
        fh.write("\n".join(text))
    plot_study(study, files["forecast.png"])


def _csv(path: Path, header: str, rows: list[list], inputs: list[Path]) -> None:
    with atomic_output(path, inputs=inputs) as fh:
        fh.write(header + "\n")
        for r in rows:
            fh.write(",".join(f"{v:.9g}" if isinstance(v, float) else str(v) for v in r) + "\n")


def plot_study(study: ForecastStudy, path: Path) -> None:
    """Two panels against lead time: forecast error (family mean, min-max band) and ERR benefit."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 6.5), dpi=100)
    FigureCanvasAgg(fig)
    err_ax, ben_ax = fig.subplots(2, 1, sharex=True)
    lead = study.lead_times
    for j, pr in enumerate(study.profiles):
        e = study.error[:, :, j] * 1e3
        line, = err_ax.plot(lead, np.mean(e, axis=1), label=pr.label)
        err_ax.fill_between(lead, np.min(e, axis=1), np.max(e, axis=1), color=line.get_color(), alpha=0.2)
        ben_ax.plot(lead, np.mean(study.predicted_benefit[:, :, j], axis=1) * 1e3, color=line.get_color(),
                    label=f"predicted ({pr.label})")
    ben_ax.plot(lead, np.mean(study.realised_benefit, axis=1) * 1e3, color="k", ls="--", label="realised")
    err_ax.axhline(0.0, color="0.5", lw=0.8)
    err_ax.set_ylabel("forecast - full run [mm]")
    err_ax.set_title("head excursion at impact: forecast error (family mean, band: min-max)", fontsize=9)
    ben_ax.set_ylabel("ERR benefit [mm]")
    ben_ax.set_title("reduction of the head excursion at impact by firing the ERR then (family mean)", fontsize=9)
    ben_ax.set_xlabel("lead time before impact [s]")
    err_ax.invert_xaxis()  # shared: both panels run towards impact
    for ax in (err_ax, ben_ax):
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7)
    fig.subplots_adjust(left=0.12, right=0.97, top=0.94, bottom=0.09, hspace=0.3)
    with atomic_output(path, binary=True) as fh:
        fig.savefig(fh, format="png")
