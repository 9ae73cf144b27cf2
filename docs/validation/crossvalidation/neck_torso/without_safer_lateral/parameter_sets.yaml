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
  SA: {k_theta: 203.213, k_phi: 961.048, c_theta: 155.509, c_phi: 14.2, gamma_seat: 8.97664}
  SB: {k_theta: 202.912, k_phi: 888.162, c_theta: 107.671, c_phi: 20.5835, gamma_seat: 9.04664}
  SC: {k_theta: 202.611, k_phi: 820.804, c_theta: 74.5487, c_phi: 29.8368, gamma_seat: 9.11719}
  SD: {k_theta: 202.311, k_phi: 758.554, c_theta: 51.6158, c_phi: 43.2498, gamma_seat: 9.1883}
  SE: {k_theta: 202.012, k_phi: 701.025, c_theta: 35.7376, c_phi: 62.6926, gamma_seat: 9.25995}
  SF: {k_theta: 201.712, k_phi: 647.859, c_theta: 24.7439, c_phi: 90.8759, gamma_seat: 9.33217}
  SG: {k_theta: 201.414, k_phi: 598.725, c_theta: 17.1321, c_phi: 131.729, gamma_seat: 9.40495}
double:
  DA: {k_theta1: 1135.49, k_phi: 1500.0, k_theta2: 189.747, c_theta1: 139.059, c_phi: 179.342, c_theta2: 10.0, gamma_seat: 6.14345}
  DB: {k_theta1: 858.0, k_phi: 1376.35, k_theta2: 166.741, c_theta1: 135.975, c_phi: 123.219, c_theta2: 10.0, gamma_seat: 6.61587}
  DC: {k_theta1: 648.321, k_phi: 1262.89, k_theta2: 146.523, c_theta1: 132.96, c_phi: 84.6583, c_theta2: 10.0, gamma_seat: 7.12462}
  DD: {k_theta1: 489.883, k_phi: 1158.79, k_theta2: 128.758, c_theta1: 130.012, c_phi: 58.1652, c_theta2: 10.0, gamma_seat: 7.67249}
  DE: {k_theta1: 370.165, k_phi: 1063.27, k_theta2: 113.146, c_theta1: 127.129, c_phi: 39.9629, c_theta2: 10.0, gamma_seat: 8.2625}
  DF: {k_theta1: 279.704, k_phi: 975.617, k_theta2: 99.4273, c_theta1: 124.31, c_phi: 27.4568, c_theta2: 10.0, gamma_seat: 8.89787}
  DG: {k_theta1: 211.349, k_phi: 895.194, k_theta2: 87.3719, c_theta1: 121.553, c_phi: 18.8644, c_theta2: 10.0, gamma_seat: 9.58211}
provenance:
  single:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T17:05:04+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: safer_lateral}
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
    restraint: {film_spool_slack: 0.026042, belt_force_scale: 0.614737, arms_stiffness: 10503.906336, arms_damping: 20.052868}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.292264
    initial_objective: 0.367937
    family_figures: {passenger_head_peak: 0.19705, passenger_chest_peak: 0.10947, driver_head_peak: 0.09868, driver_chest_peak: 0.05482,
      plotted_head_peak_no1: 0.19705, err_head_reduction_male: 0.07702, err_t1_reduction_male: 0.05669, err_head_reduction_female: 0.07702,
      err_t1_reduction_female: 0.05669, lateral_err_head_reduction_right: 0.09036, lateral_err_head_reduction_left: 0.08395,
      lateral_err_chest_reduction_right: 0.09036, lateral_err_chest_reduction_left: 0.08395, passenger_driver_head_ratio: 1.99694,
      passenger_driver_chest_ratio: 1.99694}
    wall_time_s: 215.2
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
  double:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T17:05:04+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: safer_lateral}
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
    restraint: {film_spool_slack: 0.026042, belt_force_scale: 0.614737, arms_stiffness: 10503.906336, arms_damping: 20.052868}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.260213
    initial_objective: 0.473396
    family_figures: {passenger_head_peak: 0.19089, passenger_chest_peak: 0.09016, driver_head_peak: 0.10872, driver_chest_peak: 0.04621,
      plotted_head_peak_no1: 0.19089, err_head_reduction_male: 0.06939, err_t1_reduction_male: 0.05115, err_head_reduction_female: 0.06939,
      err_t1_reduction_female: 0.05115, lateral_err_head_reduction_right: 0.07955, lateral_err_head_reduction_left: 0.04864,
      lateral_err_chest_reduction_right: 0.08047, lateral_err_chest_reduction_left: 0.04961, passenger_driver_head_ratio: 1.75574,
      passenger_driver_chest_ratio: 1.95109}
    wall_time_s: 180.6
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
