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
NeckReference = Literal["vehicle", "torso"]
LockSensing = Literal["per_component", "resultant"]
# hold: the muscles' rest posture is solved so that the muscles alone hold the initial posture
# against gravity (postural tone); initial: the springs rest at the initial posture (the thesis)
MuscleRest = Literal["hold", "initial"]
MUSCLE_RESTS: tuple[MuscleRest, ...] = ("hold", "initial")
NECK_REFERENCES: tuple[NeckReference, ...] = ("vehicle", "torso")
# verlet: velocity Verlet, one force evaluation per step; rk4: classical Runge-Kutta, four (_integration.py)
IntegrationMethod = Literal["verlet", "rk4"]
INTEGRATION_METHODS: tuple[IntegrationMethod, ...] = ("verlet", "rk4")
LOCK_SENSINGS: tuple[LockSensing, ...] = ("per_component", "resultant")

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
    """Initial posture [rad]: polar angles from +X, azimuth about +X (the static equilibrium starts here)."""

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
    # per_component: locks when -ax or |ay| at the hip exceeds lock_acceleration;
    # resultant: when |(ax, ay)| does (a vehicle-sensitive ball or pendulum sensor)
    lock_sensing: LockSensing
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
    force_limit: float = math.inf  # [N] largest bracing or pulling force of the arms


@dataclass(frozen=True)
class BodyScale:
    """The occupant relative to the reference body the configuration's values describe.

    The relations (derived in docs/model.md, "Occupant size") are those of dimensional
    similarity at equal acceleration: every length scales with stature (ratio λ), every
    segment mass with body mass (ratio μ, constant segment mass fractions), and the
    muscles so that a scaled occupant answers the same acceleration with the same
    angles: the same k/(m g L) and damping ratio, natural frequencies ∝ √(g/L):

        rotational stiffness, torque limit   × μ λ        (torque ∝ m g L)
        rotational damping                   × μ λ^1.5    (2 ζ √(k I), I ∝ m L²)
        arm stiffness                        × μ / λ      (force ∝ m a, deflection ∝ L)
        arm damping                          × μ / √λ     (2 ζ √(k m))
        arm force limit                      × μ          (force ∝ m a)

    The seat, belt and ERR are the vehicle's and keep their values. λ = μ = 1 returns
    the inputs themselves, so the reference body is reproduced bit for bit.
    """

    length: float = 1.0  # λ = stature / reference stature [-]
    mass: float = 1.0  # μ = body mass / reference body mass [-]

    @property
    def identity(self) -> bool:
        return self.length == 1.0 and self.mass == 1.0

    @property
    def torque(self) -> float:
        """Factor of rotational stiffness and of the torso torque limit."""
        return self.mass * self.length

    @property
    def arms_factors(self) -> tuple[float, float, float]:
        """(stiffness, damping, force limit) factors of the arms."""
        return self.mass / self.length, self.mass / math.sqrt(self.length), self.mass

    def body(self, b: Body) -> Body:
        if self.identity:
            return b
        return replace(b, sternum_mass=b.sternum_mass * self.mass, head_mass=b.head_mass * self.mass,
                       sternum_distance=b.sternum_distance * self.length, t1_distance=b.t1_distance * self.length,
                       head_distance=b.head_distance * self.length)

    def parameters(self, ps: ParameterSet) -> ParameterSet:
        """A parameter set of the reference body as this body's (gamma_seat is the seat's)."""
        if self.identity:
            return ps
        k, c = self.torque, self.mass * self.length ** 1.5
        return replace(ps, stiffness=(ps.stiffness[0] * k, ps.stiffness[1] * k, ps.stiffness[2] * k),
                       damping=(ps.damping[0] * c, ps.damping[1] * c, ps.damping[2] * c))

    def arms(self, a: Arms) -> Arms:
        if self.identity:
            return a
        k, c, f = self.arms_factors
        return replace(a, stiffness=a.stiffness * k, damping=a.damping * c, force_limit=a.force_limit * f)

    def torque_limit(self, limit: float) -> float:
        return limit if self.identity else limit * self.torque


REFERENCE = BodyScale()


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
    dt: float  # maximum integration step [s]
    max_rate: float  # divergence limit [rad/s]
    max_sample_gap: float  # longest accepted time between two input samples [s]
    # vehicle: the theta2 spring-damper acts on theta2 - theta2_0 (the thesis);
    # torso: on (theta2 - theta1) - (theta2_0 - theta1_0), the head relative to the torso
    neck_reference: NeckReference = "vehicle"
    muscle_rest: MuscleRest = "initial"
    torso_torque_limit: float = math.inf  # [N m] largest torque of the torso's (theta1) muscle spring
    method: IntegrationMethod = "verlet"
    # the occupant relative to the reference body the parameter sets describe (BodyScale);
    # body, parameters, arms and torso_torque_limit above are already scaled
    body_scale: BodyScale = REFERENCE
    source: dict[str, str] = field(default_factory=dict, compare=False)

    @property
    def outboard_sign(self) -> float:
        """-1 when the occupant sits on the right (D-ring at -Y), +1 on the left."""
        right_seat = (self.occupant == "passenger") == (self.drive == "lhd")
        return -1.0 if right_seat else 1.0

    def with_parameters(self, parameters: ParameterSet) -> ModelConfig:
        """This configuration with a parameter set of the reference body (scaled to this body)."""
        return replace(self, parameters=self.body_scale.parameters(parameters))


