"""The tuning objective of [thesis §3.4.1-3.4.2] on arrays: weighted RMSEs of time traces and their spectra.

Pure numpy. For each channel c (head_x, head_y, t1_x, t1_y, belt_force) with a
reference r_c on a uniform time grid and a model trace m_c on the same grid:

    time term      e_c = RMSE(m_c, r_c)                 / scale_c
    spectrum term  s_c = RMSE(|rfft m_c| / n, |rfft r_c| / n) / spectral_scale_c
    f_obj          = sum_c  w_c e_c + w'_c s_c          (Eq. 3.10 / 3.11)

Normalisation (a departure from the thesis, docs/tuning.md): each term is
divided by the reference's own peak magnitude (max |r_c|, resp. the peak of its
magnitude spectrum), floored at 1 mm / 1 N, so a metre-scale displacement and a
newton-scale force weigh what the weights of Tables 3.4/3.5 say, not what their
units make them.

A channel whose reference is missing (None) or not finite everywhere on the grid
drops out with both of its terms, and the remaining weights are renormalised to
sum 1. A model trace that is not finite (a diverged lane) scores +inf.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import TuningError, is_finite_number, quote

CHANNELS = ("head_x", "head_y", "t1_x", "t1_y", "belt_force")
UNITS = {"head_x": "m", "head_y": "m", "t1_x": "m", "t1_y": "m", "belt_force": "N"}
# Lower bound of a normalisation scale: a flat reference (all ~0) would otherwise divide by ~0.
SCALE_FLOOR = {"m": 1e-3, "N": 1.0}
# the objective window starts this long before the manoeuvre onset [s] (docs/tuning.md)
WINDOW_BEFORE_ONSET_S = 0.5
TIME, SPECTRUM = "time", "spectrum"

# (channel, term) -> weight. [thesis Table 3.4]: w1..w6 = head x, head y, belt, then the spectra of the three.
# [thesis Table 3.5]: w1..w10 = head x, head y, T1 x, T1 y, belt, then the spectra of the five.
THESIS_WEIGHTS: dict[str, dict[tuple[str, str], float]] = {
    "single": {
        ("head_x", TIME): 0.27, ("head_y", TIME): 0.18, ("belt_force", TIME): 0.23,
        ("head_x", SPECTRUM): 0.17, ("head_y", SPECTRUM): 0.05, ("belt_force", SPECTRUM): 0.10,
    },
    "double": {
        ("head_x", TIME): 0.12, ("head_y", TIME): 0.12, ("t1_x", TIME): 0.12, ("t1_y", TIME): 0.12,
        ("belt_force", TIME): 0.08,
        ("head_x", SPECTRUM): 0.08, ("head_y", SPECTRUM): 0.08, ("t1_x", SPECTRUM): 0.08,
        ("t1_y", SPECTRUM): 0.08, ("belt_force", SPECTRUM): 0.12,
    },
}


@dataclass(frozen=True)
class ObjectiveValue:
    """Objective of N model lanes against one reference."""

    total: np.ndarray  # (N,) weighted sum, +inf for non-finite lanes
    time_rmse: dict[str, np.ndarray]  # channel -> (N,) RMSE in the channel's unit (m or N)
    spectrum_rmse: dict[str, np.ndarray]  # channel -> (N,) RMSE of |rfft|/n in the channel's unit
    weights: dict[tuple[str, str], float]  # renormalised weights actually used
    dropped: dict[str, str]  # channel -> why it is not in the objective


def spectrum(x: np.ndarray) -> np.ndarray:
    """Magnitude spectrum |rfft(x)| / n along the last axis (n = samples on the grid)."""
    x = np.asarray(x, dtype=float)
    return np.abs(np.fft.rfft(x, axis=-1)) / x.shape[-1]


def rmse(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Eq. 2.26 along the last axis (b broadcasts against a)."""
    return np.sqrt(np.mean((np.asarray(a, dtype=float) - b) ** 2, axis=-1))


def renormalised_weights(
    weights: Mapping[tuple[str, str], float], available: set[str]
) -> dict[tuple[str, str], float]:
    """Weights of the available channels, scaled to sum 1; TuningError if nothing with weight is left."""
    for key, w in weights.items():
        if not is_finite_number(w) or w < 0:
            raise TuningError(f"weight {key[0]} {key[1]}: expected a finite number >= 0, got {quote(w)}")
        if key[0] not in CHANNELS or key[1] not in (TIME, SPECTRUM):
            raise TuningError(f"weight {quote(key)}: unknown channel or term")
    kept = {k: float(w) for k, w in weights.items() if k[0] in available and w > 0}
    total = math.fsum(kept.values())
    if not kept or not total > 0:
        raise TuningError("no weighted channel has a reference to compare with")
    return {k: w / total for k, w in kept.items()}


def evaluate(
    model: Mapping[str, np.ndarray],
    reference: Mapping[str, np.ndarray | None],
    weights: Mapping[tuple[str, str], float],
) -> ObjectiveValue:
    """Objective of model traces {channel: (N, n)} against references {channel: (n,) or None}."""
    dropped: dict[str, str] = {}
    refs: dict[str, np.ndarray] = {}
    n_lanes = None
    for ch in {k[0] for k in weights}:
        r = reference.get(ch)
        if r is None:
            dropped[ch] = "no reference"
            continue
        r = np.asarray(r, dtype=float).ravel()
        if r.size < 2 or not np.all(np.isfinite(r)):
            dropped[ch] = "reference not finite on the whole grid"
            continue
        m = model.get(ch)
        if m is None:
            dropped[ch] = "no model output"
            continue
        m = np.asarray(m, dtype=float)
        if m.ndim != 2 or m.shape[1] != r.size:
            raise TuningError(f"{ch}: model traces have shape {m.shape}, expected (N, {r.size})")
        if n_lanes is not None and m.shape[0] != n_lanes:
            raise TuningError(f"{ch}: {m.shape[0]} model lanes, other channels have {n_lanes}")
        n_lanes = m.shape[0]
        refs[ch] = r
    used = renormalised_weights(weights, set(refs))
    assert n_lanes is not None  # renormalised_weights refused an empty set
    total = np.zeros(n_lanes)
    finite = np.ones(n_lanes, dtype=bool)
    time_rmse: dict[str, np.ndarray] = {}
    spec_rmse: dict[str, np.ndarray] = {}
    with np.errstate(invalid="ignore", over="ignore"):
        for ch, r in sorted(refs.items()):
            m = np.asarray(model[ch], dtype=float)
            ok = np.all(np.isfinite(m), axis=1)
            finite &= ok
            m = np.where(ok[:, None], m, 0.0)  # keep the arithmetic clean; these lanes end up +inf
            floor = SCALE_FLOOR[UNITS[ch]]
            e_t = rmse(m, r)
            r_spec = spectrum(r)
            e_s = rmse(spectrum(m), r_spec)
            time_rmse[ch] = np.where(ok, e_t, np.inf)
            spec_rmse[ch] = np.where(ok, e_s, np.inf)
            total += used.get((ch, TIME), 0.0) * e_t / max(float(np.max(np.abs(r))), floor)
            total += used.get((ch, SPECTRUM), 0.0) * e_s / max(float(np.max(r_spec)), floor)
    total = np.where(finite & np.isfinite(total), total, np.inf)
    return ObjectiveValue(total=total, time_rmse=time_rmse, spectrum_rmse=spec_rmse, weights=used, dropped=dropped)
