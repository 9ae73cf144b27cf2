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
  SA: {k_theta: 1202.41, k_phi: 923.464, c_theta: 35.8027, c_phi: 83.9389, gamma_seat: 9.99989}
  SB: {k_theta: 1221.2, k_phi: 850.441, c_theta: 30.2972, c_phi: 71.3157, gamma_seat: 9.97008}
  SC: {k_theta: 1240.29, k_phi: 783.191, c_theta: 25.6383, c_phi: 60.5908, gamma_seat: 9.94037}
  SD: {k_theta: 1259.68, k_phi: 721.26, c_theta: 21.6959, c_phi: 51.4788, gamma_seat: 9.91074}
  SE: {k_theta: 1279.36, k_phi: 664.226, c_theta: 18.3596, c_phi: 43.7371, gamma_seat: 9.8812}
  SF: {k_theta: 1299.36, k_phi: 611.702, c_theta: 15.5364, c_phi: 37.1597, gamma_seat: 9.85175}
  SG: {k_theta: 1319.67, k_phi: 563.331, c_theta: 13.1473, c_phi: 31.5714, gamma_seat: 9.82239}
double:
  DA: {k_theta1: 1536.04, k_phi: 1312.37, k_theta2: 40.5501, c_theta1: 157.685, c_phi: 86.4127, c_theta2: 104.814, gamma_seat: 10.0}
  DB: {k_theta1: 1454.48, k_phi: 1215.07, k_theta2: 51.0533, c_theta1: 156.676, c_phi: 79.4392, c_theta2: 81.2319, gamma_seat: 9.99999}
  DC: {k_theta1: 1377.25, k_phi: 1124.98, k_theta2: 64.2771, c_theta1: 155.673, c_phi: 73.0284, c_theta2: 62.9554, gamma_seat: 9.99998}
  DD: {k_theta1: 1304.12, k_phi: 1041.57, k_theta2: 80.9259, c_theta1: 154.677, c_phi: 67.1349, c_theta2: 48.791, gamma_seat: 9.99997}
  DE: {k_theta1: 1234.87, k_phi: 964.339, k_theta2: 101.887, c_theta1: 153.687, c_phi: 61.7171, c_theta2: 37.8134, gamma_seat: 9.99996}
  DF: {k_theta1: 1169.3, k_phi: 892.838, k_theta2: 128.278, c_theta1: 152.704, c_phi: 56.7365, c_theta2: 29.3057, gamma_seat: 9.99994}
  DG: {k_theta1: 1107.21, k_phi: 826.639, k_theta2: 161.504, c_theta1: 151.727, c_phi: 52.1578, c_theta2: 22.7121, gamma_seat: 9.99993}
provenance:
  single:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-20T06:22:07+00:00'
    targets: {file: calibration_targets.yaml, sha256: e6851a4e5dde4b589bf1bc31f41a4f5c1cd75078e0bca0cf29a5b2b63d714e87, excluded_study: graz}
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
        A.k_theta: [418.4009862118086, 3000.0]
        A.k_phi: [50.0, 1500.0]
        A.c_theta: [10.0, 400.0]
        A.c_phi: [10.0, 400.0]
        A.gamma_seat: [0.1, 10.0]
        G.k_theta: [418.4009862118086, 3000.0]
        G.k_phi: [50.0, 1500.0]
        G.c_theta: [10.0, 400.0]
        G.c_phi: [10.0, 400.0]
        G.gamma_seat: [0.1, 10.0]
    restraint: {film_spool_slack: 0.049941, chest_stiffness: 19116.261781, arms_stiffness: 5350.915367, arms_damping: 20.0,
      arms_force_limit: 286.730843, torso_torque_limit: 337.382037}
    restraint_units: {film_spool_slack: m, chest_stiffness: N/m, arms_stiffness: N/m, arms_damping: N*s/m, arms_force_limit: N,
      torso_torque_limit: N*m}
    objective: 0.215398
    initial_objective: 0.346269
    family_figures: {passenger_head_peak: 0.19018, passenger_chest_peak: 0.10566, driver_head_peak: 0.11052, driver_chest_peak: 0.0614,
      plotted_head_peak_no1: 0.19018, err_head_reduction_male: 0.07122, err_t1_reduction_male: 0.05242, err_head_reduction_female: 0.06836,
      err_t1_reduction_female: 0.05032, lateral_err_head_reduction_right: 0.08438, lateral_err_head_reduction_left: 0.07649,
      lateral_err_chest_reduction_right: 0.08438, lateral_err_chest_reduction_left: 0.07649, passenger_driver_head_ratio: 1.72082,
      passenger_driver_chest_ratio: 1.72082}
    wall_time_s: 109.3
    reference_note: published figures (calibration_targets.yaml) and reconstructed recordings (bags/)
  double:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-20T06:22:07+00:00'
    targets: {file: calibration_targets.yaml, sha256: e6851a4e5dde4b589bf1bc31f41a4f5c1cd75078e0bca0cf29a5b2b63d714e87, excluded_study: graz}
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
        A.k_theta1: [436.13754975774384, 3000.0]
        A.k_phi: [50.0, 1500.0]
        A.k_theta2: [28.982892171149285, 400.0]
        A.c_theta1: [10.0, 400.0]
        A.c_phi: [10.0, 400.0]
        A.c_theta2: [10.0, 400.0]
        A.gamma_seat: [0.1, 10.0]
        G.k_theta1: [436.13754975774384, 3000.0]
        G.k_phi: [50.0, 1500.0]
        G.k_theta2: [28.982892171149285, 400.0]
        G.c_theta1: [10.0, 400.0]
        G.c_phi: [10.0, 400.0]
        G.c_theta2: [10.0, 400.0]
        G.gamma_seat: [0.1, 10.0]
    restraint: {film_spool_slack: 0.049941, chest_stiffness: 19116.261781, arms_stiffness: 5350.915367, arms_damping: 20.0,
      arms_force_limit: 286.730843, torso_torque_limit: 337.382037}
    restraint_units: {film_spool_slack: m, chest_stiffness: N/m, arms_stiffness: N/m, arms_damping: N*s/m, arms_force_limit: N,
      torso_torque_limit: N*m}
    objective: 0.217637
    initial_objective: 0.327273
    family_figures: {passenger_head_peak: 0.16751, passenger_chest_peak: 0.0758, driver_head_peak: 0.11137, driver_chest_peak: 0.04823,
      plotted_head_peak_no1: 0.16751, err_head_reduction_male: 0.08442, err_t1_reduction_male: 0.06178, err_head_reduction_female: 0.08056,
      err_t1_reduction_female: 0.05894, lateral_err_head_reduction_right: 0.09057, lateral_err_head_reduction_left: 0.06107,
      lateral_err_chest_reduction_right: 0.09151, lateral_err_chest_reduction_left: 0.06206, passenger_driver_head_ratio: 1.50413,
      passenger_driver_chest_ratio: 1.57149}
    wall_time_s: 200.9
    reference_note: published figures (calibration_targets.yaml) and reconstructed recordings (bags/)
