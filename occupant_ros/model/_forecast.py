"""Forecasts: the occupant under a planned vehicle motion, from a stepper's current state.

A forecast copies every lane's state, runs each candidate vehicle-motion
profile over a horizon through the same compiled sample step as
:meth:`Stepper.step` (:func:`_loop.advance_lane`), once with the ERR left as
it is and once with the ERR fired at the first forecast sample, and reduces
each run to the numbers a restraint controller asks for: displacement at the
evaluation (collision) time, the peak over the horizon and its time, belt
force, and whether the retractor locks. The live state is read, never written.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..errors import InputError, quote
from ._loop import advance_lane
from .layout import N_AUX, N_OUT, N_SAMPLE, N_STATE, Aux, Out, Param, Sample

# what one request may hold: profiles x forecast samples (48 bytes each: at most 48 MB of samples)
MAX_PROFILE_SAMPLES = 1_000_000
# the most points of an explicit profile series
MAX_SERIES_POINTS = 1_000_000
# the variants, in the order of ForecastResult's variant axis: ERR left as it is, ERR fired now
VARIANTS = ("no_err", "err")


class ForecastError(InputError):
    """A forecast request is malformed: a profile that is not finite, a horizon or TTC out of range."""


def _finite(name: str, value: float, positive: bool = False, non_negative: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ForecastError(f"{name} must be a number, got {quote(value)}")
    v = float(value)
    if not math.isfinite(v) or (positive and v <= 0.0) or (non_negative and v < 0.0):
        need = "positive" if positive else "non-negative" if non_negative else "finite"
        raise ForecastError(f"{name} must be a finite{'' if need == 'finite' else ', ' + need} number, "
                            f"got {quote(value)}")
    return v


KINDS = ("hold", "ramp", "series")


def _column(name: str, values: Sequence[float]) -> tuple[float, ...]:
    """A profile series column as a tuple of floats (ForecastError unless a flat list of numbers)."""
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ForecastError(f"profile series {name} must be numbers") from None
    if a.ndim != 1 or len(a) > MAX_SERIES_POINTS:
        raise ForecastError(f"profile series {name} must be a list of 1 to {MAX_SERIES_POINTS} numbers")
    return tuple(a.tolist())


@dataclass(frozen=True)
class Profile:
    """A candidate vehicle motion from the last sample on (REP 103 vehicle frame, at the sensor).

    Make one with :meth:`hold`, :meth:`ramp` or :meth:`series`. kind: hold | ramp | series.
    ramp: the longitudinal acceleration moves from its last value towards -decel [m/s^2] at
    jerk [m/s^3], starting delay [s] after the last sample; lateral acceleration and yaw rate
    are held (yaw acceleration 0). series: t [s after the last sample], ax, ay [m/s^2],
    yaw_rate [rad/s], yaw_acc [rad/s^2] (None: derived from the yaw rate as for live input),
    linearly interpolated and held beyond both ends.
    """

    kind: str
    decel: float = 0.0
    jerk: float = 0.0
    delay: float = 0.0
    t: tuple[float, ...] = ()
    ax: tuple[float, ...] = ()
    ay: tuple[float, ...] = ()
    yaw_rate: tuple[float, ...] = ()
    yaw_acc: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        """Every Profile is checked, however it was made (ForecastError)."""
        if self.kind not in KINDS:
            raise ForecastError(f"unknown profile kind {quote(self.kind)} ({', '.join(KINDS)})")
        if self.kind == "ramp":
            _finite("ramp deceleration", self.decel, non_negative=True)
            _finite("ramp jerk", self.jerk, positive=True)
            _finite("ramp delay", self.delay, non_negative=True)
        elif self.kind == "series":
            self._check_series()

    def _check_series(self) -> None:
        cols = {"t": self.t, "ax": self.ax, "ay": self.ay, "yaw_rate": self.yaw_rate}
        if self.yaw_acc is not None:
            cols["yaw_acc"] = self.yaw_acc
        for name, a in cols.items():
            if not 1 <= len(a) <= MAX_SERIES_POINTS:
                raise ForecastError(f"profile series {name} must be a list of 1 to {MAX_SERIES_POINTS} numbers")
            finite = np.isfinite(a)
            if not finite.all():
                raise ForecastError(f"profile series {name}: point {int(np.argmin(finite))} is not a finite number")
        if len({len(a) for a in cols.values()}) != 1:
            raise ForecastError("profile series t, ax, ay, yaw_rate (and yaw_acc) must have the same length")
        if np.any(np.diff(self.t) <= 0.0):
            raise ForecastError("profile series t must increase strictly")
        if self.t[0] < 0.0:
            raise ForecastError(f"profile series t starts at {self.t[0]:g} s: before the last sample")

    @classmethod
    def hold(cls) -> Profile:
        """Hold the last sample's accelerations and yaw rate."""
        return cls("hold")

    @classmethod
    def ramp(cls, decel: float, jerk: float, delay: float = 0.0) -> Profile:
        """AEB-like braking: to a deceleration decel [m/s^2] (positive) at jerk [m/s^3], after delay [s]."""
        return cls("ramp", decel=decel, jerk=jerk, delay=delay)

    @classmethod
    def series(cls, t: Sequence[float], ax: Sequence[float], ay: Sequence[float], yaw_rate: Sequence[float],
               yaw_acc: Sequence[float] | None = None) -> Profile:
        """An explicit time series; t [s after the last sample] strictly increasing, at least one point."""
        return cls("series", t=_column("t", t), ax=_column("ax", ax), ay=_column("ay", ay),
                   yaw_rate=_column("yaw_rate", yaw_rate), yaw_acc=None if yaw_acc is None else _column("yaw_acc", yaw_acc))

    @property
    def label(self) -> str:
        """Short name: hold, ramp-9.81@25 (deceleration @ jerk), series."""
        if self.kind == "ramp":
            return f"ramp-{self.decel:g}@{self.jerk:g}" + (f"+{self.delay:g}s" if self.delay else "")
        return self.kind

    def inputs(self, last: np.ndarray, rel: np.ndarray, out: np.ndarray) -> None:
        """Write ax, ay, yaw_rate, yaw_acc of out (T, N_SAMPLE) at times rel (T,) [s after the last sample].

        last: the last sample (N_SAMPLE,) (its ax, ay, yaw rate are what hold and ramp hold).
        """
        ax0, ay0, w0 = last[Sample.AX], last[Sample.AY], last[Sample.YAW_RATE]
        if self.kind == "series":
            t = np.asarray(self.t)
            out[:, Sample.AX] = np.interp(rel, t, self.ax)
            out[:, Sample.AY] = np.interp(rel, t, self.ay)
            out[:, Sample.YAW_RATE] = np.interp(rel, t, self.yaw_rate)
            out[:, Sample.YAW_ACC] = math.nan if self.yaw_acc is None else np.interp(rel, t, self.yaw_acc)
            return
        out[:, Sample.AY] = ay0
        out[:, Sample.YAW_RATE] = w0
        out[:, Sample.YAW_ACC] = 0.0  # the yaw rate is held
        if self.kind == "hold":
            out[:, Sample.AX] = ax0
        else:  # ramp (the kinds are checked on construction)
            gap = -self.decel - ax0
            out[:, Sample.AX] = ax0 + math.copysign(1.0, gap) * np.minimum(
                np.maximum(rel - self.delay, 0.0) * self.jerk, abs(gap))


