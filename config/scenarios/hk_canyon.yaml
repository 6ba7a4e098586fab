# hk_canyon: a dense high-rise canyon like Tsim Sha Tsui, Hong Kong (the GLIO paper's urban data and
# the UrbanNav TST drive in ../shared/data/urbannav-tst-2021-05-17): blocks of 20-100 m on both sides
# of 36 m streets with side-street gaps, NLOS reception, a consumer receiver (u-blox F9P-like tracking:
# low C/N0, phase lost on most signals, frequent loss of lock).
# Calibrated against the real drive (G+E+C, 657 epochs) with scripts/hk_canyon_calibration.sh, which
# prints both side by side: satellites tracked per epoch (16.5: G 5.8, E 4.8, C 6.0), code without phase
# (62.7 %), phase LLI (10.5 %), C/N0 p10/median/p90 (20/31/38 dB-Hz), RTKLIB SPP (62 % of the epochs
# solved, 2D mean 6.0 m) and gilnav SPP (84 %, 5.3 m). Seeds 1 and 2 both land within a third of these
# (most within 10 %) except the 2D maximum, 1.4-2x the real one: the canyon's worst epochs are worse than
# the real drive's, while its 2D p95 matches. Tracked NLOS is ~20 % of the signals here: with this
# simulator's NLOS model (full specular excess path, no diffraction), more NLOS made the SPP errors
# 1.5-2.5x the real ones.
# Every key is documented in include/gilnav/sim/scenario.hpp; units are in the key names.
scenario:
  name: hk_canyon
  description: Hong Kong TST-like canyon calibrated to the UrbanNav drive, consumer receiver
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
  # The real drive (SPAN truth) averages 4.6 m/s and stands still 33 % of the time (TST traffic lights):
  # more and longer stops than a free grid walk (0.6 x 5-40 s: 4.6 / 3.9 m/s, 26 / 36 % stopped for
  # seeds 1 / 2).
  stop_probability: 0.6
  stop_min_s: 5
  stop_max_s: 40
  lane_change_probability: 0.4
  hill_probability: 0.1
  hill_rise_max_m: 2.0
scene:
  density: dense
  # TST along the UrbanNav route is a "medium urban" canyon (the dataset's own label, HK-Medium-Urban-1):
  # roughly 30-40 m facade to facade on Nathan Road, less on the cross streets (the generator has one
  # width: 36 m), 20-100 m blocks with side streets, lanes and open junctions between them. Solid
  # 30-150 m walls on 24 m streets left only 10 of the 16.5 satellites the F9P tracks there (and SPP
  # errors 4x the real ones).
  street_width_m: 36
  height_min_m: 20
  height_max_m: 100
  building_probability: 0.75   # a quarter of the lots are lanes, low podiums or open plots
  gap_min_m: 1
  gap_max_m: 20                # up to side-street width between blocks
  tree_probability: 0.2
imu:
  grade: mems
  rate_hz: 200
lidar:
  enabled: true
  model: hdl32e             # the UrbanNav platform carries an HDL-32E
  p_b_l_m: [0.0, 0.0, -1.5]
gnss:
  # physical effects a PPP corrects for, in the observations (gnss/satellites.atx holds the antennas)
  solid_tide: true
  shapiro: true
  phase_wind_up: true
  satellite_antenna_offsets: true
  systems: [G, E, C]
  interval_s: 1
  elevation_mask_deg: 5
  p_b_antenna_m: [0.0, 0.0, -1.2]
  gps_l5: false
  code_sigma_m: 0.5
  phase_sigma_m: 0.004
  noise_from_cn0: true
  noise_cn0_ref_dbhz: 45
  # The F9P's C/N0 on this drive: p90 38, median 31, p10 20 dB-Hz (G+E+C, primary band), well below a
  # geodetic receiver's 45-50 dB-Hz at zenith (a low-cost patch antenna on the car roof, and mostly low
  # or reflected signals). 37/26 dB-Hz (LOS, before fading and multipath) reproduces the three
  # percentiles within ~1 dB.
  cn0_zenith_dbhz: 37
  cn0_horizon_dbhz: 26
  cn0_fading_sigma_db: 4.0
  # Fading correlation 3 s (a car at ~5 m/s passes a lamp post, tree or facade edge shadow in seconds):
  # the phase-lock losses and re-locks across the 30 dB-Hz threshold then give the real LLI share
  # (10.5 %; 2 s gave ~12 %; the random slips below hardly matter next to them).
  cn0_fading_tau_s: 3.0
  code_track_min_cn0_dbhz: 15
  phase_track_min_cn0_dbhz: 30
  phase_lock_time_s: 3
  slip_probability_ref: 0.01
  slip_cn0_ref_dbhz: 35
  slip_on_path_switch: true
  # A single-bounce reflection turns RHCP into mostly LHCP, which a patch antenna rejects by 10-15 dB,
  # plus the facade's own reflection loss of a few dB: 14 dB (10 dB: more NLOS tracked, SPP errors ~10 %
  # higher and RTKLIB solving 56-58 % of the epochs instead of 66-67 %).
  nlos_cn0_loss_db: 14
  # Specular reflections off facades farther than ~100 m are rare in a real street (traffic, signs, trees
  # and rough, windowed facades break up the Fresnel zone), while the scene's ideal flat boxes reflect
  # at any range; 100 m (default 300) also brings RTKLIB's solved share from 51-59 % to ~65 % (real 62 %).
  reflection_max_distance_m: 100
  reflection_coefficient: 0.5
  diffuse_code_sigma_m: 1.0
  diffuse_phase_sigma_m: 0.005
constellation:
  # The real F9P file holds no BeiDou GEO (C01-C05) at all, although several stand 30-65 deg high over
  # Hong Kong (its BeiDou are IGSO C06-C16 and MEO): the receiver did not track them, so neither does the
  # simulated one (with GEOs the canyon tracked 8 BeiDou against the real 6).
  beidou_geo: false
  # broadcast orbit/clock errors of the GPS/Galileo size (per nav record; SP3 and CLK stay exact)
  broadcast_radial_sigma_m: 0.3
  broadcast_along_sigma_m: 1.0
  broadcast_cross_sigma_m: 0.6
  broadcast_clock_sigma_s: 1.5e-9
