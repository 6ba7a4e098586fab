// Writes a simulated dataset folder (see dataset.hpp).
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/strings.hpp"
#include "gilnav/io/antex_writer.hpp"
#include "gilnav/io/imu_file.hpp"
#include "gilnav/io/point_cloud.hpp"
#include "gilnav/io/product_writers.hpp"
#include "gilnav/io/rinex_nav_writer.hpp"
#include "gilnav/io/rinex_obs_writer.hpp"
#include "gilnav/io/text_file.hpp"
#include "gilnav/io/trajectory.hpp"
#include "gilnav/sim/dataset.hpp"
#include "manifest_yaml.hpp"

namespace gilnav {
namespace {

namespace fs = std::filesystem;

class Stopwatch {
 public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - t_).count();
    t_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point t_ = std::chrono::steady_clock::now();
};

// Files of an earlier run into the same folder that this run would not overwrite (LiDAR scans of a
// longer run, a base station or ANTEX no longer simulated) go, so the folder is exactly this dataset.
void remove_stale_outputs(const fs::path& root) {
  std::error_code ec;
  for (const char* f : {"gnss/base.obs", "gnss/satellites.atx", "lidar/index.csv"}) fs::remove(root / f, ec);
  if (!fs::is_directory(root / "lidar")) return;
  for (const auto& e : fs::directory_iterator(root / "lidar", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("scan_", 0) == 0 && e.path().extension() == ".pcd") fs::remove(e.path(), ec);
  }
  if (fs::is_empty(root / "lidar", ec)) fs::remove(root / "lidar", ec);
}

void make_dir(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throw Error("cannot create directory " + p.string() + ": " + ec.message());
}

// The RINEX creation date: the scenario start in UTC (a fixed date keeps the files reproducible).
std::string creation_date(const GpsTime& start) {
  const CalendarTime c = utc_from_gpst(start);
  return strprintf("%04d%02d%02d %02d%02d%02d UTC", c.year, c.month, c.day, c.hour, c.minute,
                   static_cast<int>(std::floor(c.second)));
}

void write_obs(const std::string& path, const RinexObsHeader& h, const std::vector<SimEpoch>& epochs) {
  RinexObsWriter w(path, h);
  for (const SimEpoch& e : epochs) w.write(e.obs);
  w.close();
}

}  // namespace

Scene lidar_scene(const Scenario& sc, const TrajectoryGenerator& traj, const Scene& city) {
  Scene s = city;
  if (!sc.scene.street_life) return s;
  std::vector<Eigen::Vector2d> path;
  std::vector<double> times;
  const double T = traj.duration_s();
  for (int k = 0;; ++k) {
    const double t = std::min(0.1 * k, T);
    times.push_back(t);
    path.push_back(traj.sample(t).p_enu0.head<2>());
    if (t >= T) break;
  }
  add_street_life(s, sc.trajectory.waypoints_en_m, sc.scene, path);
  add_ego_lane_traffic(s, sc.scene, times, path);
  return s;
}

