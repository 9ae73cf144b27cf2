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
  SA: {k_theta: 307.398, k_phi: 881.914, c_theta: 110.922, c_phi: 81.3756, gamma_seat: 9.53857}
  SB: {k_theta: 286.483, k_phi: 845.826, c_theta: 106.123, c_phi: 74.6773, gamma_seat: 9.61396}
  SC: {k_theta: 266.991, k_phi: 811.214, c_theta: 101.532, c_phi: 68.5304, gamma_seat: 9.68996}
  SD: {k_theta: 248.826, k_phi: 778.018, c_theta: 97.139, c_phi: 62.8894, gamma_seat: 9.76656}
  SE: {k_theta: 231.896, k_phi: 746.181, c_theta: 92.9363, c_phi: 57.7128, gamma_seat: 9.84376}
  SF: {k_theta: 216.118, k_phi: 715.647, c_theta: 88.9155, c_phi: 52.9623, gamma_seat: 9.92157}
  SG: {k_theta: 201.414, k_phi: 686.362, c_theta: 85.0687, c_phi: 48.6028, gamma_seat: 10.0}
double:
  DA: {k_theta1: 1136.16, k_phi: 1257.97, k_theta2: 89.4668, c_theta1: 70.5996, c_phi: 113.955, c_theta2: 15.3327, gamma_seat: 6.59297}
  DB: {k_theta1: 1002.19, k_phi: 1239.89, k_theta2: 100.142, c_theta1: 79.4381, c_phi: 91.2614, c_theta2: 14.5308, gamma_seat: 6.6878}
  DC: {k_theta1: 884.025, k_phi: 1222.07, k_theta2: 112.092, c_theta1: 89.3831, c_phi: 73.0871, c_theta2: 13.7708, gamma_seat: 6.78399}
  DD: {k_theta1: 779.788, k_phi: 1204.51, k_theta2: 125.467, c_theta1: 100.573, c_phi: 58.5321, c_theta2: 13.0505, gamma_seat: 6.88157}
  DE: {k_theta1: 687.843, k_phi: 1187.19, k_theta2: 140.438, c_theta1: 113.164, c_phi: 46.8756, c_theta2: 12.368, gamma_seat: 6.98055}
  DF: {k_theta1: 606.738, k_phi: 1170.13, k_theta2: 157.196, c_theta1: 127.331, c_phi: 37.5406, c_theta2: 11.7211, gamma_seat: 7.08096}
  DG: {k_theta1: 535.197, k_phi: 1153.31, k_theta2: 175.953, c_theta1: 143.272, c_phi: 30.0645, c_theta2: 11.108, gamma_seat: 7.1828}
provenance:
  single:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T17:13:58+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: graz}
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
    restraint: {film_spool_slack: 0.030023, belt_force_scale: 0.430406, arms_stiffness: 6299.755291, arms_damping: 917.279051}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.283031
    initial_objective: 0.30827
    family_figures: {passenger_head_peak: 0.19525, passenger_chest_peak: 0.10847, driver_head_peak: 0.10956, driver_chest_peak: 0.06086,
      plotted_head_peak_no1: 0.19525, err_head_reduction_male: 0.08326, err_t1_reduction_male: 0.06129, err_head_reduction_female: 0.08326,
      err_t1_reduction_female: 0.06129, lateral_err_head_reduction_right: 0.08951, lateral_err_head_reduction_left: 0.07319,
      lateral_err_chest_reduction_right: 0.08951, lateral_err_chest_reduction_left: 0.07319, passenger_driver_head_ratio: 1.78218,
      passenger_driver_chest_ratio: 1.78218}
    wall_time_s: 226.5
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
  double:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T17:13:58+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: graz}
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
    restraint: {film_spool_slack: 0.030023, belt_force_scale: 0.430406, arms_stiffness: 6299.755291, arms_damping: 917.279051}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.274873
    initial_objective: 0.485758
    family_figures: {passenger_head_peak: 0.19464, passenger_chest_peak: 0.09328, driver_head_peak: 0.11123, driver_chest_peak: 0.04921,
      plotted_head_peak_no1: 0.19464, err_head_reduction_male: 0.06855, err_t1_reduction_male: 0.05057, err_head_reduction_female: 0.06855,
      err_t1_reduction_female: 0.05057, lateral_err_head_reduction_right: 0.07586, lateral_err_head_reduction_left: 0.04547,
      lateral_err_chest_reduction_right: 0.07673, lateral_err_chest_reduction_left: 0.04637, passenger_driver_head_ratio: 1.74985,
      passenger_driver_chest_ratio: 1.89545}
    wall_time_s: 278.4
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
