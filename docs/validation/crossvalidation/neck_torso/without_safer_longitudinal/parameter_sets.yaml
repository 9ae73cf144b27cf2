# Muscle spring-damper and seat-width parameter sets (units below, search bounds thesis Tables 3.2/3.3).
# Written by `occupant tune` or `occupant calibrate` (docs/tuning.md); `provenance` records how each set was obtained.
status: calibrated
source: "occupant calibrate: PSO [thesis \xA72.6] of each family's muscle parameters and the shared restraint characteristics\
  \ against config/calibration_targets.yaml; see provenance"
units:
  k_theta: N*m/rad
  k_phi: N*m/rad
  c_theta: N*m*s/rad
  c_phi: N*m*s/rad
  k_theta1: N*m/rad
  k_theta2: N*m/rad
  c_theta1: N*m*s/rad
  c_theta2: N*m*s/rad
  gamma_seat: deg
bounds:
  single:  # thesis Table 3.2
    k_theta: [50, 3000]
    k_phi: [50, 1500]
    c_theta: [10, 400]
    c_phi: [10, 400]
    gamma_seat: [0.1, 10]
  double:  # thesis Table 3.3
    k_theta1: [50, 3000]
    k_phi: [50, 1500]
    k_theta2: [10, 400]
    c_theta1: [10, 400]
    c_phi: [10, 400]
    c_theta2: [10, 400]
    gamma_seat: [0.1, 10]
single:
  SA: {k_theta: 2848.64, k_phi: 983.676, c_theta: 384.078, c_phi: 91.0744, gamma_seat: 8.85584}
  SB: {k_theta: 2855.54, k_phi: 915.854, c_theta: 211.422, c_phi: 82.8991, gamma_seat: 9.03563}
  SC: {k_theta: 2862.47, k_phi: 852.708, c_theta: 116.381, c_phi: 75.4577, gamma_seat: 9.21907}
  SD: {k_theta: 2869.4, k_phi: 793.915, c_theta: 64.0639, c_phi: 68.6842, gamma_seat: 9.40623}
  SE: {k_theta: 2876.36, k_phi: 739.176, c_theta: 35.265, c_phi: 62.5188, gamma_seat: 9.59719}
  SF: {k_theta: 2883.33, k_phi: 688.212, c_theta: 19.4122, c_phi: 56.9068, gamma_seat: 9.79203}
  SG: {k_theta: 2890.32, k_phi: 640.761, c_theta: 10.6858, c_phi: 51.7985, gamma_seat: 9.99082}
double:
  DA: {k_theta1: 1988.64, k_phi: 1487.4, k_theta2: 137.98, c_theta1: 357.609, c_phi: 100.85, c_theta2: 70.0875, gamma_seat: 8.19413}
  DB: {k_theta1: 2103.7, k_phi: 1345.17, k_theta2: 150.147, c_theta1: 357.879, c_phi: 86.9769, c_theta2: 90.0909, gamma_seat: 8.47069}
  DC: {k_theta1: 2225.43, k_phi: 1216.53, k_theta2: 163.388, c_theta1: 358.148, c_phi: 75.0123, c_theta2: 115.803, gamma_seat: 8.75659}
  DD: {k_theta1: 2354.2, k_phi: 1100.2, k_theta2: 177.796, c_theta1: 358.418, c_phi: 64.6935, c_theta2: 148.854, gamma_seat: 9.05214}
  DE: {k_theta1: 2490.42, k_phi: 994.994, k_theta2: 193.475, c_theta1: 358.688, c_phi: 55.7942, c_theta2: 191.338, gamma_seat: 9.35767}
  DF: {k_theta1: 2634.52, k_phi: 899.847, k_theta2: 210.537, c_theta1: 358.958, c_phi: 48.1191, c_theta2: 245.947, gamma_seat: 9.6735}
  DG: {k_theta1: 2786.96, k_phi: 813.799, k_theta2: 229.103, c_theta1: 359.228, c_phi: 41.4998, c_theta2: 316.142, gamma_seat: 10.0}
