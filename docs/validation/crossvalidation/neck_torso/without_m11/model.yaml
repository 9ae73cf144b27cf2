# Occupant model constants. Every leaf: value, unit, source.
# Sources: "thesis §x.y" = section of the thesis (Cyrén & Johansson 2018, docs/model.md), "ref" = the
# published volunteer figures of config/calibration_targets.yaml,
# "assumed" = our choice, with the reason. Lengths of the SAFER HBM are not in the thesis:
# they are anthropometric estimates for a seated 50th-percentile male (assumed).
# Belt, seat and arms points are written for a RIGHT-hand seat (outboard = -y);
# the loader mirrors them for a left-hand seat (driver LHD, passenger RHD).
gravity: {value: 9.81, unit: m/s^2, source: "thesis footnote 4"}

body:
  upper_body_mass: {value: 46.0, unit: kg, source: "thesis §3.1.1 (SAFER HBM upper body)"}
  head_mass: {value: 6.0, unit: kg, source: "thesis §3.1.1 (double pendulum: head 6 kg, sternum 40 kg)"}
  sternum_distance: {value: 0.40, unit: m, source: "assumed: hip point to mid-sternum projected on the hip-T1 line, seated 50th male"}
  t1_distance: {value: 0.53, unit: m, source: "assumed: hip point to T1, seated 50th male (sitting shoulder height ~0.59 m minus H-point height)"}
  head_distance_single: {value: 0.72, unit: m, source: "assumed: hip point to head CoG (single pendulum line)"}
  t1_head_distance: {value: 0.20, unit: m, source: "assumed: T1 to head CoG, 50th male"}
  stature: {value: 1.75, unit: m, source: "assumed: the occupant is the reference body, AM50 (config/bodies.yaml; --body, the node's body parameter): equal to reference_stature, so the values above are used as they are"}
  mass: {value: 77.0, unit: kg, source: "assumed: the occupant is the reference body, AM50 (config/bodies.yaml): equal to reference_mass"}
  reference_stature: {value: 1.75, unit: m, source: "assumed: the size of the body the masses and lengths above describe, the SAFER HBM's 50th-percentile male (THUMS AM50 size, 1.75 m, 77 kg); the occupant is scaled from it (docs/model.md, Occupant size)"}
  reference_mass: {value: 77.0, unit: kg, source: "assumed: THUMS AM50 size (see reference_stature)"}

neck:
  reference: {value: torso, unit: "-", source: "assumed: only the torso-relative neck lets an ERR pull reduce the head more than T1, as published (O13; docs/model.md); vehicle = the thesis's spring on theta2 against the vehicle (thesis §3.1.1), torso = on (theta2 - theta1) - (theta2_0 - theta1_0)"}

muscles:
  rest_posture: {value: hold, unit: "-", source: "assumed: postural tone; the muscles alone hold the initial posture against gravity, as the posture controllers of active human models hold their reference posture (docs/model.md); initial = the thesis (§3.1.1)"}
  torso_torque_limit: {value: 283.138, unit: N*m, source: "calibrated: occupant calibrate against config/calibration_targets.yaml (docs/validation/calibration.md)"}

posture:
  theta1: {value: 104.0, unit: deg, source: "thesis §3.1 (104 deg to the longitudinal axis)"}
  phi: {value: 90.0, unit: deg, source: "assumed: no sideways lean (rod in the vertical x-z plane)"}
  theta2: {value: 80.0, unit: deg, source: "assumed: head rod leans 10 deg forward of vertical (head CoG ahead of T1)"}

vehicle:
  sensor_to_hip_x: {value: 0.0, unit: m, source: "assumed: sensor at the hip point unless a recording says otherwise"}
  sensor_to_hip_y: {value: 0.0, unit: m, source: "assumed: sensor at the hip point unless a recording says otherwise"}
  yaw_filter_tau: {value: 0.02, unit: s, source: "assumed: time constant of the filtered yaw-rate derivative (suppresses 1 kHz gyro noise, 8 Hz cut-off)"}

seat:
  enabled: {value: true, unit: "-", source: "thesis §3.1.2"}
  back_angle: {value: 104.0, unit: deg, source: "thesis §3.1.2 (set to the pendulum's initial angle)"}
  stiffness: {value: 15000.0, unit: N/m, source: "assumed: LS-DYNA V60 seat-back curve not published (thesis §3.1.2); 46 kg at 1 m/s stopped in ~55 mm"}
  damping: {value: 300.0, unit: N*s/m, source: "assumed: light damping so contact does not ring (not in thesis §3.1.2)"}

