"""Built-in vehicle manoeuvres as input samples (T, 6), for users and tests.

Shapes are smooth (raised-cosine ramps) so that the step-size convergence of
the model is not limited by input kinks. Severities in g are converted with
g = 9.81 m/s^2 [S footnote 4]. Yaw rate of a lane change follows a_y / v at
the given speed (steady-state kinematic relation).
"""

from __future__ import annotations

import math

import numpy as np

from .layout import N_SAMPLE, Sample

G = 9.81


def _ramp(t: np.ndarray, t0: float, rise: float) -> np.ndarray:
    """0 before t0, raised-cosine rise to 1 over `rise` seconds."""
    x = np.clip((t - t0) / rise, 0.0, 1.0) if rise > 0 else (t >= t0).astype(float)
    return 0.5 - 0.5 * np.cos(math.pi * x)


def _blank(length: float, rate: float) -> np.ndarray:
    if length <= 0 or rate <= 0:
        raise ValueError("length and rate must be positive")
    t = np.arange(int(round(length * rate)) + 1) / rate
    s = np.zeros((len(t), N_SAMPLE))
    s[:, Sample.T] = t
    s[:, Sample.YAW_ACC] = math.nan
    s[:, Sample.ERR] = math.nan
    return s


def braking(severity_g: float = 1.1, onset: float = 1.0, duration: float = 2.0, rise: float = 0.3,
            length: float = 4.0, rate: float = 1000.0) -> np.ndarray:
    """Straight-line braking: deceleration severity_g [g] from onset [s] for duration [s]."""
    s = _blank(length, rate)
    t = s[:, Sample.T]
    level = _ramp(t, onset, rise) - _ramp(t, onset + duration, rise)
    s[:, Sample.AX] = -severity_g * G * level
    return s


def lane_change(severity_g: float = 0.5, onset: float = 1.0, duration: float = 2.0, left_first: bool = True,
                speed: float = 13.9, length: float = 4.0, rate: float = 1000.0) -> np.ndarray:
    """Single lane change: one full sine of lateral acceleration over duration [s].

    Positive lateral acceleration (left, REP 103) first when left_first.
    speed [m/s] sets the yaw rate a_y / v.
    """
    s = _blank(length, rate)
    t = s[:, Sample.T]
    sign = 1.0 if left_first else -1.0
    phase = np.clip((t - onset) / duration, 0.0, 1.0)
    s[:, Sample.AY] = sign * severity_g * G * np.sin(2.0 * math.pi * phase)
    s[:, Sample.YAW_RATE] = s[:, Sample.AY] / speed
    return s


def combined(severity_g: float = 0.5, onset: float = 1.0, duration: float = 2.0, left_first: bool = True,
             speed: float = 13.9, braking_severity_g: float | None = None, rise: float = 0.3,
             length: float = 4.0, rate: float = 1000.0) -> np.ndarray:
    """Lane change with simultaneous braking (the thesis's 'combined' manoeuvre)."""
    s = lane_change(severity_g, onset, duration, left_first, speed, length, rate)
    b = braking(severity_g if braking_severity_g is None else braking_severity_g, onset, duration, rise, length, rate)
    s[:, Sample.AX] = b[:, Sample.AX]
    return s


GENERATORS = {"braking": braking, "lane-change": lane_change, "combined": combined}
