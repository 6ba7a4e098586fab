// LiDAR realism figures of one scan (issue 10), the same code for simulated and real clouds:
//   ground share: the densest height band within ground_radius_m horizontally of the sensor, i.e. the
//     largest number of points (x^2 + y^2 <= ground_radius_m^2) whose z lies in one window
//     [z0, z0 + ground_band_m] (z0 slid over every point's z), divided by ALL the points of the scan;
//   range percentiles: p50 / p90 of the 3D ranges |p_l| of all points (linear interpolation);
//   points: the returns in the scan.
// Points are in the sensor frame (z up; an upright mount): a simulated raw scan (lidar_sim.hpp) or a real
// one (PCD). Non-finite points are ignored.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace gilnav {

struct LidarFigureOptions {
  double ground_radius_m = 15.0;  // horizontal distance from the sensor
  double ground_band_m = 0.3;     // width of the height band
};

struct LidarScanFigures {
  int points = 0;
  double ground_share = 0.0;    // [0, 1]
  double ground_band_z_m = 0.0;  // bottom of the densest band (sensor frame)
  double range_p50_m = 0.0, range_p90_m = 0.0;
};

// Throws Error when ground_radius_m or ground_band_m is not > 0.
LidarScanFigures lidar_scan_figures(const std::vector<Eigen::Vector3d>& p_l, const LidarFigureOptions& opt = {});

// Means over scans of each figure (a scan set: simulated scans sampled along a drive).
struct LidarFigureSummary {
  int scans = 0;
  double points_mean = 0.0, ground_share_mean = 0.0, range_p50_mean_m = 0.0, range_p90_mean_m = 0.0;
  double ground_share_min = 0.0, ground_share_max = 0.0, range_p90_min_m = 0.0, range_p90_max_m = 0.0;
};
LidarFigureSummary summarize(const std::vector<LidarScanFigures>& scans);

}  // namespace gilnav
