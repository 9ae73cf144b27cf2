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
  SA: {k_theta: 829.635, k_phi: 931.911, c_theta: 153.115, c_phi: 94.4012, gamma_seat: 9.99851}
  SB: {k_theta: 741.437, k_phi: 887.484, c_theta: 99.3252, c_phi: 81.4919, gamma_seat: 9.99876}
  SC: {k_theta: 662.616, k_phi: 845.175, c_theta: 64.432, c_phi: 70.3479, gamma_seat: 9.999}
  SD: {k_theta: 592.174, k_phi: 804.883, c_theta: 41.7969, c_phi: 60.7278, gamma_seat: 9.99925}
  SE: {k_theta: 529.221, k_phi: 766.512, c_theta: 27.1135, c_phi: 52.4233, gamma_seat: 9.9995}
  SF: {k_theta: 472.96, k_phi: 729.97, c_theta: 17.5885, c_phi: 45.2545, gamma_seat: 9.99975}
  SG: {k_theta: 422.68, k_phi: 695.17, c_theta: 11.4096, c_phi: 39.0659, gamma_seat: 10.0}
double:
  DA: {k_theta1: 1140.99, k_phi: 1440.74, k_theta2: 124.708, c_theta1: 46.1489, c_phi: 145.242, c_theta2: 10.7487, gamma_seat: 4.8176}
  DB: {k_theta1: 860.508, k_phi: 1318.04, k_theta2: 128.968, c_theta1: 48.5619, c_phi: 113.181, c_theta2: 10.6202, gamma_seat: 5.44117}
  DC: {k_theta1: 648.975, k_phi: 1205.8, k_theta2: 133.374, c_theta1: 51.101, c_phi: 88.1974, c_theta2: 10.4931, gamma_seat: 6.14545}
  DD: {k_theta1: 489.441, k_phi: 1103.11, k_theta2: 137.93, c_theta1: 53.7728, c_phi: 68.7286, c_theta2: 10.3676, gamma_seat: 6.94089}
  DE: {k_theta1: 369.125, k_phi: 1009.16, k_theta2: 142.641, c_theta1: 56.5844, c_phi: 53.5573, c_theta2: 10.2436, gamma_seat: 7.83929}
  DF: {k_theta1: 278.386, k_phi: 923.221, k_theta2: 147.514, c_theta1: 59.543, c_phi: 41.7349, c_theta2: 10.1211, gamma_seat: 8.85398}
  DG: {k_theta1: 209.952, k_phi: 844.597, k_theta2: 152.553, c_theta1: 62.6563, c_phi: 32.5223, c_theta2: 10.0, gamma_seat: 10.0}
provenance:
  single:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T16:52:13+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: null}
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
    restraint: {film_spool_slack: 0.032037, belt_force_scale: 0.489608, arms_stiffness: 4794.948337, arms_damping: 451.853834}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.25174
    initial_objective: 0.305163
    family_figures: {passenger_head_peak: 0.19537, passenger_chest_peak: 0.10854, driver_head_peak: 0.1109, driver_chest_peak: 0.06161,
      plotted_head_peak_no1: 0.19537, err_head_reduction_male: 0.0783, err_t1_reduction_male: 0.05764, err_head_reduction_female: 0.0783,
      err_t1_reduction_female: 0.05764, lateral_err_head_reduction_right: 0.08997, lateral_err_head_reduction_left: 0.07076,
      lateral_err_chest_reduction_right: 0.08997, lateral_err_chest_reduction_left: 0.07076, passenger_driver_head_ratio: 1.76167,
      passenger_driver_chest_ratio: 1.76167}
    wall_time_s: 280.7
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
  double:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T16:52:13+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: null}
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
    restraint: {film_spool_slack: 0.032037, belt_force_scale: 0.489608, arms_stiffness: 4794.948337, arms_damping: 451.853834}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.284073
    initial_objective: 0.494656
    family_figures: {passenger_head_peak: 0.17571, passenger_chest_peak: 0.11136, driver_head_peak: 0.11184, driver_chest_peak: 0.06769,
      plotted_head_peak_no1: 0.17571, err_head_reduction_male: 0.05966, err_t1_reduction_male: 0.05964, err_head_reduction_female: 0.05966,
      err_t1_reduction_female: 0.05964, lateral_err_head_reduction_right: 0.07884, lateral_err_head_reduction_left: 0.04903,
      lateral_err_chest_reduction_right: 0.0794, lateral_err_chest_reduction_left: 0.04962, passenger_driver_head_ratio: 1.5711,
      passenger_driver_chest_ratio: 1.64506}
    wall_time_s: 268.8
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
