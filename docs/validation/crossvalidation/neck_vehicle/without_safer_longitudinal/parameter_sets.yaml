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
  SA: {k_theta: 334.744, k_phi: 778.359, c_theta: 128.811, c_phi: 72.3486, gamma_seat: 8.76976}
  SB: {k_theta: 374.863, k_phi: 746.699, c_theta: 132.922, c_phi: 74.2221, gamma_seat: 8.95304}
  SC: {k_theta: 419.79, k_phi: 716.327, c_theta: 137.163, c_phi: 76.1442, gamma_seat: 9.14015}
  SD: {k_theta: 470.102, k_phi: 687.19, c_theta: 141.54, c_phi: 78.1161, gamma_seat: 9.33117}
  SE: {k_theta: 526.444, k_phi: 659.238, c_theta: 146.057, c_phi: 80.139, gamma_seat: 9.52618}
  SF: {k_theta: 589.539, k_phi: 632.423, c_theta: 150.718, c_phi: 82.2144, gamma_seat: 9.72527}
  SG: {k_theta: 660.195, k_phi: 606.699, c_theta: 155.528, c_phi: 84.3434, gamma_seat: 9.92851}
double:
  DA: {k_theta1: 1327.41, k_phi: 1222.73, k_theta2: 127.59, c_theta1: 159.647, c_phi: 93.873, c_theta2: 120.373, gamma_seat: 5.79084}
  DB: {k_theta1: 976.166, k_phi: 1172.81, k_theta2: 97.0339, c_theta1: 160.156, c_phi: 64.6324, c_theta2: 79.5137, gamma_seat: 6.28553}
  DC: {k_theta1: 717.865, k_phi: 1124.93, k_theta2: 73.7954, c_theta1: 160.667, c_phi: 44.5, c_theta2: 52.5235, gamma_seat: 6.82247}
  DD: {k_theta1: 527.913, k_phi: 1079.0, k_theta2: 56.1222, c_theta1: 161.18, c_phi: 30.6387, c_theta2: 34.6949, gamma_seat: 7.40528}
  DE: {k_theta1: 388.223, k_phi: 1034.95, k_theta2: 42.6815, c_theta1: 161.695, c_phi: 21.095, c_theta2: 22.918, gamma_seat: 8.03788}
  DF: {k_theta1: 285.496, k_phi: 992.699, k_theta2: 32.4598, c_theta1: 162.211, c_phi: 14.5241, c_theta2: 15.1387, gamma_seat: 8.72452}
  DG: {k_theta1: 209.952, k_phi: 952.171, k_theta2: 24.686, c_theta1: 162.729, c_phi: 10.0, c_theta2: 10.0, gamma_seat: 9.46981}
provenance:
  single:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T16:58:12+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: safer_longitudinal}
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
    restraint: {film_spool_slack: 0.024609, belt_force_scale: 2.537478, arms_stiffness: 4419.853046, arms_damping: 801.887405}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.634231
    initial_objective: 0.784473
    family_figures: {lateral_err_head_reduction_right: 0.09033, lateral_err_head_reduction_left: 0.09415, lateral_err_chest_reduction_right: 0.09033,
      lateral_err_chest_reduction_left: 0.09415}
    wall_time_s: 178.2
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
  double:
    tool: occupant calibrate (occupant_ros 0.1.0)
    date_utc: '2026-12-14T16:58:12+00:00'
    targets: {file: calibration_targets.yaml, sha256: e8e6768000bd67cb90375faacdc598cda7a6b8f6b77f7ac098117cbc0ded03c3, excluded_study: safer_longitudinal}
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
    restraint: {film_spool_slack: 0.024609, belt_force_scale: 2.537478, arms_stiffness: 4419.853046, arms_damping: 801.887405}
    restraint_units: {film_spool_slack: m, belt_force_scale: '1', arms_stiffness: N/m, arms_damping: N*s/m}
    objective: 0.684496
    initial_objective: 0.879657
    family_figures: {lateral_err_head_reduction_right: 0.09004, lateral_err_head_reduction_left: 0.06774, lateral_err_chest_reduction_right: 0.09063,
      lateral_err_chest_reduction_left: 0.06833}
    wall_time_s: 153.8
    reference_note: published figures (../shared/reference) and reconstructed recordings (bags/)
