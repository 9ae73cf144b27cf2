"""Typed model configuration and its packing into the kernel's flat arrays.

All values are SI (angles in radians here; the YAML files use degrees where a
person reads them, and :mod:`occupant_ros.config` converts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from . import layout as L

ModelKind = Literal["single", "double"]
Occupant = Literal["passenger", "driver"]
Drive = Literal["lhd", "rhd"]
BeltKind = Literal["standard", "err"]

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Body:
    """Point masses and lever lengths measured from the hip point [kg, m]."""

    sternum_mass: float
    head_mass: float  # 0 for the single pendulum (its whole mass sits at the sternum)
    sternum_distance: float  # hip -> sternum along rod 1
    t1_distance: float  # hip -> T1 along rod 1
    head_distance: float  # single: hip -> head CoG on rod 1; double: T1 -> head CoG on rod 2


@dataclass(frozen=True)
class Posture:
    """Initial (spring rest) posture [rad]: polar angles from +X, azimuth about +X."""

    theta1: float
    phi: float
    theta2: float


@dataclass(frozen=True)
class ParameterSet:
    """Tunable muscle and seat parameters (Tables 3.2 / 3.3)."""

    name: str
    stiffness: Vec3  # k_theta1, k_phi, k_theta2 [N m/rad]; k_theta2 = 0 for single
    damping: Vec3  # c_theta1, c_phi, c_theta2 [N m s/rad]
    gamma_seat: float  # seat side-wing opening [rad]


@dataclass(frozen=True)
class Seat:
    enabled: bool
    back_angle: float  # polar angle of the backrest from +X [rad]
    stiffness: float  # [N/m]
    damping: float  # [N s/m]


@dataclass(frozen=True)
class Belt:
    enabled: bool
    d_ring: Vec3  # [m] from the hip, for a right-hand seat (outboard = -Y)
    buckle: Vec3  # [m] from the hip, right-hand seat
    lock_acceleration: float  # [m/s^2]
    lock_payout_rate: float  # [m/s]
    film_spool_slack: float  # [m]
    unlock_hold: float  # [s]
    elongation: tuple[float, ...]  # [m]
    force: tuple[float, ...]  # [N]


@dataclass(frozen=True)
class Err:
    enabled: bool
    activation_time: float  # [s] on the input's time axis; NaN = only the input signal triggers
    ramp_slope: float  # [N/s]
    peak_force: float  # [N]
    duration: float  # [s] from activation to the start of the ramp-down


@dataclass(frozen=True)
class Arms:
    enabled: bool
    wheel: Vec3  # steering-wheel grip point from the hip [m]
    stiffness: float  # [N/m]
    damping: float  # [N s/m]


@dataclass(frozen=True)
class ModelConfig:
    """Everything one simulated occupant needs; build it with occupant_ros.config."""

    model: ModelKind
    occupant: Occupant
    drive: Drive
    belt_kind: BeltKind
    body: Body
    posture: Posture
    parameters: ParameterSet
    seat: Seat
    belt: Belt
    err: Err
    arms: Arms
    gravity: float  # [m/s^2]
    sensor_to_hip: tuple[float, float]  # [m] vehicle frame
    yaw_filter_tau: float  # [s]
    dt: float  # maximum RK4 step [s]
    max_rate: float  # divergence limit [rad/s]
    max_sample_gap: float  # longest accepted time between two input samples [s]
    source: dict[str, str] = field(default_factory=dict, compare=False)

    @property
    def outboard_sign(self) -> float:
        """-1 when the occupant sits on the right (D-ring at -Y), +1 on the left."""
        right_seat = (self.occupant == "passenger") == (self.drive == "lhd")
        return -1.0 if right_seat else 1.0

    def with_parameters(self, parameters: ParameterSet) -> ModelConfig:
        return replace(self, parameters=parameters)


def _mirror(v: Vec3, outboard_sign: float) -> Vec3:
    # geometry is written for a right-hand seat (outboard = -Y); mirror for the left
    return (v[0], -outboard_sign * v[1], v[2])


def pack(cfg: ModelConfig) -> np.ndarray:
    """Flat parameter vector (N_PARAM,) for the kernel, without initial positions."""
    p = np.zeros(L.N_PARAM)
    double = cfg.model == "double"
    b = cfg.body
    p[L.P_NDOF] = 3.0 if double else 2.0
    if double:
        p[L.P_M_S], p[L.P_M_H] = b.sternum_mass, b.head_mass
        p[L.P_A_H], p[L.P_B_H] = b.t1_distance, b.head_distance
    else:
        p[L.P_M_S], p[L.P_M_H] = b.sternum_mass + b.head_mass, 0.0
        p[L.P_A_H], p[L.P_B_H] = b.head_distance, 0.0
    p[L.P_A_S], p[L.P_A_T1] = b.sternum_distance, b.t1_distance
    ps = cfg.parameters
    q0 = (cfg.posture.theta1, cfg.posture.phi, cfg.posture.theta2)
    for i in range(3):
        p[L.P_Q0_0 + i] = q0[i]
        p[L.P_K_0 + i] = ps.stiffness[i] if (double or i < 2) else 0.0
        p[L.P_C_0 + i] = ps.damping[i] if (double or i < 2) else 0.0
    p[L.P_G] = cfg.gravity
    p[L.P_HIP_X], p[L.P_HIP_Y] = cfg.sensor_to_hip
    p[L.P_YAW_TAU] = cfg.yaw_filter_tau
    p[L.P_DT] = cfg.dt
    p[L.P_MAX_RATE] = cfg.max_rate
    s = cfg.seat
    p[L.P_SEAT_ON] = float(s.enabled)
    p[L.P_SEAT_BETA], p[L.P_SEAT_GAMMA] = s.back_angle, ps.gamma_seat
    p[L.P_SEAT_K], p[L.P_SEAT_C] = s.stiffness, s.damping
    p[L.P_SEAT_CB], p[L.P_SEAT_SB] = math.cos(s.back_angle), math.sin(s.back_angle)
    p[L.P_SEAT_CG], p[L.P_SEAT_SG] = math.cos(ps.gamma_seat), math.sin(ps.gamma_seat)
    bl = cfg.belt
    sign = cfg.outboard_sign
    p[L.P_BELT_ON] = float(bl.enabled)
    p[L.P_DRING_X:L.P_DRING_X + 3] = _mirror(bl.d_ring, sign)
    p[L.P_BUCKLE_X:L.P_BUCKLE_X + 3] = _mirror(bl.buckle, sign)
    p[L.P_LOCK_ACC], p[L.P_LOCK_RATE] = bl.lock_acceleration, bl.lock_payout_rate
    p[L.P_SPOOL_SLACK], p[L.P_UNLOCK_HOLD] = bl.film_spool_slack, bl.unlock_hold
    n = len(bl.elongation)
    p[L.P_BELT_N] = n
    p[L.P_BELT_X0:L.P_BELT_X0 + n] = bl.elongation
    p[L.P_BELT_F0:L.P_BELT_F0 + n] = bl.force
    e = cfg.err
    p[L.P_ERR_ON] = float(e.enabled and bl.enabled)
    p[L.P_ERR_T_ACT] = e.activation_time
    p[L.P_ERR_SLOPE], p[L.P_ERR_PEAK], p[L.P_ERR_DURATION] = e.ramp_slope, e.peak_force, e.duration
    a = cfg.arms
    arms_on = a.enabled and cfg.occupant == "driver"
    p[L.P_ARMS_ON] = float(arms_on)
    p[L.P_WHEEL_X:L.P_WHEEL_X + 3] = _mirror(a.wheel, sign)
    p[L.P_ARMS_K], p[L.P_ARMS_C] = a.stiffness, a.damping
    # arms rest length: sternum-to-wheel distance at the spring rest posture
    e1 = unit_vector(q0[0], q0[1])
    st = b.sternum_distance * e1
    p[L.P_ARMS_D0] = float(np.linalg.norm(st - p[L.P_WHEEL_X:L.P_WHEEL_X + 3]))
    return p


def unit_vector(theta: float, phi: float) -> np.ndarray:
    """Rod direction e(theta, phi) = (cos theta, sin theta cos phi, sin theta sin phi), vehicle frame."""
    return np.array([math.cos(theta), math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi)])