@dataclass(frozen=True)
class ForecastResult:
    """One forecast. Arrays are indexed [lane, profile, variant, ...]; variants are VARIANTS.

    t0: time of the last sample [s]; t_eval: evaluation (collision) time [s].
    head, t1, chest: (N, P, V, 3) displacement from the pre-manoeuvre posture at t_eval [m],
    vehicle frame; belt_force (N, P, V) [N] at t_eval; locked (N, P, V) retractor locked at t_eval.
    *_peak (N, P, V): largest horizontal (x, y) displacement over the horizon [m] and *_peak_time
    its time [s] (NaN when it stays 0); belt_force_peak [N] and its time. lock_time: first
    forecast sample with the retractor locked [s], NaN for none. diverged: the model left its
    validity range within the horizon (the run stops there; values at t_eval after it are NaN).
    samples (P, T, N_SAMPLE): the inputs each profile ran (ERR column NaN; the err variant
    runs them with 1.0 there), so a full run of the same profile can be repeated.
    """

    t0: float
    t_eval: float
    horizon: float
    profiles: tuple[Profile, ...]
    head: np.ndarray
    t1: np.ndarray
    chest: np.ndarray
    belt_force: np.ndarray
    locked: np.ndarray
    head_peak: np.ndarray
    head_peak_time: np.ndarray
    t1_peak: np.ndarray
    t1_peak_time: np.ndarray
    chest_peak: np.ndarray
    chest_peak_time: np.ndarray
    belt_force_peak: np.ndarray
    belt_force_peak_time: np.ndarray
    lock_time: np.ndarray
    diverged: np.ndarray
    samples: np.ndarray = field(repr=False)
    variants: tuple[str, ...] = VARIANTS

    @property
    def head_excursion(self) -> np.ndarray:
        """(N, P, V) horizontal head displacement |(x, y)| at t_eval [m]."""
        return np.hypot(self.head[..., 0], self.head[..., 1])

    def err_benefit(self) -> np.ndarray:
        """(N, P) how much firing the ERR now reduces the head excursion at t_eval [m] (no_err - err)."""
        if self.variants != VARIANTS:
            raise ForecastError("the ERR benefit needs both variants (no_err, err)")
        exc = self.head_excursion
        return exc[:, :, 0] - exc[:, :, 1]

    def inputs(self, profile: int, variant: str) -> np.ndarray:
        """The samples (T, N_SAMPLE) the forecast ran for one profile and variant."""
        if variant not in self.variants:
            raise ForecastError(f"no variant {quote(variant)} in this forecast ({', '.join(self.variants)})")
        s = self.samples[profile].copy()
        s[:, Sample.ERR] = _ERR_SIGNAL[variant]
        return s


