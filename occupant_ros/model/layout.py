"""Slots of the flat float64 arrays the compiled kernel works on.

The kernel (numba) takes plain float64 arrays; the IntEnum classes below name
every slot. numba freezes enum members as integer constants when it compiles
(and caches them), so the names cost nothing at run time. Members are numbered
0, 1, 2, ... in the order written; each count is the length of its class.

The packing is private to the model: adapters read body geometry through
:func:`occupant_ros.model.body_points`, not through these slots.
"""

from __future__ import annotations

import enum
from typing import Any


class _Slots(enum.IntEnum):
    """Base of the slot classes: ``enum.auto()`` numbers members from 0."""

    @staticmethod
    def _generate_next_value_(_name: str, _start: int, count: int, _last_values: list[Any]) -> int:
        return count


def span(first: _Slots, last: _Slots) -> slice:
    """Slice over the named slots first..last; they must be consecutive (x, y, z)."""
    members = list(type(first))
    i, j = members.index(first), members.index(last)
    if j - i != last - first:
        raise AssertionError(f"{first!r}..{last!r} are not consecutive slots")
    return slice(int(first), int(last) + 1)


# --- input sample (one row per time stamp) -----------------------------------
class Sample(_Slots):
    T = enum.auto()  # time [s]
    AX = enum.auto()  # longitudinal acceleration at the sensor [m/s^2]
    AY = enum.auto()  # lateral acceleration at the sensor [m/s^2]
    YAW_RATE = enum.auto()  # [rad/s]
    YAW_ACC = enum.auto()  # [rad/s^2]; NaN = derive it from the yaw rate
    ERR = enum.auto()  # ERR trigger signal (0/1); NaN = no signal


N_SAMPLE = len(Sample)
SAMPLE_FIELDS = tuple(member.name.lower() for member in Sample)


# --- continuous state ----------------------------------------------------------
class State(_Slots):
    THETA1 = enum.auto()  # polar angle of the torso rod from +X [rad]
    PHI = enum.auto()  # azimuth of both rods about +X [rad]
    THETA2 = enum.auto()  # polar angle of the head rod from +X [rad]
    THETA1_RATE = enum.auto()  # [rad/s]
    PHI_RATE = enum.auto()
    THETA2_RATE = enum.auto()


N_STATE = len(State)


# --- discrete / bookkeeping state per lane ------------------------------------
class Aux(_Slots):
    STARTED = enum.auto()  # 0 until the first sample fixed the time origin
    PREV_T = enum.auto()  # time of the previous sample [s]
    PREV_AX = enum.auto()  # previous sample's ax at the sensor [m/s^2]
    PREV_AY = enum.auto()  # previous sample's ay [m/s^2]
    PREV_YAW_RATE = enum.auto()  # [rad/s]
    PREV_YAW_ACC = enum.auto()  # given or filtered [rad/s^2]
    LOCKED = enum.auto()  # retractor locked (0/1)
    BELT_REF_LENGTH = enum.auto()  # belt path length at which the elastic force starts [m]
    FREE_TIME = enum.auto()  # time the unlock conditions have held [s]
    ERR_ON = enum.auto()  # ERR activation time [s], NaN = not triggered
    ERR_OFF = enum.auto()  # ERR release time [s] (signal trigger), NaN = not released
    ERR_SIGNAL = enum.auto()  # last ERR input signal (0/1)
    BELT_FORCE = enum.auto()  # last shoulder-belt tension [N]
    ERR_FORCE = enum.auto()  # last ERR force [N]
    QDD_VALID = enum.auto()  # 1: QDD_* hold the accelerations at the current state (velocity Verlet)
    QDD_THETA1 = enum.auto()  # [rad/s^2]
    QDD_PHI = enum.auto()
    QDD_THETA2 = enum.auto()


N_AUX = len(Aux)

# values of Param.METHOD
METHOD_VERLET = 0.0
METHOD_RK4 = 1.0

# the belt's force-elongation table has a fixed number of slots
BELT_TABLE_MAX = 16


