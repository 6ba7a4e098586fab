# open_sky: a drive through open country (low sparse buildings): every satellite above the mask on
# the direct path. The reference scenario for the outside-reader checks (RTKLIB SPP and PPP).
# Every key is documented in include/gilnav/sim/scenario.hpp; units are in the key names.
scenario:
  name: open_sky
  description: open country, no blockage
  seed: 1
  duration_s: 180
  start_week: 2200
  start_tow_s: 349200
  origin_lat_deg: 30.53
  origin_lon_deg: 114.36
  origin_h_m: 25.0
route:
  block_length_m: 250
  turn_probability: 0.3
  cruise_speed_m_s: 12.0
  stop_probability: 0.1
scene:
  density: open_sky
  street_width_m: 40
  pole_spacing_m: 40
  tree_probability: 0.1
imu:
  grade: mems
  rate_hz: 200
lidar:
  enabled: true
  model: vlp16
gnss:
  # physical effects a PPP corrects for, in the observations (gnss/satellites.atx holds the antennas)
  solid_tide: true
  shapiro: true
  phase_wind_up: true
  satellite_antenna_offsets: true
  systems: [G, E, C]
  interval_s: 1
  elevation_mask_deg: 10
  p_b_antenna_m: [0.0, 0.0, -1.2]
  code_sigma_m: 0.3
  phase_sigma_m: 0.003
constellation:
  # broadcast orbit/clock errors of the GPS/Galileo size (per nav record; SP3 and CLK stay exact)
  broadcast_radial_sigma_m: 0.3
  broadcast_along_sigma_m: 1.0
  broadcast_cross_sigma_m: 0.6
  broadcast_clock_sigma_s: 1.5e-9
