# Loosely coupled INS on the rtklibexplorer GNSS_IMU car drive (../shared/data/rtklibexplorer-gnss-imu,
# SOURCE.md): the 100 Hz IMU (axes, units and time mapping from SOURCE.md's measured facts) fused with
# the RTK solution's positions and velocities (4 Hz). Run from the repository root:
#   build/bin/gilnav replay --config config/rtklibexplorer_lc_ins.yaml --out out/drive_lc
#   ... --outage 243380:243410 --outage 243470:243500 ...   (GNSS cut in those GPST windows)
run:
  mode: lc_ins
input:
  position_fixes: ../shared/data/rtklibexplorer-gnss-imu/drive_0708/gnss_1934_sf.pos
imu:
  file: ../shared/data/rtklibexplorer-gnss-imu/drive_0708/imu_1934.csv
  format: columns
  columns: [ax, ay, az, gx, gy, gz, t]
  accel_unit: g
  gyro_unit: deg_s
  time_base: sensor_ms_timetag
  timetag_file: ../shared/data/rtklibexplorer-gnss-imu/drive_0708/imu_1934.csv.tag
  time_offset_s: -0.125            # logging delay (the repository's drive_config.py)
  rpy_s_b_deg: [180, -6.79, 185.35]  # body (front-right-down) w.r.t. the sensor: [180, 0, 180] + misalignment [0, -6.79, 5.35]
  rate_hz: 100
  drop_duplicates: true            # 1,138 logger duplicates
extrinsics:
  # IMU -> GNSS antenna, body FRD [m]: drive_config.py's gnss_offset [0, -0.05, -0.65] minus imu_offset [0, 0, -0.65].
  p_b_antenna_m: [0, -0.05, 0]
ins:
  # The IMU's model is not stated. Its noise at rest is about ten times the datasheet (engine and road
  # vibration: gyro 2.5 deg/s, accelerometer norm 0.13 m/s^2 per 100 Hz sample), its gyro biases reach
  # 600 deg/h and the accelerometer reads 1.4 % (14 mg) high at rest: the figures below are for that.
  gyro_arw_deg_per_sqrt_h: 10.0     # vibration (2.5 deg/s per 100 Hz sample on the y gyro at rest)
  accel_vrw_m_s_per_sqrt_h: 2.0     # vibration (0.13 m/s^2 per sample at rest, 0.4-0.7 driving)
  gyro_bias_sigma_deg_per_h: 100
  gyro_bias_corr_time_h: 0.1
  accel_bias_sigma_mgal: 5000
  accel_bias_corr_time_h: 0.1
  init_gyro_bias_sigma_deg_per_h: 1000
  init_accel_bias_sigma_mgal: 20000
  stationary_max_accel_std_m_s2: 0.2
  stationary_max_gyro_deg_s: 3.0
  align_min_speed_m_s: 2.0
lc:
  min_sigma_m: 0.02
  min_velocity_sigma_m_s: 0.05
  # The .pos velocities (sdve/sdvn/sdvu 0.03-0.075 m/s) differ from the positions' own rate by
  # 0.16 m/s RMS over the moving epochs: their sigmas are about three times too small. At 1.5-2x the
  # filter rejects dozens of them and resets; at 3x none (full-GNSS 2D RMS 6.5 cm).
  velocity_sigma_scale: 3
zupt:
  zaru_sigma_deg_s: 0.3
  # After 20 s without GNSS the estimated speed is off by 0.5-1 m/s: a stop then failed the 0.3 m/s gate,
  # went without zero-velocity updates and drifted (fgo_ss, outage 243440: 17.6 m at 30 s, 3.7 m with 1.0).
  # The quiet-IMU and deceleration tests still guard the moving car; the EKF's 15 outage windows are
  # unchanged by it.
  max_speed_m_s: 1.0
nhc:
  # The body z axis from the mounting angles above is not the car's to better than about half a degree,
  # so the car's motion has a body-vertical part of a few cm/s per m/s; a tight vertical constraint then
  # tilts the solution in outages (30 s errors of 37 m instead of 11 m on the first window).
  vertical_sigma_m_s: 1.0
  lateral_sigma_m_s: 0.1
output:
  interval_s: 0.01