# --- parameters per lane ------------------------------------------------------
class Param(_Slots):
    NDOF = enum.auto()  # 2 = single pendulum, 3 = double
    STERNUM_MASS = enum.auto()  # [kg]
    HEAD_MASS = enum.auto()  # [kg] (0 for the single pendulum)
    STERNUM_DISTANCE = enum.auto()  # hip -> sternum along rod 1 [m]
    T1_DISTANCE = enum.auto()  # hip -> T1 along rod 1 [m]
    HEAD_A = enum.auto()  # head = HEAD_A e(theta1, phi) + HEAD_B e(theta2, phi) [m]
    HEAD_B = enum.auto()
    REST_THETA1 = enum.auto()  # muscle springs' rest posture [rad] (Stepper: solved from the initial posture)
    REST_PHI = enum.auto()
    REST_THETA2 = enum.auto()
    INIT_THETA1 = enum.auto()  # configured initial posture [rad]; the static equilibrium starts here
    INIT_PHI = enum.auto()
    INIT_THETA2 = enum.auto()
    REST_HOLD = enum.auto()  # 1: the rest posture is solved so that the muscles alone hold the initial posture
    TORSO_TORQUE_LIMIT = enum.auto()  # largest torque of the theta1 spring [N m] (inf: linear)
    K_THETA1 = enum.auto()  # torsional stiffness [N m/rad]
    K_PHI = enum.auto()
    K_THETA2 = enum.auto()
    C_THETA1 = enum.auto()  # torsional damping [N m s/rad]
    C_PHI = enum.auto()
    C_THETA2 = enum.auto()
    NECK_TORSO = enum.auto()  # 1: the theta2 spring-damper acts on theta2 - theta1 (torso-relative)
    GRAVITY = enum.auto()  # [m/s^2]
    HIP_X = enum.auto()  # sensor -> hip vector, vehicle frame [m]
    HIP_Y = enum.auto()
    YAW_TAU = enum.auto()  # time constant of the yaw-rate derivative filter [s]
    DT = enum.auto()  # maximum integration step [s]
    METHOD = enum.auto()  # integration scheme: METHOD_VERLET or METHOD_RK4
    STABLE_STEP = enum.auto()  # largest step the damping and stiffness allow (0: no limit) [s]
    SEAT_ON = enum.auto()
    SEAT_BETA = enum.auto()  # backrest angle [rad]
    SEAT_GAMMA = enum.auto()  # side-wing opening [rad]
    SEAT_K = enum.auto()  # [N/m]
    SEAT_C = enum.auto()  # [N s/m]
    SEAT_COS_BETA = enum.auto()
    SEAT_SIN_BETA = enum.auto()
    SEAT_COS_GAMMA = enum.auto()
    SEAT_SIN_GAMMA = enum.auto()
    BELT_ON = enum.auto()
    DRING_X = enum.auto()  # D-ring from the hip [m]
    DRING_Y = enum.auto()
    DRING_Z = enum.auto()
    BUCKLE_X = enum.auto()  # buckle from the hip [m]
    BUCKLE_Y = enum.auto()
    BUCKLE_Z = enum.auto()
    LOCK_ACC = enum.auto()  # retractor locking acceleration [m/s^2]
    LOCK_RESULTANT = enum.auto()  # 1: lock on |(ax, ay)|; 0: on -ax and |ay| separately
    LOCK_RATE = enum.auto()  # retractor locking pay-out rate [m/s]
    SPOOL_SLACK = enum.auto()  # film-spool pay-out after locking [m]
    UNLOCK_HOLD = enum.auto()  # [s]
    ERR_ON = enum.auto()
    ERR_T_ACT = enum.auto()  # activation time [s], NaN = signal only
    ERR_SLOPE = enum.auto()  # [N/s]
    ERR_PEAK = enum.auto()  # [N]
    ERR_DURATION = enum.auto()  # [s]
    ARMS_ON = enum.auto()
    WHEEL_X = enum.auto()  # steering-wheel grip point from the hip [m]
    WHEEL_Y = enum.auto()
    WHEEL_Z = enum.auto()
    ARMS_K = enum.auto()  # [N/m]
    ARMS_C = enum.auto()  # [N s/m]
    ARMS_D0 = enum.auto()  # rest length [m]
    ARMS_FMAX = enum.auto()  # largest force the arms brace or pull with [N] (inf: no limit)
    HEAD0_X = enum.auto()  # initial (static-equilibrium) positions from the hip [m]
    HEAD0_Y = enum.auto()
    HEAD0_Z = enum.auto()
    T1_0_X = enum.auto()
    T1_0_Y = enum.auto()
    T1_0_Z = enum.auto()
    STERNUM0_X = enum.auto()
    STERNUM0_Y = enum.auto()
    STERNUM0_Z = enum.auto()
    MAX_RATE = enum.auto()  # divergence limit on |qdot| [rad/s]
    BELT_N = enum.auto()  # number of points in the force-elongation table
    BELT_TABLE_ELONGATION = enum.auto()  # first of BELT_TABLE_MAX elongations [m]
    BELT_TABLE_FORCE = BELT_TABLE_ELONGATION + BELT_TABLE_MAX  # type: ignore[operator]  # an int here; first of BELT_TABLE_MAX forces [N]


N_PARAM = Param.BELT_TABLE_FORCE + BELT_TABLE_MAX


