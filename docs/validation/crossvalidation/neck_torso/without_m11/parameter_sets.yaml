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
  SA: {k_theta: 1058.65, k_phi: 979.24, c_theta: 320.032, c_phi: 127.727, gamma_seat: 6.97618}
  SB: {k_theta: 1097.4, k_phi: 903.009, c_theta: 217.59, c_phi: 104.942, gamma_seat: 7.36011}
  SC: {k_theta: 1137.57, k_phi: 832.712, c_theta: 147.94, c_phi: 86.2216, gamma_seat: 7.76516}
  SD: {k_theta: 1179.21, k_phi: 767.887, c_theta: 100.585, c_phi: 70.8408, gamma_seat: 8.19251}
  SE: {k_theta: 1222.37, k_phi: 708.109, c_theta: 68.3876, c_phi: 58.2037, gamma_seat: 8.64337}
  SF: {k_theta: 1267.11, k_phi: 652.985, c_theta: 46.4969, c_phi: 47.8209, gamma_seat: 9.11905}
  SG: {k_theta: 1313.49, k_phi: 602.151, c_theta: 31.6133, c_phi: 39.2903, gamma_seat: 9.6209}
double:
  DA: {k_theta1: 1645.62, k_phi: 1318.53, k_theta2: 179.527, c_theta1: 10.0, c_phi: 127.53, c_theta2: 22.5732, gamma_seat: 6.91029}
  DB: {k_theta1: 1575.33, k_phi: 1224.16, k_theta2: 147.635, c_theta1: 16.9146, c_phi: 114.328, c_theta2: 19.7088, gamma_seat: 7.17634}
  DC: {k_theta1: 1508.03, k_phi: 1136.55, k_theta2: 121.409, c_theta1: 28.6104, c_phi: 102.492, c_theta2: 17.2079, gamma_seat: 7.45262}
  DD: {k_theta1: 1443.61, k_phi: 1055.21, k_theta2: 99.8411, c_theta1: 48.3935, c_phi: 91.8815, c_theta2: 15.0244, gamma_seat: 7.73955}
  DE: {k_theta1: 1381.95, k_phi: 979.694, k_theta2: 82.1049, c_theta1: 81.8557, c_phi: 82.3696, c_theta2: 13.1179, gamma_seat: 8.03752}
  DF: {k_theta1: 1322.91, k_phi: 909.579, k_theta2: 67.5195, c_theta1: 138.456, c_phi: 73.8423, c_theta2: 11.4533, gamma_seat: 8.34696}
  DG: {k_theta1: 1266.4, k_phi: 844.483, k_theta2: 55.5251, c_theta1: 234.193, c_phi: 66.1979, c_theta2: 10.0, gamma_seat: 8.66832}
provenance:
  single:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-20T06:26:58+00:00'
    targets: {file: calibration_targets.yaml, sha256: e6851a4e5dde4b589bf1bc31f41a4f5c1cd75078e0bca0cf29a5b2b63d714e87, excluded_study: m11}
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
    restraint: {film_spool_slack: 0.049359, chest_stiffness: 14347.354432, arms_stiffness: 4516.089068, arms_damping: 928.975339,
      arms_force_limit: 381.785585, torso_torque_limit: 283.138175}
    restraint_units: {film_spool_slack: m, chest_stiffness: N/m, arms_stiffness: N/m, arms_damping: N*s/m, arms_force_limit: N,
      torso_torque_limit: N*m}
    objective: 0.232399
    initial_objective: 0.281142
    family_figures: {passenger_head_peak: 0.1519, passenger_chest_peak: 0.08439, driver_head_peak: 0.08283, driver_chest_peak: 0.04601,
      plotted_head_peak_no1: 0.1519, err_head_reduction_male: 0.08452, err_t1_reduction_male: 0.06222, err_head_reduction_female: 0.0809,
      err_t1_reduction_female: 0.05955, passenger_driver_head_ratio: 1.83393, passenger_driver_chest_ratio: 1.83393}
    wall_time_s: 119.8
    reference_note: published figures (calibration_targets.yaml) and reconstructed recordings (bags/)
  double:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-20T06:26:58+00:00'
    targets: {file: calibration_targets.yaml, sha256: e6851a4e5dde4b589bf1bc31f41a4f5c1cd75078e0bca0cf29a5b2b63d714e87, excluded_study: m11}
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
    restraint: {film_spool_slack: 0.049359, chest_stiffness: 14347.354432, arms_stiffness: 4516.089068, arms_damping: 928.975339,
      arms_force_limit: 381.785585, torso_torque_limit: 283.138175}
    restraint_units: {film_spool_slack: m, chest_stiffness: N/m, arms_stiffness: N/m, arms_damping: N*s/m, arms_force_limit: N,
      torso_torque_limit: N*m}
    objective: 0.172657
    initial_objective: 0.291509
    family_figures: {passenger_head_peak: 0.19378, passenger_chest_peak: 0.09154, driver_head_peak: 0.11116, driver_chest_peak: 0.04647,
      plotted_head_peak_no1: 0.19378, err_head_reduction_male: 0.06971, err_t1_reduction_male: 0.05073, err_head_reduction_female: 0.06644,
      err_t1_reduction_female: 0.04836, passenger_driver_head_ratio: 1.74328, passenger_driver_chest_ratio: 1.97014}
    wall_time_s: 161.4
    reference_note: published figures (calibration_targets.yaml) and reconstructed recordings (bags/)
