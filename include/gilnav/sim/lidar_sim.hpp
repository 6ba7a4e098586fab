// Spinning multi-beam LiDAR simulation (issue 4): Velodyne VLP-16 and HDL-32E patterns ray cast against a
// Scene from a vehicle driving a TrajectoryGenerator route.
//
// Frames: LiDAR frame "l" = Velodyne convention, x forward, y left, z up (origin at the optical centre);
// body "b" = FRD of the trajectory; route frame enu0. Extrinsic: R_b_l (l -> b), p_b_l (LiDAR origin in b).
// Pose at time t: R_enu0_l = R_enu0_b(t) R_b_l, p_enu0_l = p_enu0(t) + R_enu0_b(t) p_b_l.
// Sweep: scan k covers t in [k T, (k+1) T), T = 1 / rotation_hz, t = seconds since the drive start.
// The head turns clockwise seen from above (like a Velodyne), starting pointing along +x_l: column j
// (j = 0 .. N-1, N = round(360 / azimuth_step_deg)) is fired at t_rel = j T / N with azimuth
// az = -j azimuth_step_deg, all lasers of a column at that same time (the real ~2 us stagger between
// lasers, 20 um at 10 m/s, is ignored). Beam in l: (cos el cos az, cos el sin az, sin el).
// Convention (raw, distorted scan, as a real driver outputs it): each point is expressed in the LiDAR
// frame AT ITS OWN FIRING TIME (the pose of its column), with time = t_rel since the scan start and
// ring = laser index in increasing elevation (0 = lowest). Deskewing is the estimator's job.
// Moving objects of the scene (Scene::moving_boxes: vehicles, pedestrians) are placed where they are at
// each column's firing time (Scene::cast_at), so they smear and move between scans like real ones.
// Range noise: Gaussian, sigma range_noise_m, along the beam; returns outside [min_range_m, max_range_m]
// (after noise) are dropped. Intensity = 255 * reflectivity(surface) * |cos(incidence)|.
// Determinism: the noise of scan k comes from std::mt19937_64 seeded with seed + k * 0x9E3779B97F4A7C15,
// with an explicit uniform mapping and Box-Muller (no std:: distributions), so it is identical everywhere.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "gilnav/core/time.hpp"
#include "gilnav/io/point_cloud.hpp"
#include "gilnav/sim/scene.hpp"
#include "gilnav/sim/trajectory_generator.hpp"

namespace gilnav {

struct LidarModel {
  std::string name;
  std::vector<double> elevation_deg;  // per laser, increasing
  double azimuth_step_deg = 0.2;
  double rotation_hz = 10.0;
  double min_range_m = 0.5, max_range_m = 100.0;
};
LidarModel vlp16_model();   // 16 lasers -15..+15 deg step 2, 0.2 deg at 10 Hz, 0.5-100 m
LidarModel hdl32e_model();  // 32 lasers -30.67..+10.67 deg step 4/3 (published table), 0.16 deg at 10 Hz, 1-100 m

struct LidarOptions {
  LidarModel model = vlp16_model();
  double range_noise_m = 0.02;  // 1 sigma
  Eigen::Matrix3d R_b_l = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();  // upright LiDAR on the FRD body
  Eigen::Vector3d p_b_l = Eigen::Vector3d(0.0, 0.0, -1.5);               // 1.5 m above the IMU
  std::uint64_t seed = 1;
  bool motion_distortion = true;  // false: every column uses the pose at the scan start
};
void validate(const LidarOptions& opt);  // throws Error naming the parameter

struct LidarPoint {
  Eigen::Vector3d p_l = Eigen::Vector3d::Zero();  // in the LiDAR frame at the firing time [m]
  double time_s = 0.0;                             // since the scan start
  double intensity = 0.0;                          // 0..255
  int ring = 0;
  int column = 0;
  int object_id = -1;  // truth label (Scene ids)
  SurfaceKind kind = SurfaceKind::Ground;
};

struct LidarScan {
  int index = 0;
  double t_start_s = 0.0;  // since the drive start
  GpsTime start_time;
  int rays = 0;  // beams fired
  std::vector<LidarPoint> points;
  std::vector<PointXYZIRT> to_pcd_points() const;
};

struct SensorPose {
  Eigen::Matrix3d R_enu0_l = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_enu0_l = Eigen::Vector3d::Zero();
};

// Keeps references to the scene and the trajectory: both must outlive the simulator.
class LidarSimulator {
 public:
  LidarSimulator(const Scene& scene, const TrajectoryGenerator& traj, const LidarOptions& opt);
  int scan_count() const;  // whole sweeps within the drive
  LidarScan scan(int index) const;
  SensorPose pose(double t) const;  // LiDAR pose at t [s since the drive start]
  int columns() const { return columns_; }
  const LidarOptions& options() const { return opt_; }

 private:
  const Scene& scene_;
  const TrajectoryGenerator& traj_;
  LidarOptions opt_;
  int columns_ = 0;
};

// Writes scans first .. first + count - 1 as dir/scan_NNNNNN.pcd (binary PCD) and dir/index.csv;
// returns the index entries. dir must exist.
std::vector<ScanIndexEntry> write_lidar_scans(const LidarSimulator& sim, const std::string& dir, int first, int count);

}  // namespace gilnav
