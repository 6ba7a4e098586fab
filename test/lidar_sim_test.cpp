#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "gilnav/core/error.hpp"
#include "gilnav/io/point_cloud.hpp"
#include "gilnav/sim/lidar_sim.hpp"
#include "test_util.hpp"

using namespace gilnav;

namespace {

struct World {
  TrajectoryGenerator traj{demo_trajectory_options()};
  Scene scene;
  explicit World(CityDensity density = CityDensity::DenseHighRise) {
    SceneOptions o;
    o.density = density;
    o.seed = 11;
    scene = generate_scene(demo_trajectory_options().waypoints_en_m, o, traj.road_centre_line());  // on its hill
  }
  // First scan starting at full cruise speed (10 m/s) on the first straight.
  int cruising_scan() const {
    for (int k = 0;; ++k)
      if (traj.sample(k * 0.1).speed_m_s > 9.99) return k;
  }
};

const World& world() {
  static const World w;
  return w;
}

Eigen::Vector3d to_enu0(const SensorPose& p, const Eigen::Vector3d& p_l) { return p.R_enu0_l * p_l + p.p_enu0_l; }

}  // namespace

TEST(LidarSim, SensorModels) {
  const LidarModel v = vlp16_model(), h = hdl32e_model();
  ASSERT_EQ(v.elevation_deg.size(), 16u);
  EXPECT_DOUBLE_EQ(v.elevation_deg.front(), -15.0);
  EXPECT_DOUBLE_EQ(v.elevation_deg.back(), 15.0);
  EXPECT_DOUBLE_EQ(v.azimuth_step_deg, 0.2);
  ASSERT_EQ(h.elevation_deg.size(), 32u);
  EXPECT_DOUBLE_EQ(h.elevation_deg.front(), -30.67);
  EXPECT_DOUBLE_EQ(h.elevation_deg[23], 0.0);
  EXPECT_DOUBLE_EQ(h.elevation_deg.back(), 10.67);
  LidarOptions o;
  LidarSimulator sim(world().scene, world().traj, o);
  EXPECT_EQ(sim.columns(), 1800);
  EXPECT_EQ(sim.scan_count(), static_cast<int>(std::floor(world().traj.duration_s() * 10.0 + 1e-9)));
}

TEST(LidarSim, NoiseFreePointsLieOnSurfacesWithPerPointPoses) {
  const World& w = world();
  LidarOptions o;
  o.range_noise_m = 0.0;
  LidarSimulator sim(w.scene, w.traj, o);
  const int k = w.cruising_scan();
  const auto t0 = std::chrono::steady_clock::now();
  const LidarScan s = sim.scan(k);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("scan_ms", std::to_string(ms));
  RecordProperty("points", std::to_string(s.points.size()));
  EXPECT_EQ(s.rays, 1800 * 16);
  // A VLP-16 in a street canyon: only the upward beams over low roofs/gaps miss.
  EXPECT_GE(s.points.size(), 20000u);
  EXPECT_LE(s.points.size(), 28800u);
  EXPECT_NEAR(s.start_time - w.traj.sample(0.0).time, k * 0.1, 1e-9);
  double worst = 0.0, distorted = 0.0;
  const SensorPose start = sim.pose(s.t_start_s);
  for (const auto& p : s.points) {
    ASSERT_GE(p.time_s, 0.0);
    ASSERT_LT(p.time_s, 0.1);
    ASSERT_GE(p.ring, 0);
    ASSERT_LT(p.ring, 16);
    EXPECT_NEAR(p.time_s, p.column * 0.1 / 1800, 1e-12);
    const double r = p.p_l.norm();
    ASSERT_GE(r, 0.5);
    ASSERT_LE(r, 100.0);
    worst = std::max(worst, w.scene.distance_to_surface(to_enu0(sim.pose(s.t_start_s + p.time_s), p.p_l)));
    distorted = std::max(distorted, w.scene.distance_to_surface(to_enu0(start, p.p_l)));
  }
  EXPECT_LT(worst, 1e-6);
  // Motion distortion is real: re-projected with the start pose, late points are ~1 m (10 m/s * 0.1 s) off.
  EXPECT_GT(distorted, 0.5);
  // Without distortion, the start pose is right for every point.
  o.motion_distortion = false;
  const LidarScan still = LidarSimulator(w.scene, w.traj, o).scan(k);
  double worst_still = 0.0;
  for (const auto& p : still.points) worst_still = std::max(worst_still, w.scene.distance_to_surface(to_enu0(start, p.p_l)));
  EXPECT_LT(worst_still, 1e-6);
}

