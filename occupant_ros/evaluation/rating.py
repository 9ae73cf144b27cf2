"""ISO/TS 18571 objective rating of a curve against a reference, at the standard's 10 kHz.

The definitions follow the `objective-rating-metrics` package (TU Graz, class
``ISO18571``, with its defaults), which the tests use as the oracle:

- corridor score Z: inner and outer corridors a0 = 0.05 and b0 = 0.5 of max|reference|,
  regression exponent k_z = 2, mean over the samples;
- phase score E_P: the lag n_eps (samples, at most eps_p N - 1 with eps_p = 0.2) that
  maximises the correlation coefficient of the overlapping parts, the comparison shifted
  left before right and a lag only taken when strictly better;
  E_P = ((eps_p N - |n_eps|) / (eps_p N))^k_p, k_p = 1;
- magnitude score E_M on the two shifted curves: dynamic time warping with squared
  differences, steps (-1, 0), (0, -1), (-1, -1) of weight 1, a Sakoe-Chiba band
  |i - j| <= ceil(0.1 n) - 1; e = ||x_w - y_w||_1 / ||y_w||_1 along the path,
  E_M = ((eps_m - e) / eps_m)^k_m, eps_m = 0.5, k_m = 1;
- slope score E_S on the shifted curves: central differences, first and last four points
  averaged over 1, 3, 5, 7 values, the rest a 9-point moving average;
  e = ||d_x - d_y||_1 / ||d_y||_1, E_S = (e_s - e) / e_s, e_s = 2;
- overall 0.4 Z + 0.2 E_P + 0.2 E_M + 0.2 E_S.

The reference implementation keeps the whole n x n DTW cost matrix (about 2 GB at 8192
samples) and recompiles it on every run. Here the DTW visits every cell of the band (cost
bounds would skip few: on similar curves near-optimal paths fill most of it), sweeping it by
anti-diagonals so that the inner loop vectorises; it keeps three diagonals of costs and 2 bits
of step direction per cell of the band (O(n w) memory, 45 MB at 30 000 samples, a table
each thread keeps for its next DTW) and backtracks the path as the reference does, ties
included. The kernels ask LLVM for 512-bit vectors (LLVM's own choice on AVX-512 CPUs is
256 bits), which makes the DTW about a fifth faster there and changes no result: the
arithmetic is the same, lane by lane.
The phase search uses FFT cross-correlation and prefix sums instead of one correlation
coefficient per lag; a lag whose overlapping segments keep almost none of their curves'
variation (below 1e-8 of it, where the prefix sums have lost the digits) is correlated
directly with np.corrcoef, as the reference does every lag.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass

import numpy as np
from numba import njit, types
from numba.extending import intrinsic

from ..errors import OccupantError

RATE_HZ = 10_000.0  # ISO/TS 18571: curves resampled to 10 kHz
A0 = 0.05  # inner corridor half width / max|reference|
B0 = 0.5  # outer corridor half width / max|reference|
K_Z = 2
EPS_P = 0.2  # allowed time shift as a fraction of the curve (1 - init_min 0.8)
K_P = 1
EPS_M = 0.5
K_M = 1
DTW_WINDOW = 0.1  # Sakoe-Chiba band as a fraction of the shifted curve's length
E_S = 2.0
WEIGHTS = (0.4, 0.2, 0.2, 0.2)  # corridor, phase, magnitude, slope
MIN_SAMPLES = 10


@dataclass(frozen=True)
class IsoRating:
    """ISO/TS 18571 scores, each in [0, 1] (1 = identical curves)."""

    corridor: float
    phase: float
    magnitude: float
    slope: float
    overall: float

    @property
    def grade(self) -> str:
        return grade(self.overall)


# ISO/TS 18571 Table 1: rating bands of the overall score
GRADES = (("excellent", 0.94), ("good", 0.80), ("fair", 0.58))


def grade(overall: float) -> str:
    """excellent > 0.94, good > 0.80, fair > 0.58, else poor."""
    for name, lower in GRADES:
        if overall > lower:
            return name
    return "poor"


class IsoUndefined(OccupantError, ValueError):
    """The rating is undefined for these curves (too short, flat reference, constant comparison)."""


# --------------------------------------------------------------------------- resampling
def resample(t: np.ndarray, *curves: np.ndarray, rate_hz: float = RATE_HZ) -> tuple[np.ndarray, ...]:
    """Linear interpolation of curves on t onto a uniform grid at rate_hz from t[0] to (at most) t[-1]."""
    t = np.asarray(t, dtype=float)
    n = int(math.floor((t[-1] - t[0]) * rate_hz + 1e-6)) + 1
    grid = t[0] + np.arange(n) / rate_hz
    return (grid, *(np.interp(grid, t, np.asarray(c, dtype=float)) for c in curves))


# --------------------------------------------------------------------------- corridor
def corridor_score(reference: np.ndarray, comparison: np.ndarray) -> float:
    t_norm = float(np.max(np.abs(reference)))
    inner, outer = A0 * t_norm, B0 * t_norm
    d = np.abs(reference - comparison)
    with np.errstate(invalid="ignore", divide="ignore"):
        c = ((outer - d) / (outer - inner)) ** K_Z
    c[d < inner] = 1.0
    c[d > outer] = 0.0
    return float(np.sum(c) / d.size)


# --------------------------------------------------------------------------- phase
# Below this share of its curve's whole variation, a segment's variance from prefix sums has
# lost too many digits to cancellation: such lags are correlated directly, as the reference does.
_CONDITION = 1e-8


def _corrcoef(x: np.ndarray, y: np.ndarray) -> float:
    with np.errstate(invalid="ignore", divide="ignore"):
        return float(np.corrcoef(x, y)[0, 1])


def _lag_correlations(r: np.ndarray, p: np.ndarray, lags: int) -> tuple[np.ndarray, np.ndarray]:
    """Correlation coefficients for lags 1..lags-1: left = corr(r[:-k], p[k:]), right = corr(r[k:], p[:-k]).

    From FFT cross-correlation and prefix sums; a lag whose segments hold almost none of
    their curves' variation (a pulse shifted out, leaving tails of 1e-300) is computed
    directly with np.corrcoef on the original curves instead, the reference's own way.
    """
    r0, p0 = r, p
    n = r.size
    if np.ptp(r) == 0.0 or np.ptp(p) == 0.0:  # a constant curve correlates with nothing
        return np.full(lags - 1, np.nan), np.full(lags - 1, np.nan)
    # centring first keeps the sums well conditioned; a correlation coefficient ignores it
    r = r - r.mean()
    p = p - p.mean()
    size = 1 << int(math.ceil(math.log2(2 * n)))
    fr, fp = np.fft.rfft(r, size), np.fft.rfft(p, size)
    cc = np.fft.irfft(np.conj(fr) * fp, size)  # cc[k] = sum_i r[i] p[i + k], cc[-k] = sum_i r[i + k] p[i]
    k = np.arange(1, lags)
    m = (n - k).astype(float)
    cr, cp = np.concatenate(([0.0], np.cumsum(r))), np.concatenate(([0.0], np.cumsum(p)))
    cr2, cp2 = np.concatenate(([0.0], np.cumsum(r * r))), np.concatenate(([0.0], np.cumsum(p * p)))

    def corr(sxy, sx, sy, sxx, syy, direct):
        vx = sxx - sx * sx / m
        vy = syy - sy * sy / m
        with np.errstate(invalid="ignore", divide="ignore"):
            out = (sxy - sx * sy / m) / np.sqrt(vx * vy)
        for i in np.flatnonzero((vx <= _CONDITION * cr2[n]) | (vy <= _CONDITION * cp2[n])):
            out[i] = direct(int(k[i]))  # NaN for a segment without variation: never taken
        return out

    # left: r[0:n-k] with p[k:n]
    left = corr(cc[k], cr[n - k], cp[n] - cp[k], cr2[n - k], cp2[n] - cp2[k],
                lambda lag: _corrcoef(r0[:-lag], p0[lag:]))
    # right: r[k:n] with p[0:n-k]
    right = corr(cc[size - k], cr[n] - cr[k], cp[n - k], cr2[n] - cr2[k], cp2[n - k],
                 lambda lag: _corrcoef(r0[lag:], p0[:-lag]))
    return left, right


def best_shift(reference: np.ndarray, comparison: np.ndarray) -> int:
    """Signed lag: > 0 when the comparison is shifted left (leads), < 0 when shifted right."""
    n = reference.size
    lags = int(math.floor(n * EPS_P) + 1)
    best = _corrcoef(reference, comparison)
    left, right = _lag_correlations(reference, comparison, lags)
    lag = 0
    for i in range(lags - 1):  # in the reference's order: smaller lag first, left before right
        if left[i] > best:
            best, lag = float(left[i]), i + 1
        if right[i] > best:
            best, lag = float(right[i]), -(i + 1)
    return lag


def phase_score(n: int, lag: int) -> float:
    limit = n * EPS_P
    if lag == 0:
        return 1.0
    if abs(lag) >= limit:
        return 0.0
    return ((limit - abs(lag)) / limit) ** K_P


def shifted(reference: np.ndarray, comparison: np.ndarray, lag: int) -> tuple[np.ndarray, np.ndarray]:
    """(reference part, comparison part) overlapping after the shift."""
    if lag > 0:
        return reference[:-lag], comparison[lag:]
    if lag < 0:
        return reference[-lag:], comparison[:lag]
    return reference, comparison


# --------------------------------------------------------------------------- magnitude (DTW)
def _wide_vector_attributes(attributes):
    """A copy of an llvmlite function attribute set that also asks LLVM for 512-bit vectors."""

    class WideVectorAttributes(type(attributes)):
        def _to_list(self, ret_type):
            return [*super()._to_list(ret_type), '"prefer-vector-width"="512"']

        def __bool__(self) -> bool:  # llvmlite prints no attributes for an empty set
            return True

    wide = WideVectorAttributes(attributes)
    wide.alignstack = attributes.alignstack
    wide.personality = attributes.personality
    return wide


@intrinsic
def _prefer_512_bit_vectors(typingctx):
    """Let LLVM vectorise the calling function with 512-bit registers where the CPU has them.

    LLVM prefers 256-bit vectors on AVX-512 CPUs unless a function says otherwise (the
    attribute prefer-vector-width); on CPUs without AVX-512 the legal width caps it. Should
    llvmlite's attribute objects ever change, the function compiles as before.
    """
    def codegen(context, builder, signature, args):
        fn = builder.function
        try:
            if type(fn.attributes).__name__ != "WideVectorAttributes":
                fn.attributes = _wide_vector_attributes(fn.attributes)
        except Exception:  # an optimisation hint only
            pass
        return context.get_dummy_value()

    return types.none(), codegen


@njit(cache=True, nogil=True)
def _diagonal(out, steps, a, b, c, x, y):
    """One anti-diagonal: out = min(a, b, c) + (x - y)^2 and the step taken (first minimum in a, b, c)."""
    _prefer_512_bit_vectors()
    for k in range(out.size):
        ak = a[k]
        bk = b[k]
        ck = c[k]
        # selects, not branches, so the loop vectorises
        m1 = bk if bk < ak else ak
        s1 = np.uint8(1) if bk < ak else np.uint8(0)
        m = ck if ck < m1 else m1
        steps[k] = np.uint8(2) if ck < m1 else s1
        e = x[k] - y[k]
        out[k] = m + e * e


def dtw_path_sums(x: np.ndarray, y: np.ndarray, w: int) -> tuple[float, float, int]:
    """DTW of x (rows i) and y (columns j) inside the band |i - j| <= w, squared differences.

    Returns (sum |x_i - y_j|, sum |y_j|, path length) along the optimal path as the
    reference backtracks it: from (n-1, n-1) to (0, 0), each step to the first minimum of
    D[i-1, j], D[i, j-1], D[i-1, j-1]. The cost matrix is swept by anti-diagonals
    s = i + j (no cell of one depends on another, so the loop vectorises); three
    diagonals of costs are kept, and the step into each cell in 2 bits:
    (2n - 1) (w + 1) / 4 bytes in all. That table is kept per thread and reused by the
    next DTW of the thread (every cell of the band is written before it is read): a fresh
    one costs a page fault per 4 kB, a sixth of the DTW's time at 10 kHz.
    """
    x = np.ascontiguousarray(x, dtype=float)
    y = np.ascontiguousarray(y, dtype=float)
    n = x.size
    rows, cols = max(1, 2 * n - 1), (w + 1 + 3) // 4
    table = getattr(_direction_tables, "table", None)
    if table is None or table.size < rows * cols:
        table = _direction_tables.table = np.empty(rows * cols, dtype=np.uint8)
    return _dtw_path_sums(x, y, w, table[:rows * cols].reshape(rows, cols))


_direction_tables = threading.local()  # one step-direction table per thread, grown as needed


@njit(cache=True, nogil=True)
def _dtw_path_sums(x, y, w, dirs):
    _prefer_512_bit_vectors()
    n = x.size
    inf = np.inf
    yr = y[::-1].copy()  # y[s - i] = yr[n - 1 - s + i]: increasing in i
    # costs of diagonals s, s-1, s-2 at index i + 1 (index 0 and the ends are inf sentinels)
    d0 = np.full(n + 2, inf)
    d1 = np.full(n + 2, inf)
    d2 = np.full(n + 2, inf)
    width = w + 1
    lows = np.zeros(2 * n - 1, dtype=np.int64)
    steps = np.zeros(width + 4, dtype=np.uint8)
    d = x[0] - y[0]
    d1[1] = d * d  # diagonal 0 is the single cell (0, 0)
    for s in range(1, 2 * n - 1):
        lo = max(0, s - n + 1, (s - w + 1) // 2)
        hi = min(n - 1, s, (s + w) // 2)
        lows[s] = lo
        off = n - 1 - s
        cnt = hi - lo + 1
        # views starting at 0 let the compiler drop negative-index handling and vectorise
        _diagonal(d0[lo + 1:hi + 2], steps[:cnt], d1[lo:hi + 1], d1[lo + 1:hi + 2], d2[lo:hi + 1],
                  x[lo:hi + 1], yr[off + lo:off + hi + 1])
        for q in range((cnt + 3) // 4):
            dirs[s, q] = steps[4 * q] | (steps[4 * q + 1] << 2) | (steps[4 * q + 2] << 4) | (steps[4 * q + 3] << 6)
        for k in range(cnt, cnt + 4):
            steps[k] = 0
        d0[lo] = inf  # sentinels: the next two diagonals read only these and this range
        d0[hi + 2] = inf
        d2, d1, d0 = d1, d0, d2
    i = n - 1
    j = n - 1
    sx = abs(x[i] - y[j])
    sy = abs(y[j])
    length = 1
    while i > 0 or j > 0:
        s = i + j
        k = i - lows[s]
        st = (dirs[s, k >> 2] >> (2 * (k & 3))) & 3
        if st == 0:
            i -= 1
        elif st == 1:
            j -= 1
        else:
            i -= 1
            j -= 1
        sx += abs(x[i] - y[j])
        sy += abs(y[j])
        length += 1
    return sx, sy, length


def dtw_band(n: int) -> int:
    """The reference's band half width for curves of n samples."""
    return max(0, int(math.ceil(DTW_WINDOW * n)) - 1)


