# gilnav configuration: every key the modules read, with its default. Units are in the key names
# (_s seconds, _m metres, _deg degrees, _per_sqrt_s / _per_sqrt_h random-walk densities) and are
# converted once on load. Unknown keys are errors (they name the key and the line). Override any key
# on the command line with --set section.key=value (the command line wins).
# `gilnav config --config FILE` prints the effective configuration with every default filled in.
# Regenerate the body with: build/bin/gilnav config
doppler:
  cn0_ref_dbhz: 45
  cn0_scale_db: 10
  drift_initial_sigma_m_s: 10
  drift_noise_m_s_per_sqrt_s: 0.1
  enabled: false
  gate_probability: 0.9999
  outlier_sigma_factor: 4
  range_rate_sigma_m_s: 0.1
  systems: [G, E]
  velocity_sigma_m_s: 0.1
  weighting: elevation
ephemeris:
  allow_unhealthy: false
  galileo_max_before_toe_s: 1800
  galileo_message: prefer_inav
  max_age_beidou_s: 3600
  max_age_galileo_s: 10800
  max_age_glonass_s: 900
  max_age_gps_s: 7200
  max_age_qzss_s: 3600
  screen: true
  screen_max_clock_difference_m: 100
  screen_max_position_difference_m: 1000
  screen_window_s: 21600
eval:
  convergence_thresholds_m: [0.2, 0.1]
  skip_s: 0
  time_tolerance_s: 0.005
extrinsics:
  R_b_l_row_major: [1, 0, 0, 0, 1, 0, 0, 0, 1]
  p_b_antenna_m: [0, 0, 0]
  p_b_l_m: [0, 0, 0]
fgo:
  batch:
    max_iterations: 30
    max_time_s: 300
    multiscan_neighbours: 2
    outlier_rounds: 3
    outlier_sigmas: 3
  covariance_interval_s: 0.5
  dd:
    base_position_ecef_m: []
    clock_drift_noise_m_s_per_sqrt_s: 0.5
    code_sigma_m: 0.3
    doppler: true
    doppler_sigma_m_s: 0.03
  factors:
    gnss: ppp
    lidar: true
  gnss_loss_sigmas: 3
  gnss_outlier_rounds: 6
  gnss_outlier_sigmas: 4
  init_after_s: 5
  lidar_keyframe_min_interval_s: 0
  lidar_loss_sigmas: 2
  lidar_max_correspondences: 200
  lidar_pairs: 3
  loss: huber
  max_keyframe_interval_s: 0.5
  motion: ins
  output_covariance: true
  reintegrate_accel_bias_m_s2: 0.02
  reintegrate_gyro_bias_deg_h: 20
  solver:
    max_iterations: 8
    max_time_s: 1
  window_size: 10
filter:
  align_window_s: 1
  max_ambiguities: 60
  max_imu_dt_s: 1
  max_imu_gap_s: 0.05
  unknown_heading_sigma_deg: 90
imu:
  accel_unit: m_s
  columns: [week, tow, dtheta_x, dtheta_y, dtheta_z, dv_x, dv_y, dv_z]
  delimiter: ","
  drop_duplicates: false
  file: ""
  format: gilnav_csv
  gyro_unit: rad
  header_lines: 0
  max_gap_s: 0
  rate_hz: 200
  rpy_s_b_deg: [0, 0, 0]
  startup_window_s: 1
  time_base: gpst_week_tow
  time_offset_s: 0
  timetag_file: ""
input:
  base_obs: ""
  clk: []
  code_biases: []
  lidar_index: ""
  nav: []
  obs: ""
  position_fixes: ""
  receiver_antenna: ""
  satellite_antex: ""
  sp3: []