// The demo city with a -3 m and a +3 m hill on the first leg (the ground follows the road).
struct HillyWorld {
  TrajectoryGenerator traj{options()};
  Scene scene;
  static TrajectoryOptions options() {
    TrajectoryOptions t = demo_trajectory_options();
    t.stops.clear();
    t.hills = {{20.0, 50.0, -3.0}, {80.0, 50.0, 3.0}};
    return t;
  }
  explicit HillyWorld(CityDensity density) {
    SceneOptions o;
    o.density = density;
    o.seed = 11;
    scene = generate_scene(traj.options().waypoints_en_m, o, traj.road_centre_line());
  }
  // First scan whose start is at arc length >= s.
  int scan_at(double s) const {
    for (int k = 0;; ++k)
      if (traj.sample(k * 0.1).s_m >= s) return k;
  }
};

TEST(LidarSim, NoiseFreePointsLieOnTheTerrainOnHills) {
  const HillyWorld w(CityDensity::Suburban);
  ASSERT_NE(w.scene.terrain(), nullptr);
  LidarOptions o;
  o.range_noise_m = 0.0;
  LidarSimulator sim(w.scene, w.traj, o);
  // Down the steepest part of the -3 m ramp, at its foot, and up the steepest part of the +3 m ramp.
  for (const double s_m : {45.0, 70.0, 105.0}) {
    const LidarScan s = sim.scan(w.scan_at(s_m));
    ASSERT_GT(s.points.size(), 10000u) << s_m;
    double worst = 0.0;
    size_t ground = 0;
    for (const auto& p : s.points) {
      const Eigen::Vector3d q = to_enu0(sim.pose(s.t_start_s + p.time_s), p.p_l);
      worst = std::max(worst, w.scene.distance_to_surface(q));
      ground += std::abs(q.z() - w.scene.ground_height_m(q.x(), q.y())) < 1e-6;
    }
    EXPECT_LT(worst, 1e-6) << s_m;
    EXPECT_GT(ground, s.points.size() / 4) << s_m;
  }
  // With noise: within 4 sigma of the surfaces.
  o.range_noise_m = 0.03;
  const LidarScan s = LidarSimulator(w.scene, w.traj, o).scan(w.scan_at(45.0));
  size_t within = 0;
  for (const auto& p : s.points)
    within += w.scene.distance_to_surface(to_enu0(sim.pose(s.t_start_s + p.time_s), p.p_l)) <= 4.0 * o.range_noise_m;
  EXPECT_GT(static_cast<double>(within) / s.points.size(), 0.999);
}

TEST(LidarSim, PointsPerScanOnADownhillLikeOnTheFlat) {
  // Open country: the ground gives most points. Before the terrain, the vehicle drove below the flat
  // ground on a downhill and saw ~2 % of them.
  const HillyWorld w(CityDensity::OpenSky);
  LidarSimulator sim(w.scene, w.traj, LidarOptions());
  const double flat = static_cast<double>(sim.scan(w.scan_at(10.0)).points.size());
  const double down = static_cast<double>(sim.scan(w.scan_at(45.0)).points.size());
  const double up = static_cast<double>(sim.scan(w.scan_at(105.0)).points.size());
  RecordProperty("points_flat_down_up", std::to_string(flat) + " " + std::to_string(down) + " " + std::to_string(up));
  EXPECT_GT(flat, 8000.0);
  EXPECT_NEAR(down / flat, 1.0, 0.3);
  EXPECT_NEAR(up / flat, 1.0, 0.3);
  // The IMU stays -ground_z_m above the ground all along the drive.
  double worst = 0.0;
  for (double t = 0.0; t <= w.traj.duration_s(); t += 0.05) {
    const Eigen::Vector3d p = w.traj.sample(t).p_enu0;
    worst = std::max(worst, std::abs(p.z() - w.scene.ground_height_m(p.x(), p.y()) - 0.5));
  }
  RecordProperty("imu_height_error_m", std::to_string(worst));
  EXPECT_LT(worst, 1e-2);  // bilinear 2 m cells on a 3 m / 50 m ramp: ~4 mm
}

