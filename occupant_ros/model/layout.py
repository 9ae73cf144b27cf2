"""Index layout of the flat arrays the compiled kernel works on.

The kernel (numba) takes plain float64 arrays; these module constants name
their slots. numba freezes module-level integers at compile time, so the names
cost nothing at run time.
"""

# --- input sample (one row per time stamp) -----------------------------------
S_T, S_AX, S_AY, S_YAW_RATE, S_YAW_ACC, S_ERR = range(6)
N_SAMPLE = 6
SAMPLE_FIELDS = ("t", "ax", "ay", "yaw_rate", "yaw_acc", "err")

# --- continuous state: q = (theta1, phi, theta2), then qdot -------------------
N_Q = 3
N_STATE = 6

# --- discrete / bookkeeping state per lane ------------------------------------
(
    A_STARTED,  # 0 until the first sample fixed the time origin
    A_T,  # time of the previous sample [s]
    A_AX,  # previous sample's ax [m/s^2] (sensor)
    A_AY,  # previous sample's ay [m/s^2]
    A_YAW_RATE,  # previous yaw rate [rad/s]
    A_YAW_ACC,  # previous yaw acceleration (given or filtered) [rad/s^2]
    A_LOCKED,  # retractor locked (0/1)
    A_L_REF,  # belt length at which elastic force starts [m]
    A_FREE_TIME,  # time the unlock conditions have held [s]
    A_ERR_ON,  # ERR activation time [s], NaN = not triggered
    A_ERR_OFF,  # ERR release time [s] (signal trigger), NaN = not released
    A_ERR_SIGNAL,  # last ERR input signal (0/1)
    A_BELT_FORCE,  # last belt tension [N]
    A_ERR_FORCE,  # last ERR force [N]
) = range(14)
N_AUX = 14

# --- parameters per lane ------------------------------------------------------
_names = [
    "NDOF",  # 2 = single pendulum, 3 = double
    "M_S",  # sternum point mass [kg]
    "M_H",  # head point mass [kg] (0 for the single pendulum)
    "A_S",  # hip -> sternum distance along rod 1 [m]
    "A_T1",  # hip -> T1 distance along rod 1 [m]
    "A_H",  # head = A_H * e(theta1) + B_H * e(theta2) [m]
    "B_H",
    "Q0_0", "Q0_1", "Q0_2",  # spring rest posture [rad]
    "K_0", "K_1", "K_2",  # torsional stiffness [N m/rad]
    "C_0", "C_1", "C_2",  # torsional damping [N m s/rad]
    "G",  # gravitational acceleration [m/s^2]
    "HIP_X", "HIP_Y",  # sensor -> hip vector, vehicle frame [m]
    "YAW_TAU",  # time constant of the yaw-rate derivative filter [s]
    "DT",  # maximum RK4 step [s]
    "SEAT_ON", "SEAT_BETA", "SEAT_GAMMA", "SEAT_K", "SEAT_C",
    "SEAT_CB", "SEAT_SB", "SEAT_CG", "SEAT_SG",  # cos/sin of beta and gamma
    "BELT_ON", "DRING_X", "DRING_Y", "DRING_Z", "BUCKLE_X", "BUCKLE_Y", "BUCKLE_Z",
    "LOCK_ACC", "LOCK_RATE", "SPOOL_SLACK", "UNLOCK_HOLD",
    "ERR_ON", "ERR_T_ACT", "ERR_SLOPE", "ERR_PEAK", "ERR_DURATION",
    "ARMS_ON", "WHEEL_X", "WHEEL_Y", "WHEEL_Z", "ARMS_K", "ARMS_C", "ARMS_D0",
    "HEAD0_X", "HEAD0_Y", "HEAD0_Z", "T10_X", "T10_Y", "T10_Z",  # initial positions [m]
    "MAX_RATE",  # divergence limit on |qdot| [rad/s]
    "BELT_N",  # number of points in the force-elongation table
]
for _i, _n in enumerate(_names):
    globals()["P_" + _n] = _i
BELT_TABLE_MAX = 16
P_BELT_X0 = len(_names)  # elongation [m], BELT_TABLE_MAX slots
P_BELT_F0 = P_BELT_X0 + BELT_TABLE_MAX  # force [N], BELT_TABLE_MAX slots
N_PARAM = P_BELT_F0 + BELT_TABLE_MAX
PARAM_NAMES = tuple(_names)
del _i, _n, _names

# --- per-sample output row ----------------------------------------------------
(
    O_HEAD_X, O_HEAD_Y, O_HEAD_Z,
    O_T1_X, O_T1_Y, O_T1_Z,
    O_BELT, O_Q0, O_Q1, O_Q2,
    O_LOCKED, O_ERR, O_DIVERGED,
) = range(13)
N_OUT = 13

# --- per-run summary row (kernel.run_summaries), reduced inside the sample loop --
# Per tracked point (head, T1): peak x, y (the signed value of largest
# magnitude) and horizontal resultant sqrt(x^2 + y^2) of the displacement [m],
# each followed by the sample time of that peak [s].
SUMMARY_POINTS = ("head", "t1")
SUMMARY_PEAK_FIELDS = ("x_peak", "x_peak_time", "y_peak", "y_peak_time", "xy_peak", "xy_peak_time")
R_HEAD = 0
R_T1 = R_HEAD + len(SUMMARY_PEAK_FIELDS)
(
    R_HEAD_X_CRASH,  # head displacement at the crash time, linear between samples [m] (NaN: none)
    R_HEAD_Y_CRASH,
    R_HEAD_XY_CRASH,
    R_BELT_PEAK,  # peak shoulder-belt tension [N]
    R_BELT_PEAK_TIME,  # [s]
    R_LOCK_TIME,  # first sample time with the retractor locked [s] (NaN: never)
    R_DIVERGED,  # 0/1; peaks cover the samples before divergence
    R_DIVERGED_TIME,  # [s] (NaN: did not diverge)
    R_END_TIME,  # time of the last sample taken into the summary [s]
) = range(R_T1 + len(SUMMARY_PEAK_FIELDS), R_T1 + len(SUMMARY_PEAK_FIELDS) + 9)
N_SUMMARY = R_END_TIME + 1
SUMMARY_FIELDS = tuple(f"{pt}_{f}" for pt in SUMMARY_POINTS for f in SUMMARY_PEAK_FIELDS) + (
    "head_x_crash", "head_y_crash", "head_xy_crash", "belt_force_peak", "belt_force_peak_time",
    "lock_time", "diverged", "diverged_time", "end_time",
)
