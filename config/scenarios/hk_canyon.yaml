# hk_canyon: a dense high-rise canyon like Tsim Sha Tsui, Hong Kong (the GLIO paper's urban data and
# the UrbanNav TST drive in ../shared/data/urbannav-tst-2021-05-17): towers of 30-150 m on both sides
# of 20-30 m streets, heavy NLOS reception, a consumer receiver (u-blox F9P-like tracking: low C/N0,
# phase lost on many signals, frequent loss of lock). Calibrated against the real drive's figures.
# Every key is documented in include/gilnav/sim/scenario.hpp; units are in the key names.
scenario:
  name: hk_canyon
  description: Hong Kong TST-like high-rise canyon, heavy NLOS, consumer receiver
  seed: 1
  duration_s: 180
  start_week: 2158          # 2021-05-17 (the UrbanNav TST day)
  start_tow_s: 109800       # Monday 06:30 GPST
  origin_lat_deg: 22.2980   # Nathan Road, Tsim Sha Tsui
  origin_lon_deg: 114.1720
  origin_h_m: 5.0
route:
  block_length_m: 130
  block_length_jitter_m: 30
  turn_probability: 0.5
  cruise_speed_m_s: 7.0
  max_accel_m_s2: 1.2
  stop_probability: 0.5
  stop_min_s: 5
  stop_max_s: 25
  lane_change_probability: 0.4
  hill_probability: 0.1
  hill_rise_max_m: 2.0
scene:
  density: dense
  street_width_m: 24
  height_min_m: 30
  height_max_m: 150
  building_probability: 0.95
  gap_min_m: 1
  gap_max_m: 6
  tree_probability: 0.2
imu:
  grade: mems
  rate_hz: 200
lidar:
  enabled: true
  model: hdl32e             # the UrbanNav platform carries an HDL-32E
  p_b_l_m: [0.0, 0.0, -1.5]
gnss:
  systems: [G, E, C]
  interval_s: 1
  elevation_mask_deg: 5
  p_b_antenna_m: [0.0, 0.0, -1.2]
  gps_l5: false
  code_sigma_m: 0.5
  phase_sigma_m: 0.004
  noise_from_cn0: true
  noise_cn0_ref_dbhz: 45
  cn0_zenith_dbhz: 42
  cn0_horizon_dbhz: 30
  cn0_fading_sigma_db: 4.0
  cn0_fading_tau_s: 2.0
  code_track_min_cn0_dbhz: 15
  phase_track_min_cn0_dbhz: 30
  phase_lock_time_s: 3
  slip_probability_ref: 0.01
  slip_cn0_ref_dbhz: 35
  slip_on_path_switch: true
  nlos_cn0_loss_db: 10
  reflection_coefficient: 0.5
  diffuse_code_sigma_m: 1.0
  diffuse_phase_sigma_m: 0.005