def magnitude_score(reference: np.ndarray, comparison: np.ndarray) -> float:
    x = np.ascontiguousarray(comparison, dtype=float)
    y = np.ascontiguousarray(reference, dtype=float)
    sx, sy, _ = dtw_path_sums(x, y, dtw_band(x.size))
    e = sx / sy
    if e == 0.0:
        return 1.0
    if e > EPS_M:
        return 0.0
    return ((EPS_M - e) / EPS_M) ** K_M


# --------------------------------------------------------------------------- slope
def _smoothed_slope(v: np.ndarray) -> np.ndarray:
    g = np.gradient(v, 1.0)  # the time step cancels in the score
    out = np.empty_like(g)
    for idx, nr in enumerate((1, 3, 5, 7)):
        out[idx] = np.sum(g[:nr]) / nr
        out[-idx - 1] = np.sum(g[-nr:]) / nr
    out[4:-4] = np.convolve(g, np.ones(9) / 9, mode="valid")
    return out


def slope_score(reference: np.ndarray, comparison: np.ndarray) -> float:
    dr, dc = _smoothed_slope(reference), _smoothed_slope(comparison)
    e = float(np.sum(np.abs(dc - dr)) / np.sum(np.abs(dr)))
    if e <= 0.0:
        return 1.0
    if e >= E_S:
        return 0.0
    return (E_S - e) / E_S


