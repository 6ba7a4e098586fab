// Simulator scenario: loading, seeds and the street-grid route (see scenario.hpp).
#include "gilnav/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/core/satellite.hpp"
#include "sim_random.hpp"

namespace gilnav {
namespace {

using sim_random::uniform;
using sim_random::uniform01;



[[noreturn]] void bad(const Config& cfg, const std::string& key, const std::string& what) {
  throw ConfigError(cfg.origin(), key, what);
}


void load_route(Config& cfg, Scenario& s) {
  RouteOptions& r = s.route;
  TrajectoryOptions& t = s.trajectory;
  cfg.get("route.waypoints_en_m", r.waypoints_en_m);
  if (r.waypoints_en_m.size() % 2 != 0 || r.waypoints_en_m.size() == 2)
    bad(cfg, "route.waypoints_en_m", "expected east/north pairs of at least two points (or empty for a grid walk)");
  cfg.get_positive("route.block_length_m", r.block_length_m);
  cfg.get("route.block_length_jitter_m", r.block_length_jitter_m, 0.0);
  if (r.block_length_jitter_m >= 0.5 * r.block_length_m)
    bad(cfg, "route.block_length_jitter_m", "must be < route.block_length_m / 2");
  cfg.get("route.turn_probability", r.turn_probability, 0.0, 1.0);
  cfg.get("route.stop_probability", r.stop_probability, 0.0, 1.0);
  cfg.get("route.stop_min_s", r.stop_min_s, 0.0);
  cfg.get("route.stop_max_s", r.stop_max_s, 0.0);
  if (r.stop_max_s < r.stop_min_s) bad(cfg, "route.stop_max_s", "must be >= route.stop_min_s");
  cfg.get("route.lane_change_probability", r.lane_change_probability, 0.0, 1.0);
  cfg.get("route.hill_probability", r.hill_probability, 0.0, 1.0);
  cfg.get("route.hill_rise_max_m", r.hill_rise_max_m, 0.0, 50.0);
  cfg.get_positive("route.turn_radius_m", t.turn_radius_m);
  cfg.get_positive("route.turn_transition_m", t.turn_transition_m);
  cfg.get_positive("route.cruise_speed_m_s", t.cruise_speed_m_s);
  cfg.get_positive("route.max_accel_m_s2", t.max_accel_m_s2);
  cfg.get("route.start_hold_s", t.start_hold_s, 0.0);
  cfg.get("route.coordinated_turn_fraction", t.coordinated_turn_fraction, 0.0, 1.0);
  if (r.waypoints_en_m.empty() && r.block_length_m < 2.0 * (t.turn_radius_m + t.turn_transition_m) + 10.0)
    bad(cfg, "route.block_length_m", "too short for the turns: must be >= 2 (turn_radius_m + turn_transition_m) + 10");
}

void load_scene(Config& cfg, Scenario& s) {
  SceneOptions& o = s.scene;
  std::string density = "suburban";
  cfg.get("scene.density", density, {"open_sky", "suburban", "dense"});
  o.density = density == "open_sky" ? CityDensity::OpenSky : density == "dense" ? CityDensity::DenseHighRise : CityDensity::Suburban;
  cfg.get_positive("scene.street_width_m", o.street_width_m);
  cfg.get_positive("scene.building_length_min_m", o.building_length_min_m);
  cfg.get_positive("scene.building_length_max_m", o.building_length_max_m);
  cfg.get_positive("scene.building_depth_min_m", o.building_depth_min_m);
  cfg.get_positive("scene.building_depth_max_m", o.building_depth_max_m);
  cfg.get("scene.gap_min_m", o.gap_min_m, 0.0);
  cfg.get("scene.gap_max_m", o.gap_max_m, 0.0);
  cfg.get("scene.height_min_m", o.height_min_m);
  cfg.get("scene.height_max_m", o.height_max_m);
  cfg.get("scene.building_probability", o.building_probability, std::nullopt, 1.0);
  cfg.get("scene.street_segment_length_m", o.street_segment_length_m, 0.0);
  cfg.get_positive("scene.street_height_factor_min", o.street_height_factor_min);
  cfg.get_positive("scene.street_height_factor_max", o.street_height_factor_max);
  cfg.get("scene.pole_spacing_m", o.pole_spacing_m, 0.0);
  cfg.get_positive("scene.pole_radius_m", o.pole_radius_m);
  cfg.get_positive("scene.pole_height_m", o.pole_height_m);
  cfg.get("scene.tree_probability", o.tree_probability, 0.0, 1.0);
  cfg.get("scene.kerb_offset_m", o.kerb_offset_m, 0.0);
  cfg.get("scene.ground_z_m", o.ground_z_m);
  cfg.get("scene.tunnel", o.tunnel);
  double tunnel_start_m = 0.0, tunnel_length_m = 0.0;
  cfg.get("scene.tunnel_start_m", tunnel_start_m, 0.0);
  cfg.get("scene.tunnel_length_m", tunnel_length_m, 0.0);
  if (o.tunnel && !(tunnel_length_m > 0.0)) bad(cfg, "scene.tunnel_length_m", "must be > 0 with scene.tunnel");
  o.tunnel_s0_m = tunnel_start_m;
  o.tunnel_s1_m = tunnel_start_m + tunnel_length_m;
  cfg.get_positive("scene.tunnel_height_m", o.tunnel_height_m);
  cfg.get("scene.overpass", o.overpass);
  cfg.get("scene.overpass_s_m", o.overpass_s_m, 0.0);
  cfg.get_positive("scene.overpass_width_m", o.overpass_width_m);
  cfg.get_positive("scene.overpass_clearance_m", o.overpass_clearance_m);
  cfg.get_positive("scene.grid_cell_m", o.grid_cell_m);
  // Street life (LiDAR only; negative = the density preset).
  cfg.get("scene.street_life", o.street_life);
  cfg.get("scene.sidewalk_width_m", o.sidewalk_width_m);
  cfg.get("scene.lane_width_m", o.lane_width_m, 2.5, 5.0);
  cfg.get("scene.ego_clearance_m", o.ego_clearance_m, 1.0);
  cfg.get("scene.frontage_fill_probability", o.frontage_fill_probability, std::nullopt, 1.0);
  cfg.get_positive("scene.frontage_height_min_m", o.frontage_height_min_m);
  cfg.get_positive("scene.frontage_height_max_m", o.frontage_height_max_m);
  cfg.get_positive("scene.frontage_depth_m", o.frontage_depth_m);
  cfg.get("scene.parked_vehicles_per_100m", o.parked_vehicles_per_100m);
  cfg.get("scene.moving_vehicles_per_100m", o.moving_vehicles_per_100m);
  cfg.get("scene.bus_fraction", o.bus_fraction, std::nullopt, 1.0);
  cfg.get("scene.vehicle_speed_min_m_s", o.vehicle_speed_min_m_s, 0.0);
  cfg.get("scene.vehicle_speed_max_m_s", o.vehicle_speed_max_m_s, 0.0, 40.0);
  cfg.get("scene.pedestrians_per_100m", o.pedestrians_per_100m);
  cfg.get("scene.furniture_per_100m", o.furniture_per_100m);
  cfg.get("scene.railing_fraction", o.railing_fraction, std::nullopt, 1.0);
  cfg.get("scene.signboards_per_100m", o.signboards_per_100m);
  cfg.get("scene.tree_canopy_radius_m", o.tree_canopy_radius_m, 0.0, 6.0);
  cfg.get("scene.lead_vehicle_probability", o.lead_vehicle_probability, std::nullopt, 1.0);
  cfg.get("scene.follower_vehicle_probability", o.follower_vehicle_probability, std::nullopt, 1.0);
  try {
    validate(o);
  } catch (const OptionError& e) {
    bad(cfg, "scene." + e.field(), e.what());
  }
}

void load_lidar(Config& cfg, Scenario& s) {
  cfg.get("lidar.enabled", s.lidar_enabled);
  std::string model = "vlp16";
  cfg.get("lidar.model", model, {"vlp16", "hdl32e"});
  LidarOptions& o = s.lidar;
  o.model = model == "hdl32e" ? hdl32e_model() : vlp16_model();
  cfg.get_positive("lidar.rotation_hz", o.model.rotation_hz);
  cfg.get_positive("lidar.azimuth_step_deg", o.model.azimuth_step_deg);
  cfg.get("lidar.range_noise_m", o.range_noise_m, 0.0);
  cfg.get("lidar.min_range_m", o.model.min_range_m, 0.0);
  cfg.get_positive("lidar.max_range_m", o.model.max_range_m);
  if (o.model.max_range_m <= o.model.min_range_m) bad(cfg, "lidar.max_range_m", "must be > lidar.min_range_m");
  cfg.get("lidar.p_b_l_m", o.p_b_l);
  // Mounting rotation on top of the upright mount (LiDAR x forward, z up on the FRD body).
  Eigen::Vector3d rpy_deg = Eigen::Vector3d::Zero();
  cfg.get("lidar.rpy_b_l_deg", rpy_deg);
  const Eigen::Vector3d rpy = rpy_deg * (M_PI / 180.0);
  o.R_b_l = R_n_b_from_euler(Euler{rpy.x(), rpy.y(), rpy.z()}) * Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  cfg.get("lidar.motion_distortion", o.motion_distortion);
  try {
    validate(o);
  } catch (const OptionError& e) {
    // LidarOptions fields: model.<x> and <x> are both the key lidar.<x>.
    const std::string f = e.field().rfind("model.", 0) == 0 ? e.field().substr(6) : e.field();
    bad(cfg, "lidar." + f, e.what());
  }
}

void load_gnss(Config& cfg, Scenario& s) {
  GnssObsSimOptions& g = s.gnss;
  std::vector<std::string> systems{"G", "E", "C"};
  cfg.get("gnss.systems", systems);
  g.systems.clear();
  for (const std::string& name : systems) {
    const std::optional<GnssSystem> parsed = name.size() == 1 ? system_from_letter(name[0]) : std::nullopt;
    const GnssSystem sys = parsed.value_or(GnssSystem::Unknown);
    if (!parsed || (sys != GnssSystem::GPS && sys != GnssSystem::Galileo && sys != GnssSystem::BeiDou))
      bad(cfg, "gnss.systems", "'" + name + "': the simulator has G, E and C");
    g.systems.push_back(sys);
  }
  if (g.systems.empty()) bad(cfg, "gnss.systems", "must name at least one system");
  cfg.get_positive("gnss.interval_s", g.interval_s);
  cfg.get("gnss.gps_l5", g.gps_l5);
  cfg.get("gnss.elevation_mask_deg", g.elevation_mask_deg, 0.0, 60.0);
  cfg.get_positive("gnss.code_sigma_m", g.code_sigma_m);
  cfg.get_positive("gnss.phase_sigma_m", g.phase_sigma_m);
  cfg.get("gnss.doppler_sigma_hz", g.doppler_sigma_hz, 0.0);
  cfg.get_positive("gnss.cn0_zenith_dbhz", g.cn0_zenith_dbhz);
  cfg.get_positive("gnss.cn0_horizon_dbhz", g.cn0_horizon_dbhz);
  cfg.get("gnss.rx_clock_offset_s", g.rx_clock_offset_s, -1e-3, 1e-3);
  cfg.get("gnss.rx_clock_drift_s_s", g.rx_clock_drift_s_s, -1e-6, 1e-6);
  cfg.get("gnss.rx_clock_random_walk_s_sqrt_s", g.rx_clock_random_walk_s_sqrt_s, 0.0);
  cfg.get("gnss.troposphere", g.troposphere);
  cfg.get("gnss.ionosphere", g.ionosphere);
  // Physical effects a PPP corrects for (off by default).
  cfg.get("gnss.solid_tide", g.solid_tide);
  cfg.get("gnss.shapiro", g.shapiro);
  cfg.get("gnss.phase_wind_up", g.phase_wind_up);
  cfg.get("gnss.satellite_antenna_offsets", g.satellite_antenna_offsets);
  cfg.get("gnss.rel_humidity", g.rel_humidity, 0.0, 1.0);
  cfg.get("gnss.scene_visibility", s.scene_visibility);
  cfg.get("gnss.p_b_antenna_m", s.p_b_antenna_m);
  cfg.get("gnss.base", s.base_station);
  cfg.get("gnss.base_offset_enu_m", s.base_offset_enu_m);
  // Receiver tracking (urban realism; all off by default).
  cfg.get("gnss.cn0_fading_sigma_db", g.cn0_fading_sigma_db, 0.0);
  cfg.get_positive("gnss.cn0_fading_tau_s", g.cn0_fading_tau_s);
  cfg.get("gnss.cn0_band2_offset_db", g.cn0_band2_offset_db, -30.0, 30.0);
  cfg.get("gnss.noise_from_cn0", g.noise_from_cn0);
  cfg.get_positive("gnss.noise_cn0_ref_dbhz", g.noise_cn0_ref_dbhz);
  cfg.get("gnss.code_track_min_cn0_dbhz", g.code_track_min_cn0_dbhz, 0.0);
  cfg.get("gnss.code_acquire_min_cn0_dbhz", g.code_acquire_min_cn0_dbhz, 0.0);
  cfg.get("gnss.phase_track_min_cn0_dbhz", g.phase_track_min_cn0_dbhz, 0.0);
  cfg.get("gnss.phase_lock_time_s", g.phase_lock_time_s, 0.0);
  cfg.get("gnss.slip_probability_ref", g.slip_probability_ref, 0.0, 1.0);
  cfg.get_positive("gnss.slip_cn0_ref_dbhz", g.slip_cn0_ref_dbhz);
  cfg.get_positive("gnss.slip_db_per_decade", g.slip_db_per_decade);
  cfg.get("gnss.slip_on_path_switch", g.slip_on_path_switch);
  try {
    validate(g);
  } catch (const OptionError& e) {  // the fields are named as their gnss.* keys
    bad(cfg, "gnss." + e.field(), e.what());
  }
  // Scene visibility: NLOS and multipath.
  GnssVisibilityOptions& v = s.visibility;
  cfg.get("gnss.nlos_cn0_loss_db", v.nlos_cn0_loss_db, 0.0);
  cfg.get_positive("gnss.reflection_max_distance_m", v.reflection_max_distance_m);
  cfg.get("gnss.multipath", v.multipath);
  cfg.get("gnss.reflection_coefficient", v.reflection_coefficient, 0.0, 0.99);
  cfg.get("gnss.correlator_spacing_chips", v.correlator_spacing_chips, 0.01, 1.0);
  cfg.get("gnss.diffuse_code_sigma_m", v.diffuse_code_sigma_m, 0.0);
  cfg.get("gnss.diffuse_phase_sigma_m", v.diffuse_phase_sigma_m, 0.0);
  cfg.get_positive("gnss.diffuse_tau_s", v.diffuse_tau_s);
  // Propagation physics (issue 8): Fresnel reflection loss, knife-edge diffraction.
  cfg.get("gnss.fresnel_reflection", v.fresnel_reflection);
  cfg.get("gnss.facade_permittivity", v.facade.permittivity, 1.0, 100.0);
  cfg.get("gnss.facade_conductivity_s_m", v.facade.conductivity_s_m, 0.0);
  cfg.get("gnss.facade_roughness_m", v.facade.roughness_m, 0.0, 1.0);
  cfg.get("gnss.lhcp_rejection_zenith_db", v.lhcp_rejection_zenith_db, 0.0, 60.0);
  cfg.get("gnss.lhcp_rejection_horizon_db", v.lhcp_rejection_horizon_db, 0.0, 60.0);
  cfg.get("gnss.diffraction", v.diffraction);
  cfg.get_positive("gnss.max_path_loss_db", v.max_path_loss_db);
  v.gps_l5 = g.gps_l5;
  try {
    validate(v);
  } catch (const OptionError& e) {  // the fields are named as their gnss.* keys
    bad(cfg, "gnss." + e.field(), e.what());
  }
}

void load_constellation(Config& cfg, Scenario& s) {
  ConstellationOptions& c = s.constellation;
  cfg.get("constellation.gps_sats_per_plane", c.gps_sats_per_plane, 4, 8);
  cfg.get("constellation.beidou_igso", c.beidou_igso);
  cfg.get("constellation.beidou_geo", c.beidou_geo);
  cfg.get_positive("constellation.nav_interval_s", c.nav_interval_s);
  cfg.get("constellation.broadcast_radial_sigma_m", c.broadcast_radial_sigma_m, 0.0, 100.0);
  cfg.get("constellation.broadcast_along_sigma_m", c.broadcast_along_sigma_m, 0.0, 100.0);
  cfg.get("constellation.broadcast_cross_sigma_m", c.broadcast_cross_sigma_m, 0.0, 100.0);
  cfg.get("constellation.broadcast_clock_sigma_s", c.broadcast_clock_sigma_s, 0.0, 1e-6);
  cfg.get_positive("constellation.clock_step_s", c.clock_step_s);
  cfg.get("constellation.clock_random_walk_s_sqrt_s", c.clock_random_walk_s_sqrt_s, 0.0);
  cfg.get_positive("products.sp3_interval_s", s.sp3_interval_s);
  cfg.get_positive("products.clk_interval_s", s.clk_interval_s);
  const auto has = [&](GnssSystem sys) { return std::find(s.gnss.systems.begin(), s.gnss.systems.end(), sys) != s.gnss.systems.end(); };
  c.gps = has(GnssSystem::GPS);
  c.galileo = has(GnssSystem::Galileo);
  c.beidou = has(GnssSystem::BeiDou);
}

// Stops before some turns, lane changes and hills on some straights, drawn from the seed; the turn
// positions come from a generator of the bare route.
void decorate_route(Scenario& s, std::uint64_t seed) {
  TrajectoryOptions& t = s.trajectory;
  t.stops.clear();
  t.lane_changes.clear();
  t.hills.clear();
  const TrajectoryGenerator bare(t);
  const std::vector<std::pair<double, double>> straights = bare.straight_sections_s();  // a turn follows each but the last
  std::mt19937_64 rng(seed);
  double lane = 0.0;
  for (size_t k = 0; k < straights.size(); ++k) {
    const auto [a, b] = straights[k];
    const double len = b - a;
    if (k + 1 < straights.size() && len > 40.0 && uniform01(rng) < s.route.stop_probability)
      t.stops.push_back({b - 8.0, uniform(rng, s.route.stop_min_s, s.route.stop_max_s)});
    if (len > 140.0 && uniform01(rng) < s.route.lane_change_probability) {
      const double off = lane == 0.0 ? 3.5 : -3.5;
      lane += off;
      t.lane_changes.push_back({a + 0.35 * len, 40.0, off});
    }
    if (len > 120.0 && s.route.hill_rise_max_m > 0.0 && uniform01(rng) < s.route.hill_probability)
      t.hills.push_back({a + 10.0, len - 30.0, uniform(rng, -s.route.hill_rise_max_m, s.route.hill_rise_max_m)});
  }
}

}  // namespace

std::uint64_t derive_seed(std::uint64_t master, const std::string& part) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a of the part name
  for (unsigned char ch : part) h = (h ^ ch) * 1099511628211ULL;
  return sim_random::mix64(master ^ sim_random::mix64(h));
}