belt:
  enabled: {value: true, unit: "-", source: "thesis §3.1.2"}
  d_ring: {value: [-0.30, -0.20, 0.60], unit: m, source: "assumed: B-pillar upper anchorage behind, outboard and above the hip point"}
  buckle: {value: [-0.05, 0.20, 0.05], unit: m, source: "assumed: inboard buckle at hip height"}
  lock_acceleration: {value: 4.4145, unit: m/s^2, source: "thesis §2.3, 3.1.2 (0.45 g)"}
  lock_sensing: {value: resultant, unit: "-", source: "assumed: how a vehicle-sensitive retractor's ball or pendulum sensor reads the acceleration (docs/model.md); per_component = thesis §3.1.2 reading, resultant = the horizontal acceleration's magnitude"}
  lock_payout_rate: {value: 0.08, unit: m/s, source: "thesis §3.1.2 (80 mm/s)"}
  film_spool_slack: {value: 0.0493591, unit: m, source: "calibrated: occupant calibrate against config/calibration_targets.yaml (docs/validation/calibration.md)"}
  unlock_hold: {value: 0.2, unit: s, source: "assumed: release after 0.2 s of low acceleration, low pay-out rate and slack belt"}
  force_elongation:
    elongation: {value: [0.0, 0.1], unit: m, source: "calibrated: occupant calibrate against config/calibration_targets.yaml (docs/validation/calibration.md): the chest under the belt at 14.35 N/mm, within the 10-25 N/mm of quasi-static belt loading; the table derived from it (docs/model.md, Belt characteristic): webbing 7 % strain at 11.1 kN over the belt path plus 0.8 m to the retractor, in series with the chest"}
    force: {value: [0.0, 3448.5], unit: N, source: "calibrated: occupant calibrate against config/calibration_targets.yaml (docs/validation/calibration.md): the chest under the belt at 14.35 N/mm, within the 10-25 N/mm of quasi-static belt loading; the table derived from it (docs/model.md, Belt characteristic): webbing 7 % strain at 11.1 kN over the belt path plus 0.8 m to the retractor, in series with the chest"}

err:
  activation_time: {value: null, unit: s, source: "assumed: none; trigger by the input's err signal or set a time"}
  peak_force: {value: 170.0, unit: N, source: "thesis §3.3.1, 3.3.2 (170 N)"}
  ramp_slope: {value: 1700.0, unit: N/s, source: "assumed: 0.1 s to peak (thesis §3.1.2 Fig. 3.8 shape, slope varied in thesis §3.4.4)"}
  duration: {value: 2.0, unit: s, source: "assumed: held through the manoeuvre (thesis §3.1.2)"}

arms:
  enabled: {value: true, unit: "-", source: "thesis §3.1.2 (driver only)"}
  wheel: {value: [0.45, 0.0, 0.35], unit: m, source: "assumed: steering-wheel grip centre ahead of the sternum"}
  stiffness: {value: 4516.09, unit: N/m, source: "calibrated: occupant calibrate against config/calibration_targets.yaml (docs/validation/calibration.md)"}
  damping: {value: 928.975, unit: N*s/m, source: "calibrated: occupant calibrate against config/calibration_targets.yaml (docs/validation/calibration.md)"}
  force_limit: {value: 381.786, unit: N, source: "calibrated: occupant calibrate against config/calibration_targets.yaml (docs/validation/calibration.md)"}

numerics:
  dt: {value: 0.001, unit: s, source: "assumed: largest integration step (inputs up to 1 kHz take one step per sample); accuracy against RK4 at 0.25 ms shown by test"}
  method: {value: verlet, unit: "-", source: "assumed: velocity Verlet, one force evaluation per step (docs/model.md); rk4 = classical RK4 (the thesis's ODE4, thesis §3), four"}
  max_rate: {value: 60.0, unit: rad/s, source: "assumed: a state faster than this is treated as diverged"}
  max_sample_gap: {value: 10.0, unit: s, source: "assumed: a longer gap between input samples is refused (it would integrate an unobserved vehicle for minutes)"}
