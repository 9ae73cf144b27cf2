# Parameters of occupant_node and occupant_lifecycle_node (ros2 run occupant_ros occupant_node --ros-args --params-file <this file>).
# Values here are the node's defaults (test/test_node_io.py checks they match occupant_ros.node._parameters.default_values()).
# Model constants come from config/model.yaml; only the node-level choices are set here.
# Keyed /** so the values apply under any namespace and node name (-r __ns:=/car, -r __node:=...).
/**:
  ros__parameters:
    model: double              # - : single | double; default = occupant simulate's (occupant_ros.config.DEFAULT_MODEL)
    parameter_set: DD          # - : config/parameter_sets.yaml name; '' = the model's default (DEFAULT_PARAMETER_SET)
    occupant: passenger        # - : passenger | driver (DEFAULT_OCCUPANT)
    drive: lhd                 # - : lhd | rhd (DEFAULT_DRIVE)
    belt: standard             # - : standard | err (DEFAULT_BELT)
    input: imu                 # - : imu (sensor_msgs/Imu on 'imu') | accel (AccelStamped on 'accel'); read-only
    sensor_to_hip: [0.0, 0.0]  # m : sensor -> hip [x, y], vehicle frame; model.yaml vehicle.sensor_to_hip_* (assumed)
    mounting_rpy: [0.0, 0.0, 0.0]  # rad : IMU frame in the vehicle frame; assumed identity (recording convention, imu_link = base_link axes)
    err_peak_force: 170.0      # N : model.yaml err.peak_force (thesis §3.3.1, 3.3.2)
    err_ramp_slope: 1700.0     # N/s : model.yaml err.ramp_slope (assumed, 0.1 s to peak)
    err_duration: 2.0          # s : model.yaml err.duration (assumed)
    err_activation_time: -1.0  # s : after the first sample following a (re)start; < 0 = disabled (model.yaml: null)
    max_input_gap: 0.1         # s : longer stamp gap -> reset with warning (assumed: 10 samples at 100 Hz)
    max_time_jump_back: 1.0    # s : stamp back by more -> reset and accept (looping recording); less -> dropped (assumed)
    validity_acceleration: 15.0  # m/s^2 : ~1.5 g, beyond the volunteer manoeuvres (assumed)
    frame_id: base_link        # - : REP 105 vehicle frame of the displacements and the belt force
    position_frame_id: occupant_base  # - : frame of the positions and markers: the sensor point, axes of frame_id (urdf/occupant.urdf)
    marker_rate: 30.0          # Hz : markers on the input time axis, 0 = off (assumed: RViz frame rate)
    joint_state_rate: 0.0      # Hz : ~/joint_states on the input time axis, 0 = with every sample (assumed: every output at the input rate unless decimated)
    family: []                 # - : parameter set names for family mode, e.g. [DA, DB, DC, DD, DE, DF, DG]; [] = single set
    max_input_loss: 0.001      # - : share of input lost before the node (sequence numbers or stamp gaps) -> diagnostics WARN (assumed)
    max_latency_p99: 0.01      # s : stamp-to-publish p99 above this -> diagnostics WARN (assumed: ten 1 kHz samples)
    parameter_sets_file: ''    # - : parameter-set file (as occupant tune writes); '' = config/parameter_sets.yaml
    posture_theta1: 104.0      # deg : initial torso angle to +X, 40-150; model.yaml posture.theta1 (thesis 3.1)
    posture_phi: 90.0          # deg : initial torso azimuth about +X, 45-135 (90 = no sideways lean); model.yaml posture.phi (assumed)
    posture_theta2: 80.0       # deg : initial head-rod angle to +X, double model, 30-150; model.yaml posture.theta2 (assumed)
    body: ''                   # - : occupant size preset of config/bodies.yaml (AF05 | AM50 | AM95); '' = model.yaml's occupant (the reference body, AM50)
    forecast_enabled: false    # - : forecast thread and ~/forecast/* outputs; read-only (docs/node.md, Forecast)
    forecast_rate_hz: 50.0     # Hz : forecasts on the input time axis, 0.01-1000, at most one per input sample (assumed: a 20 ms decision cycle)
    forecast_horizon_s: 1.5    # s : the forecast predicts this far after the last sample (warning-to-impact 0.7-1.5 s, docs/forecast.md)
    forecast_profile: hold     # - : hold | ramp, the vehicle motion assumed over the horizon (docs/forecast.md)
    forecast_ramp_decel: 9.81  # m/s^2 : ramp target deceleration (occupant forecast's default ramp:9.81:25)
    forecast_ramp_jerk: 25.0   # m/s^3 : ramp jerk (occupant forecast's default ramp:9.81:25)
    forecast_ttc_timeout_s: 0.1  # s : a time to collision whose decision stamp is older than this is stale, 0.001-10 (assumed: two cycles of a 20 Hz pre-crash sensor fusion; docs/node.md)