def _mirror(v: Vec3, outboard_sign: float) -> Vec3:
    # geometry is written for a right-hand seat (outboard = -Y); mirror for the left
    return (v[0], -outboard_sign * v[1], v[2])


def head_levers(cfg: ModelConfig) -> tuple[float, float]:
    """(a, b) of the head CoG position a e(theta1, phi) + b e(theta2, phi) [m]."""
    if cfg.model == "double":
        return cfg.body.t1_distance, cfg.body.head_distance
    return cfg.body.head_distance, 0.0


def pack(cfg: ModelConfig) -> np.ndarray:
    """Flat parameter vector (N_PARAM,) for the kernel, without initial positions."""
    P = L.Param
    p = np.zeros(L.N_PARAM)
    double = cfg.model == "double"
    b = cfg.body
    p[P.NDOF] = 3.0 if double else 2.0
    if double:
        p[P.STERNUM_MASS], p[P.HEAD_MASS] = b.sternum_mass, b.head_mass
    else:
        # the single pendulum carries the whole upper-body mass at the sternum
        p[P.STERNUM_MASS], p[P.HEAD_MASS] = b.sternum_mass + b.head_mass, 0.0
    p[P.HEAD_A], p[P.HEAD_B] = head_levers(cfg)
    p[P.STERNUM_DISTANCE], p[P.T1_DISTANCE] = b.sternum_distance, b.t1_distance
    ps = cfg.parameters
    posture = (cfg.posture.theta1, cfg.posture.phi, cfg.posture.theta2)
    p[L.INIT_POSTURE] = posture
    # the rest posture of "hold" is solved with the static equilibrium (stepper.initial_state)
    p[L.REST_POSTURE] = posture
    p[P.REST_HOLD] = float(cfg.muscle_rest == "hold")
    p[P.TORSO_TORQUE_LIMIT] = cfg.torso_torque_limit
    # theta2 is inert in the single pendulum: no spring or damper on it
    p[L.STIFFNESS] = ps.stiffness if double else (ps.stiffness[0], ps.stiffness[1], 0.0)
    p[L.DAMPING] = ps.damping if double else (ps.damping[0], ps.damping[1], 0.0)
    p[P.NECK_TORSO] = float(cfg.neck_reference == "torso")
    p[P.GRAVITY] = cfg.gravity
    p[P.HIP_X], p[P.HIP_Y] = cfg.sensor_to_hip
    p[P.YAW_TAU] = cfg.yaw_filter_tau
    p[P.DT] = cfg.dt
    p[P.METHOD] = L.METHOD_RK4 if cfg.method == "rk4" else L.METHOD_VERLET
    p[P.MAX_RATE] = cfg.max_rate
    s = cfg.seat
    p[P.SEAT_ON] = float(s.enabled)
    p[P.SEAT_BETA], p[P.SEAT_GAMMA] = s.back_angle, ps.gamma_seat
    p[P.SEAT_K], p[P.SEAT_C] = s.stiffness, s.damping
    p[P.SEAT_COS_BETA], p[P.SEAT_SIN_BETA] = math.cos(s.back_angle), math.sin(s.back_angle)
    p[P.SEAT_COS_GAMMA], p[P.SEAT_SIN_GAMMA] = math.cos(ps.gamma_seat), math.sin(ps.gamma_seat)
    bl = cfg.belt
    p[P.BELT_ON] = float(bl.enabled)
    d_ring, buckle, wheel = anchors(cfg)
    p[L.DRING] = d_ring
    p[L.BUCKLE] = buckle
    p[P.LOCK_ACC], p[P.LOCK_RATE] = bl.lock_acceleration, bl.lock_payout_rate
    p[P.LOCK_RESULTANT] = float(bl.lock_sensing == "resultant")
    p[P.SPOOL_SLACK], p[P.UNLOCK_HOLD] = bl.film_spool_slack, bl.unlock_hold
    n = len(bl.elongation)
    p[P.BELT_N] = n
    p[L.BELT_TABLE_ELONGATIONS][:n] = bl.elongation
    p[L.BELT_TABLE_FORCES][:n] = bl.force
    e = cfg.err
    p[P.ERR_ON] = float(e.enabled and bl.enabled)
    p[P.ERR_T_ACT] = e.activation_time
    p[P.ERR_SLOPE], p[P.ERR_PEAK], p[P.ERR_DURATION] = e.ramp_slope, e.peak_force, e.duration
    a = cfg.arms
    p[P.ARMS_ON] = float(a.enabled and cfg.occupant == "driver")
    p[L.WHEEL] = wheel
    p[P.ARMS_K], p[P.ARMS_C], p[P.ARMS_FMAX] = a.stiffness, a.damping, a.force_limit
    # arms rest length: sternum-to-wheel distance at the initial posture
    sternum = b.sternum_distance * unit_vector(posture[0], posture[1])
    p[P.ARMS_D0] = float(np.linalg.norm(sternum - np.asarray(wheel)))
    return p


def anchors(cfg: ModelConfig) -> tuple[Vec3, Vec3, Vec3]:
    """D-ring, buckle and steering-wheel grip point from the hip [m], vehicle frame, for this seat's side."""
    sign = cfg.outboard_sign
    return _mirror(cfg.belt.d_ring, sign), _mirror(cfg.belt.buckle, sign), _mirror(cfg.arms.wheel, sign)


def unit_vector(theta: float, phi: float) -> np.ndarray:
    """Rod direction e(theta, phi) = (cos theta, sin theta cos phi, sin theta sin phi), vehicle frame."""
    return np.array([math.cos(theta), math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi)])
