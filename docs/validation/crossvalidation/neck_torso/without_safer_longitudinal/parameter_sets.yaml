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
  SA: {k_theta: 580.365, k_phi: 864.477, c_theta: 144.193, c_phi: 64.8764, gamma_seat: 8.13725}
  SB: {k_theta: 486.518, k_phi: 815.364, c_theta: 129.207, c_phi: 66.8765, gamma_seat: 8.40595}
  SC: {k_theta: 407.847, k_phi: 769.042, c_theta: 115.779, c_phi: 68.9383, gamma_seat: 8.68353}
  SD: {k_theta: 341.897, k_phi: 725.351, c_theta: 103.747, c_phi: 71.0636, gamma_seat: 8.97028}
  SE: {k_theta: 286.611, k_phi: 684.142, c_theta: 92.965, c_phi: 73.2545, gamma_seat: 9.26649}
  SF: {k_theta: 240.265, k_phi: 645.274, c_theta: 83.3036, c_phi: 75.5129, gamma_seat: 9.57249}
  SG: {k_theta: 201.414, k_phi: 608.615, c_theta: 74.6462, c_phi: 77.8409, gamma_seat: 9.88859}
double:
  DA: {k_theta1: 1494.48, k_phi: 1166.05, k_theta2: 106.191, c_theta1: 229.315, c_phi: 112.382, c_theta2: 10.0, gamma_seat: 7.35492}
  DB: {k_theta1: 1310.2, k_phi: 1097.24, k_theta2: 75.2123, c_theta1: 235.792, c_phi: 86.7011, c_theta2: 10.8766, gamma_seat: 7.73686}
  DC: {k_theta1: 1148.64, k_phi: 1032.49, k_theta2: 53.2708, c_theta1: 242.451, c_phi: 66.8887, c_theta2: 11.83, gamma_seat: 8.13862}
  DD: {k_theta1: 1007.0, k_phi: 971.568, k_theta2: 37.7303, c_theta1: 249.299, c_phi: 51.6038, c_theta2: 12.867, gamma_seat: 8.56125}
  DE: {k_theta1: 882.83, k_phi: 914.237, k_theta2: 26.7234, c_theta1: 256.34, c_phi: 39.8116, c_theta2: 13.9949, gamma_seat: 9.00583}
  DF: {k_theta1: 773.97, k_phi: 860.29, k_theta2: 18.9274, c_theta1: 263.581, c_phi: 30.7141, c_theta2: 15.2217, gamma_seat: 9.47349}
  DG: {k_theta1: 678.533, k_phi: 809.526, k_theta2: 13.4058, c_theta1: 271.025, c_phi: 23.6955, c_theta2: 16.556, gamma_seat: 9.96544}
provenance:
  single:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T16:58:13+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: safer_longitudinal}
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
    restraint: {film_spool_slack: 0.018911, belt_force_scale: 2.715004, arms_stiffness: 5154.815611, arms_damping: 438.760015}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.640048
    initial_objective: 0.791085
    family_figures: {lateral_err_head_reduction_right: 0.09031, lateral_err_head_reduction_left: 0.08874, lateral_err_chest_reduction_right: 0.09031,
      lateral_err_chest_reduction_left: 0.08874}
    wall_time_s: 179.6
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
  double:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T16:58:13+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: safer_longitudinal}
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
    restraint: {film_spool_slack: 0.018911, belt_force_scale: 2.715004, arms_stiffness: 5154.815611, arms_damping: 438.760015}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.682912
    initial_objective: 0.886043
    family_figures: {lateral_err_head_reduction_right: 0.09071, lateral_err_head_reduction_left: 0.06754, lateral_err_chest_reduction_right: 0.09317,
      lateral_err_chest_reduction_left: 0.06866}
    wall_time_s: 153.1
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