ins:
  accel_bias_corr_time_h: 1
  accel_bias_rw_mgal_per_sqrt_h: 0
  accel_bias_sigma_mgal: 1500
  accel_scale_sigma_ppm: 1000
  accel_vrw_m_s_per_sqrt_h: 0.18
  align_course_heading_sigma_deg: 2
  align_min_speed_m_s: 3
  estimate_scale_factors: false
  gravity_norm_tolerance: 0.1
  gyro_arw_deg_per_sqrt_h: 0.34
  gyro_bias_corr_time_h: 1
  gyro_bias_rw_deg_per_h_per_sqrt_h: 0
  gyro_bias_sigma_deg_per_h: 8
  gyro_scale_sigma_ppm: 1000
  gyrocompass_max_heading_sigma_deg: 3
  init_accel_bias_sigma_mgal: 1500
  init_accel_scale_sigma_ppm: 1000
  init_gyro_bias_sigma_deg_per_h: 8
  init_gyro_scale_sigma_ppm: 1000
  init_heading_sigma_deg: 5
  init_position_sigma_m: 10
  init_roll_pitch_sigma_deg: 1
  init_velocity_sigma_m_s: 0.5
  scale_corr_time_h: 1
  scale_rw_ppm_per_sqrt_h: 0
  stationary_max_accel_std_m_s2: 0.15
  stationary_max_gyro_deg_s: 1
lc:
  default_sigma_m: 1
  default_velocity_sigma_m_s: 0.1
  gate_probability: 0.9999
  max_rejections_before_reset: 5
  min_sigma_m: 0.02
  min_velocity_sigma_m_s: 0.02
  sigma_scale: 1
  use_velocity: true
  velocity_sigma_scale: 1
lidar:
  features:
    curvature_half_window: 5
    dense_edges_per_sector: 10
    dense_voxel_m: 0.3
    edge_curvature_min_m2: 1
    max_edges: 400
    max_edges_per_sector: 2
    max_planes: 1200
    max_planes_per_sector: 10
    max_range_m: 100
    min_range_m: 5
    plane_curvature_max_m2: 0.1
    sectors_per_ring: 6
    silhouette_edges: false
  match:
    line_min_eigen_ratio: 3
    line_min_spread_m: 0.2
    line_neighbours: 5
    max_neighbour_distance_m: 1.5
    plane_max_rms_m: 0.03
    plane_min_spread_m: 0.3
    plane_neighbours: 8
  min_features: 30
  rings: 0
  rotation_hz: 10
  update:
    correspondence_gate_probability: 0.99
    degeneracy_length_m: 10
    degeneracy_ratio: 0.005
    degeneracy_sigma_m: 0.5
    enabled: true
    frame_gate_probability: 0.999
    min_correspondences: 20
    robust_k: 3
    sigma_line_m: 0.1
    sigma_plane_m: 0.2
    use_lines: false
    use_planes: true
    window_size: 4
nhc:
  enabled: true
  interval_s: 0.1
  lateral_sigma_m_s: 0.1
  min_speed_m_s: 1
  vertical_sigma_m_s: 0.1
output:
  interval_s: 0
  kml_interval_s: 1
  nmea: []
  nmea_rate_hz: 1
  nmea_sentences: [GGA, RMC, GST, VTG]
  nmea_talker: GN
  nmea_tcp_max_clients: 4
  nmea_tcp_send_buffer_bytes: 65536
  nmea_tcp_stall_s: 5
  pos_time: calendar
  status_hold_s: 1.5
  trajectory_formats: [tum]
  update_log: false