provenance:
  single:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-20T06:12:01+00:00'
    targets: {file: calibration_targets.yaml, sha256: e6851a4e5dde4b589bf1bc31f41a4f5c1cd75078e0bca0cf29a5b2b63d714e87, excluded_study: safer_longitudinal}
    base: calibration_base/ (model.yaml, parameter_sets.yaml)
    model_options: {neck.reference: torso}
    body: the reference body
    family: set j = A^(1 - j/6) G^(j/6) per muscle parameter; set j follows corridor fraction j/6
    stage: '2: family, restraint of stage 1 fixed'
    seed: 0
    swarm:
      particles: 20
      iterations: 30
      c1: 2.05
      c2: 2.05
      chi: 0.729844
      vmax_fraction_of_range: 0.2
      search_bounds:
        A.k_theta: [437.85564943930626, 3000.0]
        A.k_phi: [50.0, 1500.0]
        A.c_theta: [10.0, 400.0]
        A.c_phi: [10.0, 400.0]
        A.gamma_seat: [0.1, 10.0]
        G.k_theta: [437.85564943930626, 3000.0]
        G.k_phi: [50.0, 1500.0]
        G.c_theta: [10.0, 400.0]
        G.c_phi: [10.0, 400.0]
        G.gamma_seat: [0.1, 10.0]
    restraint: {film_spool_slack: 0.03855, chest_stiffness: 24989.391344, arms_stiffness: 7856.01919, arms_damping: 1725.263176,
      arms_force_limit: 424.767432, torso_torque_limit: 276.253909}
    restraint_units: {film_spool_slack: m, chest_stiffness: N/m, arms_stiffness: N/m, arms_damping: N*s/m, arms_force_limit: N,
      torso_torque_limit: N*m}
    objective: 0.150673
    initial_objective: 0.227674
    family_figures: {lateral_err_head_reduction_right: 0.09073, lateral_err_head_reduction_left: 0.08424, lateral_err_chest_reduction_right: 0.09073,
      lateral_err_chest_reduction_left: 0.08424}
    wall_time_s: 58.9
    reference_note: published figures (calibration_targets.yaml) and reconstructed recordings (bags/)
  double:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-20T06:12:01+00:00'
    targets: {file: calibration_targets.yaml, sha256: e6851a4e5dde4b589bf1bc31f41a4f5c1cd75078e0bca0cf29a5b2b63d714e87, excluded_study: safer_longitudinal}
    base: calibration_base/ (model.yaml, parameter_sets.yaml)
    model_options: {neck.reference: torso}
    body: the reference body
    family: set j = A^(1 - j/6) G^(j/6) per muscle parameter; set j follows corridor fraction j/6
    stage: '1: family + restraint'
    seed: 0
    swarm:
      particles: 20
      iterations: 30
      c1: 2.05
      c2: 2.05
      chi: 0.729844
      vmax_fraction_of_range: 0.2
      search_bounds:
        film_spool_slack: [0.005, 0.06]
        chest_stiffness: [10000.0, 25000.0]
        arms_stiffness: [500.0, 30000.0]
        arms_damping: [20.0, 2000.0]
        arms_force_limit: [50.0, 600.0]
        torso_torque_limit: [60.0, 400.0]
        A.k_theta1: [456.41692153510286, 3000.0]
        A.k_phi: [50.0, 1500.0]
        A.k_theta2: [28.982892171149285, 400.0]
        A.c_theta1: [10.0, 400.0]
        A.c_phi: [10.0, 400.0]
        A.c_theta2: [10.0, 400.0]
        A.gamma_seat: [0.1, 10.0]
        G.k_theta1: [456.41692153510286, 3000.0]
        G.k_phi: [50.0, 1500.0]
        G.k_theta2: [28.982892171149285, 400.0]
        G.c_theta1: [10.0, 400.0]
        G.c_phi: [10.0, 400.0]
        G.c_theta2: [10.0, 400.0]
        G.gamma_seat: [0.1, 10.0]
    restraint: {film_spool_slack: 0.03855, chest_stiffness: 24989.391344, arms_stiffness: 7856.01919, arms_damping: 1725.263176,
      arms_force_limit: 424.767432, torso_torque_limit: 276.253909}
    restraint_units: {film_spool_slack: m, chest_stiffness: N/m, arms_stiffness: N/m, arms_damping: N*s/m, arms_force_limit: N,
      torso_torque_limit: N*m}
    objective: 0.169239
    initial_objective: 0.184639
    family_figures: {lateral_err_head_reduction_right: 0.08927, lateral_err_head_reduction_left: 0.05534, lateral_err_chest_reduction_right: 0.08994,
      lateral_err_chest_reduction_left: 0.05605}
    wall_time_s: 313.8
    reference_note: published figures (calibration_targets.yaml) and reconstructed recordings (bags/)
