// LiDAR realism figures (see lidar_realism.hpp).
#include "gilnav/sim/lidar_realism.hpp"

#include <algorithm>
#include <cmath>

#include "gilnav/core/error.hpp"

namespace gilnav {
namespace {

double quantile_sorted(const std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (pos - static_cast<double>(i)) * (v[j] - v[i]);
}

}  // namespace

LidarScanFigures lidar_scan_figures(const std::vector<Eigen::Vector3d>& p_l, const LidarFigureOptions& opt) {
  if (!(opt.ground_radius_m > 0.0) || !(opt.ground_band_m > 0.0))
    throw Error("lidar_scan_figures: ground_radius_m and ground_band_m must be > 0");
  LidarScanFigures f;
  std::vector<double> ranges, z_near;
  ranges.reserve(p_l.size());
  const double r2 = opt.ground_radius_m * opt.ground_radius_m;
  for (const Eigen::Vector3d& p : p_l) {
    if (!p.allFinite()) continue;
    ranges.push_back(p.norm());
    if (p.x() * p.x() + p.y() * p.y() <= r2) z_near.push_back(p.z());
  }
  f.points = static_cast<int>(ranges.size());
  if (ranges.empty()) return f;
  std::sort(ranges.begin(), ranges.end());
  f.range_p50_m = quantile_sorted(ranges, 0.5);
  f.range_p90_m = quantile_sorted(ranges, 0.9);
  std::sort(z_near.begin(), z_near.end());
  size_t best = 0, j = 0;
  for (size_t i = 0; i < z_near.size(); ++i) {  // window [z_near[i], z_near[i] + band]
    j = std::max(j, i);
    while (j < z_near.size() && z_near[j] <= z_near[i] + opt.ground_band_m) ++j;
    if (j - i > best) {
      best = j - i;
      f.ground_band_z_m = z_near[i];
    }
  }
  f.ground_share = static_cast<double>(best) / static_cast<double>(f.points);
  return f;
}

LidarFigureSummary summarize(const std::vector<LidarScanFigures>& scans) {
  LidarFigureSummary s;
  s.scans = static_cast<int>(scans.size());
  if (scans.empty()) return s;
  s.ground_share_min = s.range_p90_min_m = 1e300;
  for (const auto& f : scans) {
    s.points_mean += f.points;
    s.ground_share_mean += f.ground_share;
    s.range_p50_mean_m += f.range_p50_m;
    s.range_p90_mean_m += f.range_p90_m;
    s.ground_share_min = std::min(s.ground_share_min, f.ground_share);
    s.ground_share_max = std::max(s.ground_share_max, f.ground_share);
    s.range_p90_min_m = std::min(s.range_p90_min_m, f.range_p90_m);
    s.range_p90_max_m = std::max(s.range_p90_max_m, f.range_p90_m);
  }
  const double n = static_cast<double>(scans.size());
  s.points_mean /= n;
  s.ground_share_mean /= n;
  s.range_p50_mean_m /= n;
  s.range_p90_mean_m /= n;
  return s;
}

}  // namespace gilnav
