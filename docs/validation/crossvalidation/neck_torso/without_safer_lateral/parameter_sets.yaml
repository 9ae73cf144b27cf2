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
  SA: {k_theta: 1378.1, k_phi: 525.956, c_theta: 398.996, c_phi: 19.0087, gamma_seat: 4.98028}
  SB: {k_theta: 1269.53, k_phi: 569.454, c_theta: 331.154, c_phi: 20.4847, gamma_seat: 4.49128}
  SC: {k_theta: 1169.52, k_phi: 616.55, c_theta: 274.848, c_phi: 22.0753, gamma_seat: 4.0503}
  SD: {k_theta: 1077.38, k_phi: 667.54, c_theta: 228.115, c_phi: 23.7893, gamma_seat: 3.65262}
  SE: {k_theta: 992.503, k_phi: 722.747, c_theta: 189.328, c_phi: 25.6365, gamma_seat: 3.29398}
  SF: {k_theta: 914.312, k_phi: 782.521, c_theta: 157.136, c_phi: 27.6271, gamma_seat: 2.97056}
  SG: {k_theta: 842.281, k_phi: 847.237, c_theta: 130.418, c_phi: 29.7722, gamma_seat: 2.67889}
double:
  DA: {k_theta1: 1867.57, k_phi: 1017.79, k_theta2: 85.5261, c_theta1: 325.884, c_phi: 10.0, c_theta2: 16.6126, gamma_seat: 7.72222}
  DB: {k_theta1: 1680.15, k_phi: 1017.6, k_theta2: 79.4988, c_theta1: 296.468, c_phi: 12.6645, c_theta2: 25.0997, gamma_seat: 7.89225}
  DC: {k_theta1: 1511.54, k_phi: 1017.41, k_theta2: 73.8962, c_theta1: 269.707, c_phi: 16.0389, c_theta2: 37.9229, gamma_seat: 8.06602}
  DD: {k_theta1: 1359.85, k_phi: 1017.22, k_theta2: 68.6885, c_theta1: 245.361, c_phi: 20.3125, c_theta2: 57.2973, gamma_seat: 8.24362}
  DE: {k_theta1: 1223.39, k_phi: 1017.03, k_theta2: 63.8478, c_theta1: 223.214, c_phi: 25.7248, c_theta2: 86.5698, gamma_seat: 8.42513}
  DF: {k_theta1: 1100.62, k_phi: 1016.84, k_theta2: 59.3482, c_theta1: 203.065, c_phi: 32.5791, c_theta2: 130.797, gamma_seat: 8.61063}
  DG: {k_theta1: 990.165, k_phi: 1016.65, k_theta2: 55.1657, c_theta1: 184.735, c_phi: 41.2598, c_theta2: 197.62, gamma_seat: 8.80022}
provenance:
  single:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-20T06:16:49+00:00'
    targets: {file: calibration_targets.yaml, sha256: e6851a4e5dde4b589bf1bc31f41a4f5c1cd75078e0bca0cf29a5b2b63d714e87, excluded_study: safer_lateral}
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
    restraint: {film_spool_slack: 0.053285, chest_stiffness: 13358.76513, arms_stiffness: 18595.901551, arms_damping: 960.787664,
      arms_force_limit: 237.04933, torso_torque_limit: 248.439768}
    restraint_units: {film_spool_slack: m, chest_stiffness: N/m, arms_stiffness: N/m, arms_damping: N*s/m, arms_force_limit: N,
      torso_torque_limit: N*m}
    objective: 0.282466
    initial_objective: 0.295083
    family_figures: {passenger_head_peak: 0.14965, passenger_chest_peak: 0.08314, driver_head_peak: 0.08199, driver_chest_peak: 0.04555,
      plotted_head_peak_no1: 0.14965, err_head_reduction_male: 0.09891, err_t1_reduction_male: 0.07281, err_head_reduction_female: 0.0944,
      err_t1_reduction_female: 0.06949, lateral_err_head_reduction_right: 0.03977, lateral_err_head_reduction_left: 0.04171,
      lateral_err_chest_reduction_right: 0.03977, lateral_err_chest_reduction_left: 0.04171, passenger_driver_head_ratio: 1.82522,
      passenger_driver_chest_ratio: 1.82522}
    wall_time_s: 88.1
    reference_note: published figures (calibration_targets.yaml) and reconstructed recordings (bags/)
  double:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-20T06:16:49+00:00'
    targets: {file: calibration_targets.yaml, sha256: e6851a4e5dde4b589bf1bc31f41a4f5c1cd75078e0bca0cf29a5b2b63d714e87, excluded_study: safer_lateral}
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
    restraint: {film_spool_slack: 0.053285, chest_stiffness: 13358.76513, arms_stiffness: 18595.901551, arms_damping: 960.787664,
      arms_force_limit: 237.04933, torso_torque_limit: 248.439768}
    restraint_units: {film_spool_slack: m, chest_stiffness: N/m, arms_stiffness: N/m, arms_damping: N*s/m, arms_force_limit: N,
      torso_torque_limit: N*m}
    objective: 0.20947
    initial_objective: 0.336807
    family_figures: {passenger_head_peak: 0.16356, passenger_chest_peak: 0.07069, driver_head_peak: 0.11223, driver_chest_peak: 0.0426,
      plotted_head_peak_no1: 0.16356, err_head_reduction_male: 0.07659, err_t1_reduction_male: 0.05607, err_head_reduction_female: 0.07344,
      err_t1_reduction_female: 0.05375, lateral_err_head_reduction_right: 0.0907, lateral_err_head_reduction_left: 0.07137,
      lateral_err_chest_reduction_right: 0.09163, lateral_err_chest_reduction_left: 0.07226, passenger_driver_head_ratio: 1.45737,
      passenger_driver_chest_ratio: 1.65955}
    wall_time_s: 194.4
    reference_note: published figures (calibration_targets.yaml) and reconstructed recordings (bags/)