std::vector<Eigen::Vector2d> grid_walk_waypoints(const RouteOptions& opt, double min_length_m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Eigen::Vector2d> w{Eigen::Vector2d::Zero()};
  Eigen::Vector2d dir(1.0, 0.0);  // start eastwards
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  double length = 0.0;
  int straight_blocks = 0;
  while (length < min_length_m) {
    const double block = opt.block_length_m + uniform(rng, -opt.block_length_jitter_m, opt.block_length_jitter_m);
    p += block * dir;
    length += block;
    ++straight_blocks;
    // Turn at this intersection? Never twice the same way in a row (that would drive round one block).
    if (length < min_length_m && (uniform01(rng) < opt.turn_probability || straight_blocks >= 4)) {
      w.push_back(p);
      const bool left = uniform01(rng) < 0.5;
      dir = left ? Eigen::Vector2d(-dir.y(), dir.x()) : Eigen::Vector2d(dir.y(), -dir.x());
      straight_blocks = 0;
    }
  }
  w.push_back(p);
  return w;
}

Scenario Scenario::load(Config& cfg, long long seed_override) {
  Scenario s;
  s.source = cfg.origin();
  cfg.get("scenario.name", s.name);
  cfg.get("scenario.description", s.description);
  int seed = 1;
  cfg.get("scenario.seed", seed, 0);
  s.seed = seed_override >= 0 ? static_cast<std::uint64_t>(seed_override) : static_cast<std::uint64_t>(seed);
  cfg.get_positive("scenario.duration_s", s.duration_s);
  if (s.duration_s > 6.0 * 3600.0) bad(cfg, "scenario.duration_s", "must be <= 21600 (6 h)");
  TrajectoryOptions& t = s.trajectory;
  cfg.get("scenario.start_week", t.start_week, 1000, 5000);
  cfg.get("scenario.start_tow_s", t.start_tow_s, 0.0, 604799.0);
  cfg.get("scenario.origin_lat_deg", t.origin_lat_deg, -85.0, 85.0);
  cfg.get("scenario.origin_lon_deg", t.origin_lon_deg, -180.0, 360.0);
  cfg.get("scenario.origin_h_m", t.origin_h_m, -500.0, 9000.0);

  load_route(cfg, s);
  load_scene(cfg, s);
  s.imu.load(cfg);
  cfg.get_positive("imu.rate_hz", s.imu_rate_hz);
  if (s.imu_rate_hz > 2000.0) bad(cfg, "imu.rate_hz", "must be <= 2000");
  load_lidar(cfg, s);
  load_gnss(cfg, s);
  load_constellation(cfg, s);
  cfg.require_all_used();

  // Seeds of the parts (an explicit imu.seed in the file is kept).
  s.scene.seed = derive_seed(s.seed, "scene");
  if (!cfg.has("imu.seed")) s.imu.seed = static_cast<int>(derive_seed(s.seed, "imu") & 0x7fffffff);
  s.lidar.seed = derive_seed(s.seed, "lidar");
  s.gnss.seed = derive_seed(s.seed, "gnss");
  s.constellation.seed = derive_seed(s.seed, "constellation");

  // Route.
  if (!s.route.waypoints_en_m.empty()) {
    for (size_t i = 0; i + 1 < s.route.waypoints_en_m.size(); i += 2)
      t.waypoints_en_m.emplace_back(s.route.waypoints_en_m[i], s.route.waypoints_en_m[i + 1]);
  }
  const double speed = t.cruise_speed_m_s;
  double min_length = speed * s.duration_s + 200.0;
  for (int attempt = 0;; ++attempt) {
    if (s.route.waypoints_en_m.empty())
      t.waypoints_en_m = grid_walk_waypoints(s.route, min_length, derive_seed(s.seed, "route") + static_cast<std::uint64_t>(attempt));
    try {
      decorate_route(s, derive_seed(s.seed, "route_events"));
      const TrajectoryGenerator gen(t);
      if (gen.duration_s() >= s.duration_s) break;
      if (!s.route.waypoints_en_m.empty())
        bad(cfg, "scenario.duration_s",
            "longer than the drive along route.waypoints_en_m (" + std::to_string(gen.duration_s()) + " s)");
    } catch (const ConfigError&) {
      throw;
    } catch (const Error& e) {
      bad(cfg, s.route.waypoints_en_m.empty() ? "route" : "route.waypoints_en_m", e.what());
    }
    if (attempt >= 6) bad(cfg, "scenario.duration_s", "could not build a route long enough");
    min_length *= 1.5;
  }
  // The start time: the constellation and the observations begin with the drive.
  s.constellation.start = GpsTime::from_week_tow(t.start_week, t.start_tow_s);
  s.constellation.duration_s = s.duration_s;
  s.gnss.start = s.constellation.start;
  s.gnss.duration_s = s.duration_s;
  if (s.scene.tunnel && s.scene.tunnel_s1_m > TrajectoryGenerator(t).route_length_m())
    bad(cfg, "scene.tunnel_start_m", "the tunnel ends beyond the route");
  return s;
}

}  // namespace gilnav