# --- per-sample output row ----------------------------------------------------
class Out(_Slots):
    HEAD_X = enum.auto()  # head CoG displacement from the initial posture [m]
    HEAD_Y = enum.auto()
    HEAD_Z = enum.auto()
    T1_X = enum.auto()  # T1 displacement [m]
    T1_Y = enum.auto()
    T1_Z = enum.auto()
    CHEST_X = enum.auto()  # sternum point displacement [m]
    CHEST_Y = enum.auto()
    CHEST_Z = enum.auto()
    BELT_FORCE = enum.auto()  # shoulder-belt tension [N]
    THETA1 = enum.auto()  # generalized coordinates [rad]
    PHI = enum.auto()
    THETA2 = enum.auto()
    LOCKED = enum.auto()  # 0/1
    ERR_FORCE = enum.auto()  # [N]
    DIVERGED = enum.auto()  # 0/1


N_OUT = len(Out)

# (x, y, z) and (theta1, phi, theta2) groups as slices, for the Python side
HEAD_OUT = span(Out.HEAD_X, Out.HEAD_Z)
T1_OUT = span(Out.T1_X, Out.T1_Z)
CHEST_OUT = span(Out.CHEST_X, Out.CHEST_Z)
Q_OUT = span(Out.THETA1, Out.THETA2)
Q_STATE = span(State.THETA1, State.THETA2)
REST_POSTURE = span(Param.REST_THETA1, Param.REST_THETA2)
INIT_POSTURE = span(Param.INIT_THETA1, Param.INIT_THETA2)
STIFFNESS = span(Param.K_THETA1, Param.K_THETA2)
DAMPING = span(Param.C_THETA1, Param.C_THETA2)
DRING = span(Param.DRING_X, Param.DRING_Z)
BUCKLE = span(Param.BUCKLE_X, Param.BUCKLE_Z)
WHEEL = span(Param.WHEEL_X, Param.WHEEL_Z)
HEAD0 = span(Param.HEAD0_X, Param.HEAD0_Z)
T1_0 = span(Param.T1_0_X, Param.T1_0_Z)
STERNUM0 = span(Param.STERNUM0_X, Param.STERNUM0_Z)
BELT_TABLE_ELONGATIONS = slice(int(Param.BELT_TABLE_ELONGATION), int(Param.BELT_TABLE_ELONGATION) + BELT_TABLE_MAX)
BELT_TABLE_FORCES = slice(int(Param.BELT_TABLE_FORCE), int(Param.BELT_TABLE_FORCE) + BELT_TABLE_MAX)


# --- per-run summary row (_summaries.run_summaries_*), reduced inside the sample loop
class Summary(_Slots):
    """Per tracked point (head, chest, T1): the peak x and y displacement (the
    signed value of largest magnitude) and the peak horizontal resultant
    sqrt(x^2 + y^2) [m], each followed by the sample time of that peak [s]."""

    HEAD_X_PEAK = enum.auto()
    HEAD_X_PEAK_TIME = enum.auto()
    HEAD_Y_PEAK = enum.auto()
    HEAD_Y_PEAK_TIME = enum.auto()
    HEAD_XY_PEAK = enum.auto()
    HEAD_XY_PEAK_TIME = enum.auto()
    CHEST_X_PEAK = enum.auto()
    CHEST_X_PEAK_TIME = enum.auto()
    CHEST_Y_PEAK = enum.auto()
    CHEST_Y_PEAK_TIME = enum.auto()
    CHEST_XY_PEAK = enum.auto()
    CHEST_XY_PEAK_TIME = enum.auto()
    T1_X_PEAK = enum.auto()
    T1_X_PEAK_TIME = enum.auto()
    T1_Y_PEAK = enum.auto()
    T1_Y_PEAK_TIME = enum.auto()
    T1_XY_PEAK = enum.auto()
    T1_XY_PEAK_TIME = enum.auto()
    HEAD_X_CRASH = enum.auto()  # head displacement at the crash time, linear between samples [m] (NaN: none)
    HEAD_Y_CRASH = enum.auto()
    HEAD_XY_CRASH = enum.auto()
    BELT_FORCE_PEAK = enum.auto()  # peak shoulder-belt tension [N]
    BELT_FORCE_PEAK_TIME = enum.auto()  # [s]
    LOCK_TIME = enum.auto()  # first sample time with the retractor locked [s] (NaN: never)
    DIVERGED = enum.auto()  # 0/1; the peaks cover the samples before divergence
    DIVERGED_TIME = enum.auto()  # [s] (NaN: did not diverge)
    END_TIME = enum.auto()  # time of the last sample taken into the summary [s]


N_SUMMARY = len(Summary)
SUMMARY_FIELDS = tuple(member.name.lower() for member in Summary)
