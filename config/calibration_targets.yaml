# Calibration targets: every published volunteer figure the model can produce
# (the volunteer studies and the thesis, cited as in docs/sources.md), and the
# bundled recordings' corridors as trace targets. Read by `occupant calibrate` (docs/tuning.md).
#
# manoeuvres: vehicle inputs built with occupant_ros.model.manoeuvres; every number has a unit
#   and a source. `err` (optional): ERR force [N] and how long before the onset it fires [s].
#   `back_angle` (optional): the study's seat back [deg from +X] (the torso starts against it);
#   `body` (optional): the preset of config/bodies.yaml standing for the study's volunteers.
#   Without them the manoeuvre runs model.yaml's seat back and body (thesis §3.1: 104 deg, AM50).
# figures: one published number each. quantity is what the model computes for it:
#   peak_x        largest forward displacement of `point` (head | chest | t1) [m]
#   peak_abs_y    largest |lateral| displacement of `point` [m]
#   steady_x      mean forward displacement of `point` over the last `steady_window` of the
#                 hold phase [m]
#   reduction     (baseline - manoeuvre) of `measure` (steady_x | peak_abs_y) of `point`, in m,
#                 or as a fraction of the baseline when unit is "1"
#   ratio         model value of figure `numerator` / model value of figure `denominator` ["1"]
#   Each figure: value, unit, source, study (the study held out together in cross-validation),
#   weight > 0 (relative, in the family objective), fit (false: reported, not fitted; default true).
# traces: recordings (relative to the repository root) whose corridors the seven sets of a
#   family follow, inner (set A) to outer (set G) bound; weight > 0 per recording.
#   magnitudes_from (optional): channel -> the other studies whose published figures set that
#   channel's reconstructed magnitude (tools/reconstruction.yaml). Leaving one of those studies
#   out (cross-validation) leaves these channels out too, so the fold stays independent of it.
version: 1
steady_window: {value: 0.3, unit: s, source: "assumed: last 0.3 s of the 1.6 s hold is steady (thesis §2.3.1 'steady state braking')"}

