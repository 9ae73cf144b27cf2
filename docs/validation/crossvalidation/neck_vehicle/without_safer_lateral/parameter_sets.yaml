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
  SA: {k_theta: 457.135, k_phi: 1144.71, c_theta: 192.831, c_phi: 10.0, gamma_seat: 7.85779}
  SB: {k_theta: 398.766, k_phi: 1032.82, c_theta: 127.514, c_phi: 14.6813, gamma_seat: 8.15886}
  SC: {k_theta: 347.85, k_phi: 931.858, c_theta: 84.3219, c_phi: 21.554, gamma_seat: 8.47146}
  SD: {k_theta: 303.436, k_phi: 840.768, c_theta: 55.7599, c_phi: 31.6439, gamma_seat: 8.79604}
  SE: {k_theta: 264.692, k_phi: 758.582, c_theta: 36.8726, c_phi: 46.4573, gamma_seat: 9.13306}
  SF: {k_theta: 230.895, k_phi: 684.429, c_theta: 24.3829, c_phi: 68.2052, gamma_seat: 9.48299}
  SG: {k_theta: 201.414, k_phi: 617.526, c_theta: 16.1237, c_phi: 100.134, gamma_seat: 9.84633}
double:
  DA: {k_theta1: 738.721, k_phi: 1500.0, k_theta2: 82.7216, c_theta1: 31.1222, c_phi: 38.4661, c_theta2: 20.3731, gamma_seat: 5.22556}
  DB: {k_theta1: 598.991, k_phi: 1430.32, k_theta2: 74.0235, c_theta1: 36.6127, c_phi: 40.2574, c_theta2: 18.0962, gamma_seat: 5.4019}
  DC: {k_theta1: 485.691, k_phi: 1363.87, k_theta2: 66.2399, c_theta1: 43.0716, c_phi: 42.1322, c_theta2: 16.0737, gamma_seat: 5.5842}
  DD: {k_theta1: 393.822, k_phi: 1300.51, k_theta2: 59.2748, c_theta1: 50.6701, c_phi: 44.0943, c_theta2: 14.2772, gamma_seat: 5.77264}
  DE: {k_theta1: 319.33, k_phi: 1240.09, k_theta2: 53.0421, c_theta1: 59.609, c_phi: 46.1478, c_theta2: 12.6816, gamma_seat: 5.96745}
  DF: {k_theta1: 258.928, k_phi: 1182.48, k_theta2: 47.4648, c_theta1: 70.1249, c_phi: 48.2969, c_theta2: 11.2643, gamma_seat: 6.16882}
  DG: {k_theta1: 209.952, k_phi: 1127.55, k_theta2: 42.4739, c_theta1: 82.4959, c_phi: 50.5461, c_theta2: 10.0053, gamma_seat: 6.377}
provenance:
  single:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T17:05:06+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: safer_lateral}
    base: thesis_protocol/ (model.yaml, parameter_sets.yaml)
    model_options: {neck.reference: vehicle, belt.lock_sensing: resultant}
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
    restraint: {film_spool_slack: 0.03494, belt_force_scale: 0.801978, arms_stiffness: 8745.414754, arms_damping: 20.0}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.316242
    initial_objective: 0.378623
    family_figures: {passenger_head_peak: 0.19751, passenger_chest_peak: 0.10973, driver_head_peak: 0.10782, driver_chest_peak: 0.0599,
      plotted_head_peak_no1: 0.19751, err_head_reduction_male: 0.09295, err_t1_reduction_male: 0.06842, err_head_reduction_female: 0.09295,
      err_t1_reduction_female: 0.06842, lateral_err_head_reduction_right: 0.09042, lateral_err_head_reduction_left: 0.08158,
      lateral_err_chest_reduction_right: 0.09042, lateral_err_chest_reduction_left: 0.08158, passenger_driver_head_ratio: 1.83185,
      passenger_driver_chest_ratio: 1.83185}
    wall_time_s: 217.5
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
  double:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T17:05:06+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: safer_lateral}
    base: thesis_protocol/ (model.yaml, parameter_sets.yaml)
    model_options: {neck.reference: vehicle, belt.lock_sensing: resultant}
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
    restraint: {film_spool_slack: 0.03494, belt_force_scale: 0.801978, arms_stiffness: 8745.414754, arms_damping: 20.0}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.292164
    initial_objective: 0.495303
    family_figures: {passenger_head_peak: 0.17652, passenger_chest_peak: 0.10835, driver_head_peak: 0.11236, driver_chest_peak: 0.06115,
      plotted_head_peak_no1: 0.17652, err_head_reduction_male: 0.06693, err_t1_reduction_male: 0.0669, err_head_reduction_female: 0.06693,
      err_t1_reduction_female: 0.0669, lateral_err_head_reduction_right: 0.07408, lateral_err_head_reduction_left: 0.0475,
      lateral_err_chest_reduction_right: 0.07464, lateral_err_chest_reduction_left: 0.0481, passenger_driver_head_ratio: 1.57107,
      passenger_driver_chest_ratio: 1.77196}
    wall_time_s: 180.3
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
