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
  SA: {k_theta: 853.032, k_phi: 919.032, c_theta: 68.7049, c_phi: 98.1178, gamma_seat: 9.79454}
  SB: {k_theta: 823.733, k_phi: 877.383, c_theta: 49.8299, c_phi: 84.422, gamma_seat: 9.81222}
  SC: {k_theta: 795.44, k_phi: 837.622, c_theta: 36.1403, c_phi: 72.638, gamma_seat: 9.82994}
  SD: {k_theta: 768.119, k_phi: 799.663, c_theta: 26.2116, c_phi: 62.4988, gamma_seat: 9.84769}
  SE: {k_theta: 741.736, k_phi: 763.424, c_theta: 19.0106, c_phi: 53.7749, gamma_seat: 9.86546}
  SF: {k_theta: 716.259, k_phi: 728.827, c_theta: 13.7879, c_phi: 46.2687, gamma_seat: 9.88327}
  SG: {k_theta: 691.657, k_phi: 695.798, c_theta: 10.0, c_phi: 39.8103, gamma_seat: 9.90112}
double:
  DA: {k_theta1: 1085.52, k_phi: 1381.26, k_theta2: 131.695, c_theta1: 15.4019, c_phi: 89.0552, c_theta2: 19.0179, gamma_seat: 6.11126}
  DB: {k_theta1: 826.84, k_phi: 1277.4, k_theta2: 110.366, c_theta1: 22.0229, c_phi: 79.5118, c_theta2: 17.0858, gamma_seat: 6.6188}
  DC: {k_theta1: 629.804, k_phi: 1181.35, k_theta2: 92.4921, c_theta1: 31.49, c_phi: 70.9911, c_theta2: 15.35, gamma_seat: 7.16849}
  DD: {k_theta1: 479.722, k_phi: 1092.51, k_theta2: 77.5126, c_theta1: 45.0269, c_phi: 63.3836, c_theta2: 13.7905, gamma_seat: 7.76384}
  DE: {k_theta1: 365.404, k_phi: 1010.36, k_theta2: 64.9591, c_theta1: 64.3831, c_phi: 56.5912, c_theta2: 12.3895, gamma_seat: 8.40862}
  DF: {k_theta1: 278.328, k_phi: 934.39, k_theta2: 54.4387, c_theta1: 92.06, c_phi: 50.5268, c_theta2: 11.1308, gamma_seat: 9.10696}
  DG: {k_theta1: 212.003, k_phi: 864.13, k_theta2: 45.6221, c_theta1: 131.635, c_phi: 45.1122, c_theta2: 10.0, gamma_seat: 9.86329}
provenance:
  single:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T17:14:02+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: graz}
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
    restraint: {film_spool_slack: 0.036572, belt_force_scale: 0.506188, arms_stiffness: 8287.184608, arms_damping: 20.0}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.315591
    initial_objective: 0.393622
    family_figures: {passenger_head_peak: 0.19821, passenger_chest_peak: 0.11012, driver_head_peak: 0.09694, driver_chest_peak: 0.05386,
      plotted_head_peak_no1: 0.19821, err_head_reduction_male: 0.07901, err_t1_reduction_male: 0.05816, err_head_reduction_female: 0.07901,
      err_t1_reduction_female: 0.05816, lateral_err_head_reduction_right: 0.0875, lateral_err_head_reduction_left: 0.07024,
      lateral_err_chest_reduction_right: 0.0875, lateral_err_chest_reduction_left: 0.07024, passenger_driver_head_ratio: 2.04466,
      passenger_driver_chest_ratio: 2.04466}
    wall_time_s: 225.8
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
  double:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T17:14:02+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: graz}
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
    restraint: {film_spool_slack: 0.036572, belt_force_scale: 0.506188, arms_stiffness: 8287.184608, arms_damping: 20.0}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.287543
    initial_objective: 0.499673
    family_figures: {passenger_head_peak: 0.18914, passenger_chest_peak: 0.1146, driver_head_peak: 0.11098, driver_chest_peak: 0.05989,
      plotted_head_peak_no1: 0.18914, err_head_reduction_male: 0.06587, err_t1_reduction_male: 0.06588, err_head_reduction_female: 0.06587,
      err_t1_reduction_female: 0.06588, lateral_err_head_reduction_right: 0.08308, lateral_err_head_reduction_left: 0.05148,
      lateral_err_chest_reduction_right: 0.08364, lateral_err_chest_reduction_left: 0.05207, passenger_driver_head_ratio: 1.70416,
      passenger_driver_chest_ratio: 1.91358}
    wall_time_s: 283.6
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