DatasetResult write_sim_dataset(const Scenario& sc, const std::string& scenario_yaml, const std::string& out_dir,
                                const ProgressFn& progress) {
  const auto say = [&](const std::string& m) {
    if (progress) progress(m);
  };
  DatasetResult res;
  res.dir = out_dir;
  const fs::path root(out_dir);
  remove_stale_outputs(root);
  make_dir(root / "gnss");
  if (sc.lidar_enabled) make_dir(root / "lidar");
  Stopwatch sw;

  // Trajectory and scene.
  const TrajectoryGenerator traj(sc.trajectory);
  // The ground follows the road's hills (a flat plane on a route without them).
  const Scene scene = generate_scene(sc.trajectory.waypoints_en_m, sc.scene, traj.road_centre_line());
  res.seconds["scene"] = sw.lap();
  say(strprintf("scene: %zu buildings/decks, %zu poles/trees", scene.boxes().size(), scene.cylinders().size()));

  // Truth and IMU at the IMU rate.
  const double duration = sc.duration_s;
  write_trajectory_csv((root / "truth.csv").string(), traj.truth_table(sc.imu_rate_hz, 0.0, duration));
  ImuSynthesizer imu(sc.imu, sc.imu_rate_hz);
  const std::vector<ImuMeasurement> meas = imu.generate(traj, 0.0, duration);
  write_imu_file((root / "imu.csv").string(), imu_records(meas));
  res.imu_samples = static_cast<int>(meas.size());
  res.imu_gyro_bias_rad_s = imu.gyro_bias();
  res.imu_accel_bias_m_s2 = imu.accel_bias();
  res.seconds["truth_imu"] = sw.lap();
  say(strprintf("truth.csv and imu.csv: %d samples at %.0f Hz", res.imu_samples, sc.imu_rate_hz));

  // Constellation and products.
  const SimConstellation cons(sc.constellation);
  const GpsTime t0 = sc.gnss.start;
  const std::string date = creation_date(t0);
  write_rinex_nav((root / "gnss/nav.rnx").string(), cons.nav_data(), date);
  write_sp3((root / "gnss/orbit.sp3").string(), cons.sp3(sc.sp3_interval_s));
  write_rinex_clock((root / "gnss/clock.clk").string(), cons.clock_data(sc.clk_interval_s), date);
  // The observations see the satellite antenna phase centres: the orbits are the centre of mass, the
  // offsets go into an ANTEX (as real SP3 + igs20.atx).
  if (sc.gnss.satellite_antenna_offsets)
    write_antex((root / "gnss/satellites.atx").string(), cons.satellite_antennas(),
                {"Simulated satellite antennas (gilnav sim): PCO/PCV the observations contain"});
  res.seconds["products"] = sw.lap();

  // Rover: the antenna follows the IMU with the lever arm; visibility from the scene.
  const TrajectoryFn antenna = [&](const GpsTime& t) {
    const Truth tr = traj.sample(t - t0);
    return Eigen::Vector3d(tr.p_ecef + tr.R_e_b * sc.p_b_antenna_m);
  };
  // Antenna dipoles (wind-up): boresight up, x forward, y left of the vehicle body.
  const AntennaAttitudeFn antenna_axes = [&](const GpsTime& t) { return antenna_axes_from_body(traj.sample(t - t0).R_e_b); };
  SceneGnssVisibility vis(scene, traj.origin_ecef(), traj.R_ecef_enu0(), sc.visibility);
  const std::vector<SimEpoch> rover =
      simulate_gnss_obs(cons, sc.gnss, antenna, sc.scene_visibility ? vis.fn() : VisibilityFn{}, antenna_axes);
  RinexObsHeader h = sim_rinex_obs_header(sc.gnss, antenna(t0), "ROVER");
  h.date = date;
  h.antenna_delta_hen_m = Eigen::Vector3d::Zero();
  write_obs((root / "gnss/rover.obs").string(), h, rover);
  res.gnss_epochs = static_cast<int>(rover.size());
  res.realism = gnss_realism(rover, sc.gnss.systems);
  res.seconds["gnss_rover"] = sw.lap();
  say(strprintf("gnss/rover.obs: %d epochs, %.1f satellites above the mask, %.1f LOS, %.1f NLOS", res.gnss_epochs,
                res.realism.sats_by_system["all"].above_mask, res.realism.sats_by_system["all"].los,
                res.realism.sats_by_system["all"].nlos));

  Eigen::Vector3d p_base = Eigen::Vector3d::Zero();
  if (sc.base_station) {
    p_base = traj.origin_ecef() + traj.R_ecef_enu0() * sc.base_offset_enu_m;
    GnssObsSimOptions bo = sc.gnss;
    bo.seed = derive_seed(sc.seed, "gnss_base");
    bo.rx_clock_offset_s = -3.1e-7;
    bo.rx_clock_drift_s_s = -2e-10;
    const std::vector<SimEpoch> base = simulate_gnss_obs(cons, bo, [&](const GpsTime&) { return p_base; });
    RinexObsHeader hb = sim_rinex_obs_header(bo, p_base, "BASE");
    hb.date = date;
    write_obs((root / "gnss/base.obs").string(), hb, base);
    res.base_epochs = static_cast<int>(base.size());
    res.seconds["gnss_base"] = sw.lap();
  }

  // LiDAR sweeps within the span, one PCD each.
  std::vector<ScanIndexEntry> index;
  if (sc.lidar_enabled) {
    const Scene seen = lidar_scene(sc, traj, scene);
    say(strprintf("lidar scene: + %zu boxes, %zu cylinders, %zu moving (street life)",
                  seen.boxes().size() - scene.boxes().size(), seen.cylinders().size() - scene.cylinders().size(),
                  seen.moving_boxes().size()));
    const LidarSimulator lidar(seen, traj, sc.lidar);
    const int n = std::min(lidar.scan_count(),
                           static_cast<int>(std::floor(duration * sc.lidar.model.rotation_hz + 1e-9)));
    double sum = 0.0, mn = 1e300, mx = 0.0;
    for (int k = 0; k < n; ++k) {
      const LidarScan scan = lidar.scan(k);
      const std::string name = strprintf("scan_%06d.pcd", k);
      write_pcd_binary((root / "lidar" / name).string(), scan.to_pcd_points());
      index.push_back({k, scan.start_time.week(), scan.start_time.tow(), name});
      const double np = static_cast<double>(scan.points.size());
      sum += np;
      mn = std::min(mn, np);
      mx = std::max(mx, np);
      if (k > 0 && k % 300 == 0) say(strprintf("lidar: %d / %d scans", k, n));
    }
    write_scan_index_csv((root / "lidar/index.csv").string(), index);
    res.lidar_scans = n;
    res.realism.lidar_scans = n;
    if (n > 0) {
      res.realism.lidar_points_per_scan_mean = sum / n;
      res.realism.lidar_points_per_scan_min = mn;
      res.realism.lidar_points_per_scan_max = mx;
    }
    res.seconds["lidar"] = sw.lap();
    say(strprintf("lidar/: %d scans, %.0f points per scan", n, res.realism.lidar_points_per_scan_mean));
  }

  write_text_file((root / "manifest.yaml").string(),
                  manifest_yaml(sc, scenario_yaml, res, traj.origin_ecef(), sc.base_station ? &p_base : nullptr));
  return res;
}

}  // namespace gilnav
