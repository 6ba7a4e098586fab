// Simulator scenarios (issue 4): one YAML file (config/scenarios/NAME.yaml) holds every parameter of a
// simulated drive: where and when, the route, the city, the IMU grade, the LiDAR, the GNSS receiver and
// constellations. Scenario::load reads it through Config (unknown keys and impossible values are errors
// naming the key and file:line), derives the seeds of every random part from one master seed, and
// builds the route (explicit waypoints, or a walk on a street grid drawn from the seed that is long
// enough for the requested duration).
//
// Keys (units in the names; defaults in Scenario):
//   scenario.name, scenario.description, scenario.seed, scenario.duration_s, scenario.start_week,
//   scenario.start_tow_s, scenario.origin_lat_deg, scenario.origin_lon_deg, scenario.origin_h_m
//   route.waypoints_en_m ([e0, n0, e1, n1, ...]; empty: grid walk), route.block_length_m,
//   route.block_length_jitter_m, route.turn_probability, route.turn_radius_m, route.turn_transition_m,
//   route.cruise_speed_m_s, route.max_accel_m_s2, route.stop_probability, route.stop_min_s,
//   route.stop_max_s, route.lane_change_probability, route.hill_probability, route.hill_rise_max_m,
//   route.coordinated_turn_fraction, route.start_hold_s
//   scene.* (SceneOptions: density open_sky|suburban|dense, street_width_m, building_*, gap_*,
//   height_min_m/height_max_m/building_probability (negative: the density preset),
//   street_segment_length_m (route arc length [m] of one street piece with its own depth; 0 = off, the
//   default: lot heights independent), street_height_factor_min/max (dimensionless, default 1/1: the
//   piece's factor on its lots' heights, drawn once per piece uniform in [min, max]), pole_*, tree_probability,
//   kerb_offset_m, tunnel, tunnel_start_m, tunnel_length_m, tunnel_height_m, overpass, overpass_s_m, ...;
//   street life, seen by the LiDAR only (SceneOptions and add_street_life in scene.hpp; negative values:
//   the density preset): street_life (bool), sidewalk_width_m, lane_width_m, ego_clearance_m,
//   frontage_fill_probability, frontage_height_min_m/max_m, frontage_depth_m, parked_vehicles_per_100m,
//   moving_vehicles_per_100m, bus_fraction, vehicle_speed_min_m_s/max_m_s, pedestrians_per_100m,
//   furniture_per_100m, railing_fraction, signboards_per_100m, tree_canopy_radius_m,
//   lead_vehicle_probability, follower_vehicle_probability)
//   imu.* (ImuErrorOptions::load) and imu.rate_hz
//   lidar.enabled, lidar.model (vlp16|hdl32e), lidar.rotation_hz, lidar.range_noise_m,
//   lidar.min_range_m, lidar.max_range_m, lidar.p_b_l_m, lidar.rpy_b_l_deg, lidar.motion_distortion
//   gnss.* (GnssObsSimOptions: systems, interval_s, elevation_mask_deg, code/phase/doppler sigmas,
//   C/N0 profile, receiver clock, gps_l5), gnss.p_b_antenna_m (IMU -> antenna lever arm, body FRD),
//   physical effects (GnssObsSimOptions, default off): gnss.solid_tide, gnss.shapiro, gnss.phase_wind_up,
//   gnss.satellite_antenna_offsets (also writes gnss/satellites.atx),
//   gnss.scene_visibility, gnss.base (a static open-sky base station), gnss.base_offset_enu_m,
//   tracking (GnssObsSimOptions): gnss.cn0_fading_sigma_db, gnss.cn0_fading_tau_s, gnss.cn0_band2_offset_db, gnss.noise_from_cn0,
//   gnss.noise_cn0_ref_dbhz, gnss.code_track_min_cn0_dbhz, gnss.code_acquire_min_cn0_dbhz (dB-Hz: a
//   band not tracked at the previous epoch needs this much to be acquired; 0 = the tracking threshold),
//   gnss.phase_track_min_cn0_dbhz,
//   gnss.phase_lock_time_s, gnss.slip_probability_ref, gnss.slip_cn0_ref_dbhz, gnss.slip_db_per_decade,
//   gnss.slip_on_path_switch; visibility (GnssVisibilityOptions): gnss.nlos_cn0_loss_db,
//   gnss.reflection_max_distance_m, gnss.multipath, gnss.reflection_coefficient,
//   gnss.correlator_spacing_chips, gnss.diffuse_code_sigma_m, gnss.diffuse_phase_sigma_m, gnss.diffuse_tau_s
//   propagation physics (GnssVisibilityOptions, include/gilnav/sim/propagation.hpp; off by default):
//     gnss.fresnel_reflection (bool): every facade reflection loses
//       L = -10 log10(exp(-gR) (|Gamma_co|^2 + |Gamma_x|^2 10^(-X(el)/10))) dB below the direct signal per
//       band (Fresnel equations with circular polarisation, Rayleigh roughness gR, antenna LHCP rejection
//       X) instead of gnss.nlos_cn0_loss_db; its two-ray amplitude is 10^(-L/20) instead of
//       gnss.reflection_coefficient; the strongest reflection is received;
//     gnss.facade_permittivity (real relative permittivity, default 5.31 = concrete, ITU-R P.2040),
//     gnss.facade_conductivity_s_m (S/m, default 0.047 = concrete at L-band),
//     gnss.facade_roughness_m (RMS relief height sigma_h of the facades [m], default 0),
//     gnss.lhcp_rejection_zenith_db, gnss.lhcp_rejection_horizon_db (antenna cross-polar rejection [dB]
//       at the zenith and the horizon, linear in sin(el) between; defaults 15 and 3);
//     gnss.diffraction (bool): a satellite without a direct ray may arrive diffracted over an edge of
//       the building blocking it, ITU-R P.526 knife-edge loss J(nu) per band, excess path of the edge
//       path (centimetres to decimetres); the strongest path (reflected or diffracted) is tracked and the
//       next strongest is two-ray multipath on it; a direct ray passing within an edge's Fresnel zone
//       loses J(nu) of the lit side (up to 6 dB at the shadow boundary);
//     gnss.max_path_loss_db (dB below the direct signal, default 40): weaker paths are not considered
//   constellation.* (ConstellationOptions: gps_sats_per_plane, galileo, beidou, beidou_igso, beidou_geo,
//   nav_interval_s, clock_*, broadcast_radial_sigma_m, broadcast_along_sigma_m, broadcast_cross_sigma_m,
//   broadcast_clock_sigma_s), products.sp3_interval_s, products.clk_interval_s
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "gilnav/sim/constellation.hpp"
#include "gilnav/sim/gnss_obs_sim.hpp"
#include "gilnav/sim/gnss_visibility.hpp"
#include "gilnav/sim/imu_synth.hpp"
#include "gilnav/sim/lidar_sim.hpp"
#include "gilnav/sim/scene.hpp"
#include "gilnav/sim/trajectory_generator.hpp"