# the ERR input column of each variant: NaN leaves the ERR as it is, 1.0 fires it (rising edge)
_ERR_SIGNAL = {"no_err": math.nan, "err": 1.0}

# columns of the kernel's result rows
(_HEAD, _T1, _CHEST, _BELT, _LOCKED, _HEAD_PK, _HEAD_PK_T, _T1_PK, _T1_PK_T, _CHEST_PK, _CHEST_PK_T, _BELT_PK,
 _BELT_PK_T, _LOCK_T, _DIVERGED) = (0, 3, 6, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20)
_N_FIELDS = 21
# the last sample as the lanes keep it (aux columns) and as a sample row (the same quantities)
_LAST_AUX = np.array([Aux.PREV_T, Aux.PREV_AX, Aux.PREV_AY, Aux.PREV_YAW_RATE, Aux.PREV_YAW_ACC], dtype=np.intp)
_LAST_SAMPLE = np.array([Sample.T, Sample.AX, Sample.AY, Sample.YAW_RATE, Sample.YAW_ACC], dtype=np.intp)


def forecast_times(t0: float, horizon: float, step: float, ttc: float) -> tuple[np.ndarray, int]:
    """Forecast sample times (T,) [s after t0] on a grid of `step` up to `horizon`, with `ttc` one of them;
    and the index of ttc. A grid point closer to ttc than step/1e6 gives way to it."""
    n = max(1, int(math.ceil(horizon / step - 1e-9)))
    rel = np.arange(1, n + 1) * step
    rel[-1] = horizon
    rel = rel[np.abs(rel - ttc) > 1e-6 * step]  # increasing, none equal to ttc: ttc goes in between
    k = int(np.searchsorted(rel, ttc))
    rel = np.concatenate((rel[:k], [ttc], rel[k:]))
    t = t0 + rel
    if not (t[0] > t0 and np.all(np.diff(t) > 0.0)):
        raise ForecastError(f"the forecast step ({step:g} s) is below the time resolution at t = {t0:g} s")
    return rel, k