# --------------------------------------------------------------------------- rating
def rate(reference: np.ndarray, comparison: np.ndarray) -> IsoRating:
    """ISO/TS 18571 rating of two curves sampled on the same uniform time base (10 kHz for the standard).

    Raises IsoUndefined when the rating has no meaning: fewer than MIN_SAMPLES points, a
    reference without variation, or a sub-score that is not finite (constant comparison).
    """
    r = np.asarray(reference, dtype=float)
    c = np.asarray(comparison, dtype=float)
    if r.shape != c.shape or r.ndim != 1:
        raise IsoUndefined(f"curves must be 1-D of equal length, got {r.shape} and {c.shape}")
    if r.size < MIN_SAMPLES:
        raise IsoUndefined(f"ISO/TS 18571 needs at least {MIN_SAMPLES} samples, got {r.size}")
    if not (np.all(np.isfinite(r)) and np.all(np.isfinite(c))):
        raise IsoUndefined("ISO/TS 18571 needs finite curves")
    if np.ptp(r) == 0.0:
        raise IsoUndefined("reference has no variation; ISO/TS 18571 is undefined")
    lag = best_shift(r, c)
    rs, cs = shifted(r, c, lag)
    with np.errstate(invalid="ignore", divide="ignore"):
        scores = (corridor_score(r, c), phase_score(r.size, lag), magnitude_score(rs, cs), slope_score(rs, cs))
    if not all(math.isfinite(s) for s in scores):
        raise IsoUndefined("ISO/TS 18571 rating is not finite (constant comparison?)")
    overall = sum(wt * s for wt, s in zip(WEIGHTS, scores))
    return IsoRating(*scores, overall=overall)


__all__ = [
    "A0", "B0", "DTW_WINDOW", "EPS_M", "EPS_P", "E_S", "GRADES", "K_M", "K_P", "K_Z", "RATE_HZ", "WEIGHTS",
    "IsoRating", "IsoUndefined", "best_shift", "corridor_score", "dtw_band", "dtw_path_sums", "grade",
    "magnitude_score", "phase_score", "rate", "resample", "shifted", "slope_score",
]
