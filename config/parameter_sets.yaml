# Muscle spring-damper and seat-width parameter sets (units below, search bounds S Tables 3.2/3.3).
# Written by `occupant tune` or `occupant calibrate` (docs/tuning.md); `provenance` records how each set was obtained.
status: calibrated
source: 'occupant calibrate: PSO [S 2.6] of each family''s muscle parameters and the shared restraint characteristics against
  config/calibration_targets.yaml; see provenance'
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
  single:  # S Table 3.2
    k_theta: [50, 1500]
    k_phi: [50, 1500]
    c_theta: [10, 400]
    c_phi: [10, 400]
    gamma_seat: [0.1, 10]
  double:  # S Table 3.3
    k_theta1: [50, 1500]
    k_phi: [50, 1500]
    k_theta2: [10, 400]
    c_theta1: [10, 400]
    c_phi: [10, 400]
    c_theta2: [10, 400]
    gamma_seat: [0.1, 10]
single:
  SA: {k_theta: 201.414, k_phi: 994.945, c_theta: 98.8473, c_phi: 67.1409, gamma_seat: 9.95765}
  SB: {k_theta: 201.414, k_phi: 927.538, c_theta: 93.6414, c_phi: 65.9423, gamma_seat: 9.9647}
  SC: {k_theta: 201.414, k_phi: 864.698, c_theta: 88.7097, c_phi: 64.7651, gamma_seat: 9.97175}
  SD: {k_theta: 201.414, k_phi: 806.116, c_theta: 84.0378, c_phi: 63.6089, gamma_seat: 9.9788}
  SE: {k_theta: 201.414, k_phi: 751.502, c_theta: 79.6119, c_phi: 62.4734, gamma_seat: 9.98586}
  SF: {k_theta: 201.414, k_phi: 700.588, c_theta: 75.4191, c_phi: 61.3581, gamma_seat: 9.99293}
  SG: {k_theta: 201.414, k_phi: 653.124, c_theta: 71.4471, c_phi: 60.2627, gamma_seat: 10.0}
double:
  DA: {k_theta1: 1159.16, k_phi: 1253.1, k_theta2: 116.357, c_theta1: 49.2332, c_phi: 133.495, c_theta2: 12.7567, gamma_seat: 6.77402}
  DB: {k_theta1: 980.444, k_phi: 1227.64, k_theta2: 124.708, c_theta1: 58.6474, c_phi: 99.5393, c_theta2: 12.2494, gamma_seat: 6.86143}
  DC: {k_theta1: 829.283, k_phi: 1202.69, k_theta2: 133.659, c_theta1: 69.8617, c_phi: 74.2208, c_theta2: 11.7623, gamma_seat: 6.94998}
  DD: {k_theta1: 701.428, k_phi: 1178.24, k_theta2: 143.253, c_theta1: 83.2204, c_phi: 55.3422, c_theta2: 11.2945, gamma_seat: 7.03967}
  DE: {k_theta1: 593.285, k_phi: 1154.3, k_theta2: 153.534, c_theta1: 99.1335, c_phi: 41.2656, c_theta2: 10.8454, gamma_seat: 7.13051}
  DF: {k_theta1: 501.814, k_phi: 1130.84, k_theta2: 164.554, c_theta1: 118.089, c_phi: 30.7694, c_theta2: 10.4141, gamma_seat: 7.22253}
  DG: {k_theta1: 424.447, k_phi: 1107.85, k_theta2: 176.365, c_theta1: 140.67, c_phi: 22.943, c_theta2: 10.0, gamma_seat: 7.31574}
provenance:
  single:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T16:52:15+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: null}
    base: thesis_protocol/ (model.yaml, parameter_sets.yaml)
    model_options: {neck.reference: torso, belt.lock_sensing: resultant}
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
        A.k_theta: [201.41359874208086, 1500.0]
        A.k_phi: [50.0, 1500.0]
        A.c_theta: [10.0, 400.0]
        A.c_phi: [10.0, 400.0]
        A.gamma_seat: [0.1, 10.0]
        G.k_theta: [201.41359874208086, 1500.0]
        G.k_phi: [50.0, 1500.0]
        G.c_theta: [10.0, 400.0]
        G.c_phi: [10.0, 400.0]
        G.gamma_seat: [0.1, 10.0]
    restraint: {film_spool_slack: 0.028835, belt_force_scale: 0.533515, arms_stiffness: 6649.942441, arms_damping: 681.881553}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.280335
    initial_objective: 0.309264
    family_figures: {passenger_head_peak: 0.19326, passenger_chest_peak: 0.10737, driver_head_peak: 0.10755, driver_chest_peak: 0.05975,
      plotted_head_peak_no1: 0.19326, err_head_reduction_male: 0.08228, err_t1_reduction_male: 0.06057, err_head_reduction_female: 0.08228,
      err_t1_reduction_female: 0.06057, lateral_err_head_reduction_right: 0.08683, lateral_err_head_reduction_left: 0.07038,
      lateral_err_chest_reduction_right: 0.08683, lateral_err_chest_reduction_left: 0.07038, passenger_driver_head_ratio: 1.79697,
      passenger_driver_chest_ratio: 1.79697}
    wall_time_s: 279.3
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
  double:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T16:52:15+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: null}
    base: thesis_protocol/ (model.yaml, parameter_sets.yaml)
    model_options: {neck.reference: torso, belt.lock_sensing: resultant}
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
        film_spool_slack: [0.0, 0.1]
        belt_force_scale: [0.1, 4.0]
        arms_stiffness: [500.0, 30000.0]
        arms_damping: [20.0, 2000.0]
        A.k_theta1: [209.95178390614728, 1500.0]
        A.k_phi: [50.0, 1500.0]
        A.k_theta2: [13.332130398728669, 400.0]
        A.c_theta1: [10.0, 400.0]
        A.c_phi: [10.0, 400.0]
        A.c_theta2: [10.0, 400.0]
        A.gamma_seat: [0.1, 10.0]
        G.k_theta1: [209.95178390614728, 1500.0]
        G.k_phi: [50.0, 1500.0]
        G.k_theta2: [13.332130398728669, 400.0]
        G.c_theta1: [10.0, 400.0]
        G.c_phi: [10.0, 400.0]
        G.c_theta2: [10.0, 400.0]
        G.gamma_seat: [0.1, 10.0]
    restraint: {film_spool_slack: 0.028835, belt_force_scale: 0.533515, arms_stiffness: 6649.942441, arms_damping: 681.881553}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.27315
    initial_objective: 0.479285
    family_figures: {passenger_head_peak: 0.19648, passenger_chest_peak: 0.09582, driver_head_peak: 0.11356, driver_chest_peak: 0.05112,
      plotted_head_peak_no1: 0.19648, err_head_reduction_male: 0.06991, err_t1_reduction_male: 0.05146, err_head_reduction_female: 0.06991,
      err_t1_reduction_female: 0.05146, lateral_err_head_reduction_right: 0.07716, lateral_err_head_reduction_left: 0.04819,
      lateral_err_chest_reduction_right: 0.07806, lateral_err_chest_reduction_left: 0.04911, passenger_driver_head_ratio: 1.73027,
      passenger_driver_chest_ratio: 1.8743}
    wall_time_s: 272.6
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