namespace gilnav {

class Config;

// Street-grid walk (used when no waypoints are given).
struct RouteOptions {
  std::vector<double> waypoints_en_m;  // explicit route: east/north pairs [m]
  double block_length_m = 120.0;       // intersection spacing
  double block_length_jitter_m = 0.0;  // +- uniform on each block
  double turn_probability = 0.5;       // at an intersection (left or right with equal chance)
  double stop_probability = 0.3;       // full stop before a turn (traffic light)
  double stop_min_s = 5.0, stop_max_s = 20.0;
  double lane_change_probability = 0.3;  // per straight leg
  double hill_probability = 0.3;         // per straight leg
  double hill_rise_max_m = 3.0;
};

struct Scenario {
  std::string name = "custom";
  std::string description;
  std::string source;          // file it was loaded from
  std::uint64_t seed = 1;      // master seed (the parts' seeds are derived from it)
  double duration_s = 180.0;   // simulated span from the drive start [s]

  RouteOptions route;
  TrajectoryOptions trajectory;  // waypoints filled in by load()
  SceneOptions scene;
  // Tunnel / overpass placement along the route arc length (scene.tunnel_s0_m/s1_m derived from these).
  ImuErrorOptions imu;
  double imu_rate_hz = 200.0;
  bool lidar_enabled = true;
  LidarOptions lidar;
  GnssObsSimOptions gnss;
  GnssVisibilityOptions visibility;
  bool scene_visibility = true;          // false: every satellite above the mask is line of sight
  Eigen::Vector3d p_b_antenna_m{0.0, 0.0, -1.0};  // IMU -> GNSS antenna, body FRD [m]
  bool base_station = true;
  Eigen::Vector3d base_offset_enu_m{300.0, 200.0, 30.0};  // from the route origin (a rooftop)
  ConstellationOptions constellation;
  double sp3_interval_s = 300.0;
  double clk_interval_s = 30.0;

  // Reads every key (rejecting unknown ones) and builds the route. seed_override >= 0 replaces
  // scenario.seed (the --seed of `gilnav sim`). Throws ConfigError naming the key.
  static Scenario load(Config& cfg, long long seed_override = -1);
};

// Seed of a part ("scene", "imu", ...) from the master seed (SplitMix64 of seed and a hash of the name).
std::uint64_t derive_seed(std::uint64_t master, const std::string& part);

// Grid-walk waypoints (east/north pairs) of at least min_length_m, deterministic for the seed.
std::vector<Eigen::Vector2d> grid_walk_waypoints(const RouteOptions& opt, double min_length_m, std::uint64_t seed);

}  // namespace gilnav