manoeuvres:
  braking_1g1:
    generator: braking
    severity: {value: 1.1, unit: g, source: "ref: SAFER Longitudinal, autonomous braking approx. 1.1 g [O13]"}
    rise: {value: 0.25, unit: s, source: "assumed: pulse shape not published"}
    hold: {value: 1.6, unit: s, source: "assumed: pulse length not published"}
    occupant: passenger
    back_angle: {value: 112.0, unit: deg, source: "ref: SAFER Longitudinal passenger seat back 112 deg to horizontal [thesis §3.3.1]"}
  braking_1g1_driver:
    generator: braking
    severity: {value: 1.1, unit: g, source: "ref: same manoeuvre, driver position [Ö13]"}
    rise: {value: 0.25, unit: s, source: "assumed: pulse shape not published"}
    hold: {value: 1.6, unit: s, source: "assumed: pulse length not published"}
    occupant: driver
  braking_1g1_err:
    generator: braking
    severity: {value: 1.1, unit: g, source: "ref: SAFER Longitudinal [O13]"}
    rise: {value: 0.25, unit: s, source: "assumed: pulse shape not published"}
    hold: {value: 1.6, unit: s, source: "assumed: pulse length not published"}
    occupant: passenger
    back_angle: {value: 112.0, unit: deg, source: "ref: SAFER Longitudinal passenger seat back 112 deg to horizontal [thesis §3.3.1]"}
    err:
      force: {value: 170.0, unit: N, source: "ref: ERR 170 N [thesis §2.3.1], [O13]"}
      lead: {value: 0.2, unit: s, source: "ref: triggered 200 ms before deceleration onset [thesis §2.3.1]"}
  braking_1g1_female:
    generator: braking
    severity: {value: 1.1, unit: g, source: "ref: SAFER Longitudinal [O13]"}
    rise: {value: 0.25, unit: s, source: "assumed: pulse shape not published"}
    hold: {value: 1.6, unit: s, source: "assumed: pulse length not published"}
    occupant: passenger
    back_angle: {value: 112.0, unit: deg, source: "ref: SAFER Longitudinal passenger seat back 112 deg to horizontal [thesis §3.3.1]"}
    body: {value: AF50, unit: "-", source: "assumed: the 50th-percentile female (ANSUR II) stands for the 9 female volunteers [O13], whose own statures are not in the sources used here"}
  braking_1g1_err_female:
    generator: braking
    severity: {value: 1.1, unit: g, source: "ref: SAFER Longitudinal [O13]"}
    rise: {value: 0.25, unit: s, source: "assumed: pulse shape not published"}
    hold: {value: 1.6, unit: s, source: "assumed: pulse length not published"}
    occupant: passenger
    back_angle: {value: 112.0, unit: deg, source: "ref: SAFER Longitudinal passenger seat back 112 deg to horizontal [thesis §3.3.1]"}
    err:
      force: {value: 170.0, unit: N, source: "ref: ERR 170 N [thesis §2.3.1], [O13]"}
      lead: {value: 0.2, unit: s, source: "ref: triggered 200 ms before deceleration onset [thesis §2.3.1]"}
    body: {value: AF50, unit: "-", source: "assumed: the 50th-percentile female (ANSUR II) stands for the 9 female volunteers [O13], whose own statures are not in the sources used here"}
  lane_change_right:
    generator: lane_change
    severity: {value: 0.5, unit: g, source: "assumed: [M11] severity not published; SAFER Lateral level (ref)"}
    duration: {value: 2.0, unit: s, source: "assumed: [M11] duration not published"}
    left_first: false
    occupant: passenger
  lane_change_right_err:
    generator: lane_change
    severity: {value: 0.5, unit: g, source: "assumed: [M11] severity not published"}
    duration: {value: 2.0, unit: s, source: "assumed: [M11] duration not published"}
    left_first: false
    occupant: passenger
    err:
      force: {value: 110.0, unit: N, source: "ref: ERR 110 N [thesis §2.3.1], [M11]"}
      lead: {value: 0.12, unit: s, source: "ref: triggered 120 ms before the manoeuvre [thesis §2.3.1], [M11]"}
  lane_change_left:
    generator: lane_change
    severity: {value: 0.5, unit: g, source: "assumed: [M11] severity not published"}
    duration: {value: 2.0, unit: s, source: "assumed: [M11] duration not published"}
    left_first: true
    occupant: passenger
  lane_change_left_err:
    generator: lane_change
    severity: {value: 0.5, unit: g, source: "assumed: [M11] severity not published"}
    duration: {value: 2.0, unit: s, source: "assumed: [M11] duration not published"}
    left_first: true
    occupant: passenger
    err:
      force: {value: 110.0, unit: N, source: "ref: ERR 110 N [thesis §2.3.1], [M11]"}
      lead: {value: 0.12, unit: s, source: "ref: triggered 120 ms before the manoeuvre [thesis §2.3.1], [M11]"}