ppp:
  ambiguity_sigma_m: 30
  clock_sigma_m: 300000
  cn0_ref_dbhz: 45
  cn0_scale_db: 10
  code_correlation_time_s: 5
  code_sigma_m: 0.3
  eclipse_sigma_factor: 1
  elevation_mask_deg: 10
  estimate_gradients: false
  exclude_eclipsing: false
  exclude_sats: []
  galileo_fallback_pco_m: [0.12, -0.01, 0.8]
  gate_probability: 0.9999
  gradient_initial_sigma_m: 0.003
  gradient_noise_m_per_sqrt_h: 0.0003
  initial_position_sigma_m: 30
  iono_free_noise_factor: 3
  kinematic_position_noise_m_per_sqrt_s: 10
  mapping_function: gmf
  max_gap_s: 120
  phase_correlation_time_s: 5
  phase_sigma_m: 0.003
  receiver_antenna: true
  satellite_antenna: true
  shapiro: true
  slip_doppler_check_dual_frequency: false
  slip_doppler_threshold_cycles: 0.5
  slip_doppler_threshold_cycles_per_s: 0.3
  slip_gf_fit_points: 5
  slip_gf_max_scale: 3
  slip_gf_scale_elevation_deg: 15
  slip_gf_sigma_factor: 4
  slip_gf_threshold_m: 0.05
  slip_max_gap_s: 60
  slip_mw_min_sigma_cycles: 0.1
  slip_mw_min_threshold_cycles: 1.5
  slip_mw_prior_sigma_cycles: 1
  slip_mw_sigma_factor: 4
  solid_tide: true
  systems: [G, E]
  uncalibrated_satellite_sigma_factor: 2
  weighting: elevation
  wind_up: true
  zwd_initial_sigma_m: 0.3
  zwd_noise_m_per_sqrt_h: 0.006
rt:
  buffer:
    fix: 50
    gnss: 50
    imu: 4000
    lidar: 2
  deadline_ms:
    fix: 100
    gnss: 100
    imu: 50
    lidar: 100
  delay_s:
    fix: 0
    gnss: 0
    imu: 0
    lidar: 0
  estimator_nice: 5
  faults:
    jump_at_s: 0
    jump_s: 0
    jump_sensor: ""
    late_delay_s: 0
    late_from_s: 0
    late_sensor: ""
    late_to_s: 0
    stop_after_s: 0
    stop_sensor: ""
  gap_report_s: 1
  health_log: health.jsonl
  health_period_s: 1
  reorder_window_s: 0.01
  silent_after_s: 2
  speed: 1
run:
  end_tow: -1
  end_week: -1
  interval_s: 0
  mode: spp
  outages: []
  start_tow: -1
  start_week: -1
signals:
  C:
    band1_codes: [C2I, C2X, C2Q]
    band1_phases: [L2I, L2X, L2Q]
    band2_codes: [C6I, C6X, C6Q]
    band2_phases: [L6I, L6X, L6Q]
  E:
    band1_codes: [C1C, C1X, C1B]
    band1_phases: [L1C, L1X, L1B]
    band2_codes: [C5Q, C5X, C5I]
    band2_phases: [L5Q, L5X, L5I]
  G:
    band1_codes: [C1W, C1C, C1P, C1X]
    band1_phases: [L1C, L1W, L1P, L1X]
    band2_codes: [C2W, C2P, C2L, C2X, C2S]
    band2_phases: [L2W, L2P, L2L, L2X, L2S]
  J:
    band1_codes: [C1C, C1X]
    band1_phases: [L1C, L1X]
    band2_codes: [C2L, C2X, C2S]
    band2_phases: [L2L, L2X, L2S]
  R:
    band1_codes: [C1P, C1C]
    band1_phases: [L1P, L1C]
    band2_codes: [C2P, C2C]
    band2_phases: [L2P, L2C]
spp:
  cn0_mask_dbhz: 0
  cn0_ref_dbhz: 45
  cn0_scale_db: 10
  code_sigma_m: 0.3
  elevation_mask_deg: 10
  exclude_sats: []
  glonass_sigma_factor: 1.5
  iono_free_noise_factor: 3
  iono_model_error: 0.5
  iono_unmodelled_sigma_m: 5
  ionosphere: klobuchar
  max_exclusions: 3
  max_pdop: 30
  max_unit_weight_sigma: 0
  min_redundancy: 1
  raim_fde: true
  raim_method: trial
  raim_probability: 0.999
  reject_raim_failure: false
  systems: [G, E]
  troposphere_sigma_m: 0.3
  weighting: elevation
vehicle:
  gate_probability: 0.9999
zupt:
  accel_window_s: 0.2
  enabled: true
  interval_s: 0.5
  max_accel_m_s2: 0.05
  max_speed_m_s: 0.3
  sigma_m_s: 0.05
  zaru: true
  zaru_sigma_deg_s: 0.05