TEST(LidarSim, RangeNoiseWithinFourSigmaAndDeterministic) {
  const World& w = world();
  LidarOptions o;
  o.range_noise_m = 0.03;
  o.model = hdl32e_model();
  LidarSimulator sim(w.scene, w.traj, o);
  const int k = w.cruising_scan() + 3;
  const LidarScan s = sim.scan(k);
  ASSERT_GT(s.points.size(), 30000u);
  size_t within = 0;
  double sum2 = 0.0, worst = 0.0;
  for (const auto& p : s.points) {
    const double d = w.scene.distance_to_surface(to_enu0(sim.pose(s.t_start_s + p.time_s), p.p_l));
    within += d <= 4.0 * o.range_noise_m;
    worst = std::max(worst, d);
    sum2 += d * d;
  }
  EXPECT_GT(static_cast<double>(within) / s.points.size(), 0.999);
  EXPECT_LT(worst, 6.0 * o.range_noise_m);
  EXPECT_LT(std::sqrt(sum2 / s.points.size()), o.range_noise_m * 1.05);  // <= sigma (oblique surfaces are closer)
  EXPECT_GT(std::sqrt(sum2 / s.points.size()), o.range_noise_m * 0.3);
  // Same seed: identical; another seed: different noise.
  const LidarScan again = sim.scan(k);
  ASSERT_EQ(again.points.size(), s.points.size());
  for (size_t i = 0; i < s.points.size(); ++i) ASSERT_EQ(again.points[i].p_l, s.points[i].p_l);
  o.seed = 2;
  const LidarScan other = LidarSimulator(w.scene, w.traj, o).scan(k);
  ASSERT_FALSE(other.points.empty());
  EXPECT_NE(other.points[0].p_l, s.points[0].p_l);
}

TEST(LidarSim, WritesPcdScansAndIndex) {
  const World& w = world();
  const auto dir = test::temp_dir("lidar_scans");
  LidarSimulator sim(w.scene, w.traj, LidarOptions());
  const int k = w.cruising_scan();
  const auto entries = write_lidar_scans(sim, dir.string(), k, 2);
  ASSERT_EQ(entries.size(), 2u);
  const auto idx = read_scan_index_csv((dir / "index.csv").string());
  ASSERT_EQ(idx.size(), 2u);
  EXPECT_EQ(idx[0].file, "scan_" + std::string(6 - std::to_string(k).size(), '0') + std::to_string(k) + ".pcd");
  EXPECT_NEAR(idx[1].tow_s - idx[0].tow_s, 0.1, 1e-6);
  EXPECT_NEAR(idx[0].tow_s, demo_trajectory_options().start_tow_s + k * 0.1, 1e-6);
  const auto pts = read_pcd((dir / idx[1].file).string());
  const LidarScan s = sim.scan(k + 1);
  ASSERT_EQ(pts.size(), s.points.size());
  const auto ref = s.to_pcd_points();
  for (size_t i = 0; i < pts.size(); ++i) {
    ASSERT_EQ(pts[i].x, ref[i].x);
    ASSERT_EQ(pts[i].ring, ref[i].ring);
    ASSERT_EQ(pts[i].time, ref[i].time);
  }
  std::filesystem::remove_all(dir);
}

TEST(LidarSim, BadParametersNamed) {
  const World& w = world();
  auto msg = [&](const LidarOptions& o) {
    try {
      LidarSimulator sim(w.scene, w.traj, o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  LidarOptions o;
  o.range_noise_m = -0.1;
  EXPECT_NE(msg(o).find("range_noise_m"), std::string::npos);
  o = LidarOptions();
  o.model.max_range_m = 0.1;
  EXPECT_NE(msg(o).find("model.max_range_m"), std::string::npos);
  o = LidarOptions();
  o.model.azimuth_step_deg = 0.0;
  EXPECT_NE(msg(o).find("azimuth_step_deg"), std::string::npos);
  o = LidarOptions();
  o.R_b_l = 2.0 * Eigen::Matrix3d::Identity();
  EXPECT_NE(msg(o).find("R_b_l"), std::string::npos);
  LidarSimulator sim(w.scene, w.traj, LidarOptions());
  EXPECT_THROW(sim.scan(-1), Error);
}