def run_forecast(x: np.ndarray, aux: np.ndarray, p: np.ndarray, profiles: Sequence[Profile], horizon_s: float,
                 ttc_s: float | None, step_s: float, max_gap: float,
                 variants: Sequence[str] = VARIANTS) -> ForecastResult:
    """A forecast from the lanes' state x (N, N_STATE), aux (N, N_AUX) with parameters p (N or 1, N_PARAM).

    x and aux are copies the caller made (Stepper.forecast); they are not changed either way.
    """
    profiles = tuple(profiles)
    if not profiles or not all(isinstance(pr, Profile) for pr in profiles):
        raise ForecastError("a forecast needs one or more Profile objects (Profile.hold(), .ramp(), .series())")
    variants = tuple(variants)
    if not variants or len(set(variants)) != len(variants) or not set(variants) <= set(VARIANTS):
        raise ForecastError(f"variants must be distinct names among {', '.join(VARIANTS)}, got {quote(variants)}")
    horizon = _finite("forecast horizon", horizon_s, positive=True)
    step = _finite("forecast step", step_s, positive=True)
    if step > max_gap:
        raise ForecastError(f"forecast step {step:g} s exceeds numerics.max_sample_gap ({max_gap:g} s)")
    ttc = horizon if ttc_s is None else _finite("time to collision", ttc_s)
    if ttc <= 0.0:
        raise ForecastError(f"time to collision {ttc:g} s is not after the last sample")
    if ttc > horizon:
        raise ForecastError(f"time to collision {ttc:g} s is beyond the forecast horizon ({horizon:g} s)")
    if len(profiles) * horizon / step > MAX_PROFILE_SAMPLES:
        raise ForecastError(f"{len(profiles)} profiles over {horizon:g} s at {step:g} s are more than "
                            f"{MAX_PROFILE_SAMPLES} forecast samples: shorten the horizon or use fewer profiles")
    if aux[0, Aux.STARTED] == 0.0:
        raise ForecastError("no sample yet: a forecast starts from the last sample")
    last_rows = aux[:, _LAST_AUX]
    if not (last_rows == last_rows[0]).all():  # a NaN is unequal too
        raise ForecastError("the lanes were stepped with different samples: a forecast needs one shared last sample")
    last = np.full(N_SAMPLE, math.nan)
    last[_LAST_SAMPLE] = last_rows[0]
    t0 = float(last[Sample.T])
    rel, k_eval = forecast_times(t0, horizon, step, ttc)
    samples = np.empty((len(profiles), len(rel), N_SAMPLE))
    samples[:, :, Sample.T] = t0 + rel
    samples[:, :, Sample.ERR] = math.nan
    for j, pr in enumerate(profiles):
        pr.inputs(last, rel, samples[j])
    if not np.all(np.isfinite(samples[:, :, :Sample.YAW_ACC])):  # e.g. a huge jerk times a long horizon
        raise ForecastError("a profile gives accelerations that are not finite numbers")
    err = np.array([_ERR_SIGNAL[v] for v in variants])
    out = np.empty((x.shape[0], len(profiles), len(variants), _N_FIELDS))
    forecast_lanes(np.ascontiguousarray(x), np.ascontiguousarray(aux), np.ascontiguousarray(p), samples, err,
                   k_eval, out)
    return _result(out, t0, float(t0 + rel[k_eval]), horizon, profiles, samples, variants)


