// Spinning LiDAR simulation (see lidar_sim.hpp).
#include "gilnav/sim/lidar_sim.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <random>

#include "gilnav/core/error.hpp"
#include "sim_random.hpp"

namespace gilnav {
namespace {

using sim_random::gaussian;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;


double reflectivity(SurfaceKind k) {
  switch (k) {
    case SurfaceKind::Ground: return 0.25;
    case SurfaceKind::Building: return 0.6;
    case SurfaceKind::Overpass: return 0.4;
    case SurfaceKind::Tunnel: return 0.5;
    case SurfaceKind::Pole: return 0.9;
    case SurfaceKind::Tree: return 0.3;
    case SurfaceKind::Vehicle: return 0.5;
    case SurfaceKind::Pedestrian: return 0.35;
    case SurfaceKind::Furniture: return 0.7;
    case SurfaceKind::Frontage: return 0.6;
    case SurfaceKind::Canopy: return 0.3;
  }
  return 0.5;
}

}  // namespace

LidarModel vlp16_model() {
  LidarModel m;
  m.name = "VLP-16";
  for (int i = 0; i < 16; ++i) m.elevation_deg.push_back(-15.0 + 2.0 * i);
  m.azimuth_step_deg = 0.2;
  m.rotation_hz = 10.0;
  m.min_range_m = 0.5;
  m.max_range_m = 100.0;
  return m;
}

LidarModel hdl32e_model() {
  LidarModel m;
  m.name = "HDL-32E";
  for (int i = 0; i < 32; ++i) m.elevation_deg.push_back(std::round((-92.0 + 4.0 * i) / 3.0 * 100.0) / 100.0);
  m.azimuth_step_deg = 0.16;
  m.rotation_hz = 10.0;
  m.min_range_m = 1.0;
  m.max_range_m = 100.0;
  return m;
}

void validate(const LidarOptions& o) {
  auto req = [](bool ok, const std::string& name, const std::string& rule) {
    if (!ok) throw OptionError(name, "LidarOptions." + name + " " + rule);
  };
  req(!o.model.elevation_deg.empty(), "model.elevation_deg", "must list at least one laser");
  for (size_t i = 0; i < o.model.elevation_deg.size(); ++i) {
    req(std::abs(o.model.elevation_deg[i]) < 90.0, "model.elevation_deg", "must be within (-90, 90) deg");
    req(i == 0 || o.model.elevation_deg[i] > o.model.elevation_deg[i - 1], "model.elevation_deg", "must increase");
  }
  req(o.model.azimuth_step_deg > 0.0 && o.model.azimuth_step_deg <= 90.0, "model.azimuth_step_deg", "must be in (0, 90]");
  req(o.model.rotation_hz > 0.0, "model.rotation_hz", "must be > 0");
  req(o.model.min_range_m >= 0.0, "model.min_range_m", "must be >= 0");
  req(o.model.max_range_m > o.model.min_range_m, "model.max_range_m", "must be > model.min_range_m");
  req(o.range_noise_m >= 0.0 && std::isfinite(o.range_noise_m), "range_noise_m", "must be >= 0");
  req((o.R_b_l.transpose() * o.R_b_l - Eigen::Matrix3d::Identity()).norm() < 1e-9 && o.R_b_l.determinant() > 0.0,
      "R_b_l", "must be a rotation matrix");
  req(o.p_b_l.allFinite(), "p_b_l", "must be finite");
}

std::vector<PointXYZIRT> LidarScan::to_pcd_points() const {
  std::vector<PointXYZIRT> out;
  out.reserve(points.size());
  for (const auto& p : points) {
    PointXYZIRT q;
    q.x = static_cast<float>(p.p_l.x());
    q.y = static_cast<float>(p.p_l.y());
    q.z = static_cast<float>(p.p_l.z());
    q.intensity = static_cast<float>(p.intensity);
    q.ring = static_cast<std::uint16_t>(p.ring);
    q.time = static_cast<float>(p.time_s);
    out.push_back(q);
  }
  return out;
}

LidarSimulator::LidarSimulator(const Scene& scene, const TrajectoryGenerator& traj, const LidarOptions& opt)
    : scene_(scene), traj_(traj), opt_(opt) {
  validate(opt_);
  columns_ = static_cast<int>(std::lround(360.0 / opt_.model.azimuth_step_deg));
}

int LidarSimulator::scan_count() const {
  return static_cast<int>(std::floor(traj_.duration_s() * opt_.model.rotation_hz + 1e-9));
}

SensorPose LidarSimulator::pose(double t) const {
  const Truth tr = traj_.sample(t);
  SensorPose p;
  p.R_enu0_l = tr.R_enu0_b * opt_.R_b_l;
  p.p_enu0_l = tr.p_enu0 + tr.R_enu0_b * opt_.p_b_l;
  return p;
}

LidarScan LidarSimulator::scan(int index) const {
  if (index < 0) throw Error("LidarSimulator::scan: negative scan index");
  const double period = 1.0 / opt_.model.rotation_hz;
  LidarScan s;
  s.index = index;
  s.t_start_s = index * period;
  s.start_time = traj_.sample(s.t_start_s).time;
  std::mt19937_64 rng(opt_.seed + static_cast<std::uint64_t>(index) * 0x9E3779B97F4A7C15ULL);
  const auto& el = opt_.model.elevation_deg;
  const int lasers = static_cast<int>(el.size());
  std::vector<double> ce(lasers), se(lasers);
  for (int i = 0; i < lasers; ++i) {
    ce[i] = std::cos(el[i] * kDeg);
    se[i] = std::sin(el[i] * kDeg);
  }
  s.points.reserve(static_cast<size_t>(columns_) * lasers);
  const SensorPose start = pose(s.t_start_s);
  // Moving objects that may come within range during the sweep (placed at each column's firing time).
  const double reach = opt_.model.max_range_m + 5.0 * opt_.range_noise_m;
  const double travel = (pose(s.t_start_s + period).p_enu0_l - start.p_enu0_l).head<2>().norm();
  const std::vector<int> movers =
      scene_.moving_near(start.p_enu0_l.head<2>(), reach + travel, s.t_start_s, s.t_start_s + period);
  double max_tan_el = 0.0;
  for (int i = 0; i < lasers; ++i) max_tan_el = std::max(max_tan_el, std::abs(se[i] / ce[i]));
  std::vector<Scene::PlacedBox> placed, column;
  for (int j = 0; j < columns_; ++j) {
    const double t_rel = j * period / columns_;
    const SensorPose ps = opt_.motion_distortion ? pose(s.t_start_s + t_rel) : start;
    const double az = -j * opt_.model.azimuth_step_deg * kDeg;
    const double ca = std::cos(az), sa = std::sin(az);
    // The movers at this column's firing time, and of those the ones the column can hit: every beam's
    // horizontal direction lies within tol (rad) of the column's heading h (the sensor's tilt turns the
    // beams of other elevations sideways), so a footprint grown by tol x its distance must meet the 2D
    // ray along h.
    column.clear();
    if (!movers.empty()) {
      placed = scene_.place_moving(movers, s.t_start_s + t_rel);
      const Eigen::Vector3d h3 = ps.R_enu0_l * Eigen::Vector3d(ca, sa, 0.0);
      const Eigen::Vector2d o = ps.p_enu0_l.head<2>();
      const double hn = h3.head<2>().norm();
      const double tilt = ps.R_enu0_l.col(2).head<2>().norm();  // sin of the sensor's tilt
      const double tol = (hn > 0.5 ? max_tan_el * tilt / hn : 10.0) + 1e-3;
      const Eigen::Vector2d h = hn > 0.0 ? Eigen::Vector2d(h3.head<2>() / hn) : Eigen::Vector2d::UnitX();
      for (const Scene::PlacedBox& pb : placed) {
        const Eigen::Vector2d lo = pb.box.lo.head<2>(), hi = pb.box.hi.head<2>();
        const double g = tol * ((0.5 * (lo + hi) - o).norm() + 0.5 * (hi - lo).norm()) + 0.01;
        double t0 = 0.0, t1 = reach;
        for (int k = 0; k < 2 && t0 <= t1; ++k) {
          const double a = lo[k] - g - o[k], b = hi[k] + g - o[k];
          if (std::abs(h[k]) < 1e-12) {
            if (a > 0.0 || b < 0.0) t0 = t1 + 1.0;
            continue;
          }
          const double ta = a / h[k], tb = b / h[k];
          t0 = std::max(t0, std::min(ta, tb));
          t1 = std::min(t1, std::max(ta, tb));
        }
        if (t0 <= t1) column.push_back(pb);
      }
    }
    for (int i = 0; i < lasers; ++i) {
      const Eigen::Vector3d d_l(ce[i] * ca, ce[i] * sa, se[i]);
      const Eigen::Vector3d d = ps.R_enu0_l * d_l;
      ++s.rays;
      const double noise = opt_.range_noise_m * gaussian(rng);  // drawn for every beam: stable streams
      const auto hit = scene_.cast_with(ps.p_enu0_l, d, reach, column);
      if (!hit) continue;
      const double r = hit->range_m + noise;
      if (r < opt_.model.min_range_m || r > opt_.model.max_range_m) continue;
      LidarPoint p;
      p.p_l = r * d_l;
      p.time_s = t_rel;
      p.intensity = 255.0 * reflectivity(hit->kind) * std::abs(hit->normal.dot(d));
      p.ring = i;
      p.column = j;
      p.object_id = hit->object_id;
      p.kind = hit->kind;
      s.points.push_back(p);
    }
  }
  return s;
}

std::vector<ScanIndexEntry> write_lidar_scans(const LidarSimulator& sim, const std::string& dir, int first, int count) {
  std::vector<ScanIndexEntry> entries;
  for (int k = first; k < first + count; ++k) {
    const LidarScan s = sim.scan(k);
    char name[32];
    std::snprintf(name, sizeof name, "scan_%06d.pcd", k);
    write_pcd_binary(dir + "/" + name, s.to_pcd_points());
    entries.push_back({k, s.start_time.week(), s.start_time.tow(), name});
  }
  write_scan_index_csv(dir + "/index.csv", entries);
  return entries;
}

}  // namespace gilnav