figures:
  passenger_head_peak:
    quantity: peak_x
    point: head
    manoeuvre: braking_1g1
    value: 0.195
    unit: m
    source: "thesis footnote 3; O13 (mean of 11 M + 9 F)"
    study: safer_longitudinal
    weight: 1.0
  passenger_chest_peak:
    quantity: peak_x
    point: chest
    manoeuvre: braking_1g1
    value: 0.1096
    unit: m
    source: "thesis footnote 3"
    study: safer_longitudinal
    weight: 1.0
  driver_head_peak:
    quantity: peak_x
    point: head
    manoeuvre: braking_1g1_driver
    value: 0.111
    unit: m
    source: "thesis footnote 3; Ö13"
    study: safer_longitudinal
    weight: 1.0
  driver_chest_peak:
    quantity: peak_x
    point: chest
    manoeuvre: braking_1g1_driver
    value: 0.071
    unit: m
    source: "thesis footnote 3"
    study: safer_longitudinal
    weight: 0.5
  passenger_driver_head_ratio:
    quantity: ratio
    numerator: passenger_head_peak
    denominator: driver_head_peak
    value: 1.76
    unit: "1"
    source: "thesis §2.2"
    study: safer_longitudinal
    weight: 1.0
  passenger_driver_chest_ratio:
    quantity: ratio
    numerator: passenger_chest_peak
    denominator: driver_chest_peak
    value: 1.54
    unit: "1"
    source: "thesis §2.2"
    study: safer_longitudinal
    weight: 0.5
  plotted_head_peak_no1:
    quantity: peak_x
    point: head
    manoeuvre: braking_1g1
    value: 0.170
    unit: m
    source: "thesis §5.2 (maximum of the dataset No. 1 mean as plotted by the thesis)"
    study: safer_longitudinal
    weight: 1.0
    fit: false  # the same mean as passenger_head_peak, read off a plot; the footnote's 195 mm is fitted
  err_head_reduction_male:
    quantity: reduction
    measure: steady_x
    point: head
    manoeuvre: braking_1g1_err
    baseline: braking_1g1
    value: 0.066
    unit: m
    source: "thesis §2.3.1; O13 (males)"
    study: safer_longitudinal
    weight: 1.0
  err_t1_reduction_male:
    quantity: reduction
    measure: steady_x
    point: t1
    manoeuvre: braking_1g1_err
    baseline: braking_1g1
    value: 0.051
    unit: m
    source: "thesis §2.3.1; O13 (males)"
    study: safer_longitudinal
    weight: 1.0
  err_head_reduction_female:
    quantity: reduction
    measure: steady_x
    point: head
    manoeuvre: braking_1g1_err_female
    baseline: braking_1g1_female
    value: 0.081
    unit: m
    source: "thesis §2.3.1; O13 (females)"
    study: safer_longitudinal
    weight: 0.8  # on the female body; 9 female against 11 male volunteers [O13]
  err_t1_reduction_female:
    quantity: reduction
    measure: steady_x
    point: t1
    manoeuvre: braking_1g1_err_female
    baseline: braking_1g1_female
    value: 0.081
    unit: m
    source: "thesis §2.3.1; O13 (females)"
    study: safer_longitudinal
    weight: 0.8
  lateral_err_head_reduction_right:
    quantity: reduction
    measure: peak_abs_y
    point: head
    manoeuvre: lane_change_right_err
    baseline: lane_change_right
    value: 0.09
    unit: "1"
    source: "thesis §2.3.1; M11 (initial direction right)"
    study: m11
    weight: 0.25  # manoeuvre severity and shape assumed
  lateral_err_head_reduction_left:
    quantity: reduction
    measure: peak_abs_y
    point: head
    manoeuvre: lane_change_left_err
    baseline: lane_change_left
    value: 0.15
    unit: "1"
    source: "thesis §2.3.1; M11 (initial direction left)"
    study: m11
    weight: 0.25
  lateral_err_chest_reduction_right:
    quantity: reduction
    measure: peak_abs_y
    point: chest
    manoeuvre: lane_change_right_err
    baseline: lane_change_right
    value: 0.44
    unit: "1"
    source: "thesis §2.3.1; M11 (initial direction right)"
    study: m11
    weight: 0.25
  lateral_err_chest_reduction_left:
    quantity: reduction
    measure: peak_abs_y
    point: chest
    manoeuvre: lane_change_left_err
    baseline: lane_change_left
    value: 0.46
    unit: "1"
    source: "thesis §2.3.1; M11 (initial direction left)"
    study: m11
    weight: 0.25

traces:
  safer_longitudinal_braking_standard:
    file: bags/safer_longitudinal_braking_standard.mcap
    study: safer_longitudinal
    weight: 1.0
  safer_longitudinal_braking_err:
    file: bags/safer_longitudinal_braking_err.mcap
    study: safer_longitudinal
    weight: 0.5
  safer_lateral_combined_standard:
    file: bags/safer_lateral_combined_standard.mcap
    study: safer_lateral
    weight: 1.0
    magnitudes_from: {head_x: [safer_longitudinal], t1_x: [safer_longitudinal]}  # "about half the 1.1 g value"
  safer_lateral_lane_change_standard:
    file: bags/safer_lateral_lane_change_standard.mcap
    study: safer_lateral
    weight: 2.0  # lateral response: no published figure constrains it, only these corridors
  safer_lateral_combined_err:
    file: bags/safer_lateral_combined_err.mcap
    study: safer_lateral
    weight: 1.0
    # forward: No. 2's (from SAFER Longitudinal) cut by a third; lateral: No. 2's cut by the [M11] reductions
    magnitudes_from: {head_x: [safer_longitudinal], t1_x: [safer_longitudinal], head_y: [m11], t1_y: [m11]}
  graz_combined_standard:
    file: bags/graz_combined_standard.mcap
    study: graz
    weight: 2.0  # see safer_lateral_lane_change_standard
    # forward: "less than No. 1 at 1 g"; lateral: "a little above the 0.5 g SAFER value"
    magnitudes_from: {head_x: [safer_longitudinal], t1_x: [safer_longitudinal], head_y: [safer_lateral],
                      t1_y: [safer_lateral]}