def _result(out: np.ndarray, t0: float, t_eval: float, horizon: float, profiles: tuple[Profile, ...],
            samples: np.ndarray, variants: tuple[str, ...]) -> ForecastResult:
    return ForecastResult(
        t0=t0, t_eval=t_eval, horizon=horizon, profiles=profiles,
        head=out[..., _HEAD:_HEAD + 3], t1=out[..., _T1:_T1 + 3], chest=out[..., _CHEST:_CHEST + 3],
        belt_force=out[..., _BELT], locked=out[..., _LOCKED] == 1.0,
        head_peak=out[..., _HEAD_PK], head_peak_time=out[..., _HEAD_PK_T],
        t1_peak=out[..., _T1_PK], t1_peak_time=out[..., _T1_PK_T],
        chest_peak=out[..., _CHEST_PK], chest_peak_time=out[..., _CHEST_PK_T],
        belt_force_peak=out[..., _BELT_PK], belt_force_peak_time=out[..., _BELT_PK_T],
        lock_time=out[..., _LOCK_T], diverged=~np.isnan(out[..., _DIVERGED]),
        samples=samples, variants=variants)


@njit(cache=True, nogil=True, error_model="numpy")
def _peak(res, col, x, y, t):
    r = math.sqrt(x * x + y * y)
    if r > res[col]:
        res[col] = r
        res[col + 1] = t


@njit(cache=True, nogil=True, error_model="numpy")
def forecast_lane(x, aux, p, samples, err, k_eval, sample, row, res):
    """One lane, profile and variant: advance the copies x, aux through samples (T, N_SAMPLE) with the
    ERR column err, and reduce the output rows into res (_N_FIELDS,). sample, row: scratch."""
    res[:] = math.nan
    res[_HEAD_PK] = res[_T1_PK] = res[_CHEST_PK] = res[_BELT_PK] = 0.0
    for k in range(samples.shape[0]):
        for c in range(N_SAMPLE):
            sample[c] = samples[k, c]
        sample[Sample.ERR] = err
        advance_lane(x, aux, p, sample, row)
        t = sample[Sample.T]
        if row[Out.DIVERGED] != 0.0:
            res[_DIVERGED] = t
            return
        _peak(res, _HEAD_PK, row[Out.HEAD_X], row[Out.HEAD_Y], t)
        _peak(res, _T1_PK, row[Out.T1_X], row[Out.T1_Y], t)
        _peak(res, _CHEST_PK, row[Out.CHEST_X], row[Out.CHEST_Y], t)
        if row[Out.BELT_FORCE] > res[_BELT_PK]:
            res[_BELT_PK] = row[Out.BELT_FORCE]
            res[_BELT_PK_T] = t
        if row[Out.LOCKED] != 0.0 and math.isnan(res[_LOCK_T]):
            res[_LOCK_T] = t
        if k == k_eval:
            for c in range(3):
                res[_HEAD + c] = row[Out.HEAD_X + c]
                res[_T1 + c] = row[Out.T1_X + c]
                res[_CHEST + c] = row[Out.CHEST_X + c]
            res[_BELT] = row[Out.BELT_FORCE]
            res[_LOCKED] = row[Out.LOCKED]


@njit(cache=True, nogil=True, error_model="numpy")
def forecast_lanes(x, aux, p, samples, err, k_eval, out):
    """Every lane i (x (N, N_STATE), aux (N, N_AUX), p (N or 1, N_PARAM)) x profile j (samples (P, T, N_SAMPLE))
    x variant v (err (V,): the ERR input column) into out[i, j, v]; x and aux are copied per run, not changed.
    A lane without an ERR (Param.ERR_ON 0) does not read the ERR input: its variants are one run, made once.
    Releases the GIL: a caller may run it on a thread of its own."""
    xs = np.empty(N_STATE)
    auxs = np.empty(N_AUX)
    sample = np.empty(N_SAMPLE)
    row = np.empty(N_OUT)
    for i in range(x.shape[0]):
        pi = 0 if p.shape[0] == 1 else i
        one_run = p[pi, Param.ERR_ON] == 0.0
        for j in range(samples.shape[0]):
            for v in range(err.shape[0]):
                if one_run and v > 0:
                    out[i, j, v, :] = out[i, j, 0, :]
                    continue
                xs[:] = x[i]
                auxs[:] = aux[i]
                forecast_lane(xs, auxs, p[pi], samples[j], err[v], k_eval, sample, row, out[i, j, v])
