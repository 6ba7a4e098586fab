# hk_canyon: a dense high-rise canyon like Tsim Sha Tsui, Hong Kong (the GLIO paper's urban data and
# the UrbanNav TST drive in ../shared/data/urbannav-tst-2021-05-17): blocks of 20-100 m on both sides
# of 36 m streets with side-street gaps, NLOS reception, a consumer receiver (u-blox F9P-like tracking:
# low C/N0, phase lost on most signals, frequent loss of lock).
# Calibrated against the real drive (G+E+C, 657 epochs) over seeds 1-8 and checked on seeds 9-12
# (scripts/hk_canyon_seeds.sh; one seed side by side with the real drive: scripts/hk_canyon_calibration.sh).
# Real: satellites tracked per epoch 16.5 (G 5.8, E 4.8, C 6.0), code without phase 62.7 %, phase LLI
# 10.5 %, C/N0 p10/median/p90 20/31/38 dB-Hz, RTKLIB SPP 62 % of the epochs solved, 2D mean 5.97 m,
# max 35.4 m; gilnav SPP 84 %, 5.28 m, 27.4 m. Seeds 1-8 (mean): 17.6 tracked, 62.8 %, 10.9 %,
# 20.5/31.1/38.1, RTKLIB 72 %, 5.70 m, median max 38.1 m; gilnav 94 %, 4.93 m, 36.8 m. Seeds 9-12: 17.5,
# 62.3 %, 10.9 %, 20.8/31.3/38.2, RTKLIB 78 %, 6.03 m, 36.3 m; gilnav 95 %, 5.14 m, 32.1 m. The RTKLIB
# solved share is the figure left high (README). The propagation physics below (Fresnel reflection,
# knife-edge diffraction) replaced a constant 14 dB NLOS loss with the full specular excess path, with
# which seeds 1-8 gave a 2D mean of 7.7 m and a median 2D max of 64 m (seeds 1 and 2, the first
# calibration's, were the easy end).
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
  # One height factor per 200 m of street (scene.street_segment_length_m, street_height_factor_min/max)
  # is left off: over seeds 1-12 it did not lower RTKLIB's solved share (0.5-1.5: 75 / 77 %, 0.7-1.6:
  # 74 / 77 %, 0.8-1.8: 75 / 78 % on seeds 1-8 / 9-12, against 72 / 78 % without; README).
  tree_probability: 0.2
  # Street life (LiDAR only, include/gilnav/sim/scene.hpp add_street_life; the GNSS above does not see
  # it): the dense preset (continuous low frontage, 12 vehicles per 100 m of lane, lead/follower traffic,
  # 25 pedestrians per 100 m of sidewalk, railings, signboards) with Nathan Road's share of buses.
  # Against the real TST HDL-32E scan (scripts/lidar_realism.sh, README "LiDAR realism").
  bus_fraction: 0.4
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
  # Fading 3.5 dB, correlation 3 s (a car at ~5 m/s passes a lamp post, tree or facade edge shadow in
  # seconds): the phase-lock losses and re-locks across the 30 dB-Hz threshold then give the real LLI
  # share (10.5 %; with diffraction 4 dB gave 12 %, 3 dB 9.7 %; the random slips below hardly matter).
  cn0_fading_sigma_db: 3.5
  cn0_fading_tau_s: 3.0
  # Tracking hysteresis as the F9P's datasheet has it (tracking -167 dBm, reacquisition -160 dBm: 7 dB
  # apart): a tracked signal is held down to 13 dB-Hz (the real file has C/N0 down to ~8), a signal not
  # tracked at the previous epoch needs 20 dB-Hz. Deep NLOS that only ever arrives weak is not picked
  # up; a satellite sliding behind a building edge is followed into its shadow. (Without it: 18.3
  # satellites tracked, 12.4 % LLI; a 10 dB gap (12/23) tracked 17.0 but RTKLIB solved 80 % of the
  # epochs, real 62 %.)
  code_track_min_cn0_dbhz: 13
  code_acquire_min_cn0_dbhz: 20
  phase_track_min_cn0_dbhz: 30
  phase_lock_time_s: 3
  slip_probability_ref: 0.01
  slip_cn0_ref_dbhz: 35
  slip_on_path_switch: true
  # Propagation physics (include/gilnav/sim/propagation.hpp). Each facade reflection loses what the
  # Fresnel equations of concrete (ITU-R P.2040: eps' 5.31, 0.047 S/m at L-band) give for its grazing
  # angle, as RHCP and LHCP, the LHCP part rejected by the patch antenna by 15 dB at the zenith, 3 dB at
  # the horizon: ~2-5 dB for the short-delay reflections at grazing incidence, 15-25 dB for the
  # long-delay ones near normal incidence, which are then too weak to be acquired (the constant
  # 14 dB this replaces let both through alike). Facade roughness 0: TST's facades are largely glass
  # and tiles; 2 cm of relief took so much NLOS out that RTKLIB solved 88 % of the epochs.
  fresnel_reflection: true
  facade_permittivity: 5.31
  facade_conductivity_s_m: 0.047
  facade_roughness_m: 0.0
  lhcp_rejection_zenith_db: 15
  lhcp_rejection_horizon_db: 3
  # Knife-edge diffraction at the building edges: a satellite a few degrees behind a roof edge or
  # corner still arrives, 6-20 dB weaker, decimetres late, instead of only via a far reflection metres
  # late; the lit side loses up to 6 dB near an edge. This is what took the heavy tail of the SPP
  # errors away (2D max 64 -> 40 m median over seeds 1-8).
  diffraction: true
  max_path_loss_db: 40
  # Specular reflections off facades farther than ~100 m are rare in a real street (traffic, signs, trees
  # and rough, windowed facades break up the Fresnel zone), while the scene's ideal flat boxes reflect
  # at any range; kept at 100 m (default 300) from the first calibration.
  reflection_max_distance_m: 100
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
