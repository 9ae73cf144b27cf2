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
  SA: {k_theta: 1125.55, k_phi: 1059.03, c_theta: 32.3944, c_phi: 50.6528, gamma_seat: 9.9848}
  SB: {k_theta: 1158.52, k_phi: 955.376, c_theta: 26.6313, c_phi: 53.0454, gamma_seat: 9.98733}
  SC: {k_theta: 1192.46, k_phi: 861.866, c_theta: 21.8934, c_phi: 55.551, gamma_seat: 9.98986}
  SD: {k_theta: 1227.39, k_phi: 777.508, c_theta: 17.9984, c_phi: 58.175, gamma_seat: 9.9924}
  SE: {k_theta: 1263.35, k_phi: 701.408, c_theta: 14.7964, c_phi: 60.923, gamma_seat: 9.99493}
  SF: {k_theta: 1300.35, k_phi: 632.755, c_theta: 12.1641, c_phi: 63.8007, gamma_seat: 9.99746}
  SG: {k_theta: 1338.44, k_phi: 570.822, c_theta: 10.0, c_phi: 66.8144, gamma_seat: 10.0}
double:
  DA: {k_theta1: 1714.63, k_phi: 1332.31, k_theta2: 35.1143, c_theta1: 178.208, c_phi: 148.433, c_theta2: 94.3216, gamma_seat: 10.0}
  DB: {k_theta1: 1580.59, k_phi: 1228.82, k_theta2: 44.314, c_theta1: 192.641, c_phi: 113.857, c_theta2: 64.8898, gamma_seat: 9.99979}
  DC: {k_theta1: 1457.02, k_phi: 1133.37, k_theta2: 55.9241, c_theta1: 208.244, c_phi: 87.3356, c_theta2: 44.6417, gamma_seat: 9.99957}
  DD: {k_theta1: 1343.12, k_phi: 1045.34, k_theta2: 70.576, c_theta1: 225.11, c_phi: 66.9918, c_theta2: 30.7118, gamma_seat: 9.99936}
  DE: {k_theta1: 1238.12, k_phi: 964.138, k_theta2: 89.0665, c_theta1: 243.343, c_phi: 51.3869, c_theta2: 21.1286, gamma_seat: 9.99914}
  DF: {k_theta1: 1141.33, k_phi: 889.247, k_theta2: 112.402, c_theta1: 263.052, c_phi: 39.4169, c_theta2: 14.5357, gamma_seat: 9.99893}
  DG: {k_theta1: 1052.1, k_phi: 820.173, k_theta2: 141.85, c_theta1: 284.358, c_phi: 30.2352, c_theta2: 10.0, gamma_seat: 9.99871}
provenance:
  single:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-20T06:05:41+00:00'
    targets: {file: calibration_targets.yaml, sha256: e6851a4e5dde4b589bf1bc31f41a4f5c1cd75078e0bca0cf29a5b2b63d714e87, excluded_study: null}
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
    restraint: {film_spool_slack: 0.043641, chest_stiffness: 17266.307617, arms_stiffness: 5794.008707, arms_damping: 70.941893,
      arms_force_limit: 287.830636, torso_torque_limit: 358.954422}
    restraint_units: {film_spool_slack: m, chest_stiffness: N/m, arms_stiffness: N/m, arms_damping: N*s/m, arms_force_limit: N,
      torso_torque_limit: N*m}
    objective: 0.218002
    initial_objective: 0.33839
    family_figures: {passenger_head_peak: 0.18761, passenger_chest_peak: 0.10423, driver_head_peak: 0.10836, driver_chest_peak: 0.0602,
      plotted_head_peak_no1: 0.18761, err_head_reduction_male: 0.07149, err_t1_reduction_male: 0.05263, err_head_reduction_female: 0.07015,
      err_t1_reduction_female: 0.05164, lateral_err_head_reduction_right: 0.09585, lateral_err_head_reduction_left: 0.08161,
      lateral_err_chest_reduction_right: 0.09585, lateral_err_chest_reduction_left: 0.08161, passenger_driver_head_ratio: 1.73141,
      passenger_driver_chest_ratio: 1.73141}
    wall_time_s: 116.4
    reference_note: published figures (calibration_targets.yaml) and reconstructed recordings (bags/)
  double:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-20T06:05:41+00:00'
    targets: {file: calibration_targets.yaml, sha256: e6851a4e5dde4b589bf1bc31f41a4f5c1cd75078e0bca0cf29a5b2b63d714e87, excluded_study: null}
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
    restraint: {film_spool_slack: 0.043641, chest_stiffness: 17266.307617, arms_stiffness: 5794.008707, arms_damping: 70.941893,
      arms_force_limit: 287.830636, torso_torque_limit: 358.954422}
    restraint_units: {film_spool_slack: m, chest_stiffness: N/m, arms_stiffness: N/m, arms_damping: N*s/m, arms_force_limit: N,
      torso_torque_limit: N*m}
    objective: 0.220408
    initial_objective: 0.323186
    family_figures: {passenger_head_peak: 0.16894, passenger_chest_peak: 0.07181, driver_head_peak: 0.11186, driver_chest_peak: 0.04278,
      plotted_head_peak_no1: 0.16894, err_head_reduction_male: 0.07947, err_t1_reduction_male: 0.05838, err_head_reduction_female: 0.076,
      err_t1_reduction_female: 0.05582, lateral_err_head_reduction_right: 0.08998, lateral_err_head_reduction_left: 0.06009,
      lateral_err_chest_reduction_right: 0.09087, lateral_err_chest_reduction_left: 0.06104, passenger_driver_head_ratio: 1.51029,
      passenger_driver_chest_ratio: 1.67875}
    wall_time_s: 273.8
    reference_note: published figures (calibration_targets.yaml) and reconstructed recordings (bags/)
