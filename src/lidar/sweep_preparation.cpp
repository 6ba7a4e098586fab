// Ring / time completion and de-skew of a raw sweep (see sweep_preparation.hpp).
#include "gilnav/lidar/sweep_preparation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "gilnav/core/error.hpp"
#include "gilnav/core/rotation.hpp"

namespace gilnav {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Non-finite points (not from the readers, which drop them) count as elevation 0.
double elevation(const PointXYZIRT& p) {
  const double e = std::atan2(double(p.z), std::hypot(double(p.x), double(p.y)));
  return std::isfinite(e) ? e : 0.0;
}

// Rings from an elevation histogram: 0.05 deg bins, a laser is a run of bins holding at least
// max(3, 0.1 * mean occupied-bin count) points, runs closer than 2 bins merge. Each point goes to the
// nearest run (by bin). Returns the number of runs.
int rings_from_histogram(std::vector<PointXYZIRT>& pts) {
  const double bin = 0.05 * kDeg;
  double lo = 1e9, hi = -1e9;
  for (const auto& p : pts) {
    const double e = elevation(p);
    lo = std::min(lo, e);
    hi = std::max(hi, e);
  }
  const int nb = std::min(static_cast<int>((hi - lo) / bin) + 1, 1 << 16);
  std::vector<int> hist(static_cast<std::size_t>(nb), 0);
  for (const auto& p : pts) ++hist[std::clamp(static_cast<int>((elevation(p) - lo) / bin), 0, nb - 1)];
  long long occupied = 0, total = 0;
  for (int h : hist)
    if (h > 0) {
      ++occupied;
      total += h;
    }
  const double thr = std::max(3.0, 0.1 * double(total) / double(std::max<long long>(1, occupied)));
  std::vector<int> run_of(static_cast<std::size_t>(nb), -1);
  int runs = 0, last_end = -100;
  for (int b = 0; b < nb; ++b) {
    if (hist[b] < thr) continue;
    if (b - last_end > 2) ++runs;
    for (int k = std::max(0, last_end + 1); k <= b && b - last_end <= 2; ++k) run_of[k] = runs - 1;
    run_of[b] = runs - 1;
    last_end = b;
  }
  if (runs == 0) {
    for (auto& p : pts) p.ring = 0;
    return 1;
  }
  // Nearest run for the bins in between.
  std::vector<int> nearest(run_of);
  int prev = -1;
  for (int b = 0; b < nb; ++b) {
    if (run_of[b] >= 0) prev = b;
    nearest[b] = prev;
  }
  int next = -1;
  for (int b = nb - 1; b >= 0; --b) {
    if (run_of[b] >= 0) next = b;
    const int pb = nearest[b];
    int choose = pb;
    if (pb < 0 || (next >= 0 && next - b < b - pb)) choose = next;
    nearest[b] = run_of[choose];
  }
  for (auto& p : pts) p.ring = static_cast<std::uint16_t>(nearest[std::clamp(static_cast<int>((elevation(p) - lo) / bin), 0, nb - 1)]);
  return runs;
}

// Rings from the file order, when the points come one laser after the other (KITTI .bin): following
// the azimuth in the turning direction (the sign of the net azimuth change), a new scan line starts
// where a full turn (less 1 mrad) has been swept since the line began, or where the azimuth jumps back by more
// than 45 deg. Lines are ranked by mean elevation (0 = lowest). Returns 0 when the order does not look
// like scan lines (fewer than 4 or more than 512 lines, or fewer than 50 points a line on average).
int rings_from_scan_lines(std::vector<PointXYZIRT>& pts) {
  const std::size_t n = pts.size();
  if (n < 200) return 0;
  std::vector<double> az(n);
  for (std::size_t i = 0; i < n; ++i) az[i] = std::atan2(double(pts[i].y), double(pts[i].x));
  double net = 0.0;
  for (std::size_t i = 1; i < n; ++i) net += std::remainder(az[i] - az[i - 1], 2 * kPi);
  const double dir = net >= 0 ? 1.0 : -1.0;
  std::vector<std::size_t> starts{0};
  double swept = 0.0;
  for (std::size_t i = 1; i < n; ++i) {
    const double step = dir * std::remainder(az[i] - az[i - 1], 2 * kPi);
    swept += step;
    if (swept >= 2 * kPi - 1e-3 || step < -45.0 * kDeg) {
      starts.push_back(i);
      swept = 0.0;
    }
  }
  const std::size_t lines = starts.size();
  if (lines < 4 || lines > 512 || n / lines < 50) return 0;
  starts.push_back(n);
  std::vector<std::pair<double, std::size_t>> mean_el(lines);
  for (std::size_t l = 0; l < lines; ++l) {
    double sum = 0.0;
    for (std::size_t i = starts[l]; i < starts[l + 1]; ++i) sum += elevation(pts[i]);
    mean_el[l] = {sum / double(starts[l + 1] - starts[l]), l};
  }
  std::sort(mean_el.begin(), mean_el.end());
  std::vector<std::uint16_t> rank(lines);
  for (std::size_t r = 0; r < lines; ++r) rank[mean_el[r].second] = static_cast<std::uint16_t>(r);
  for (std::size_t l = 0; l < lines; ++l)
    for (std::size_t i = starts[l]; i < starts[l + 1]; ++i) pts[i].ring = rank[l];
  return static_cast<int>(lines);
}

}  // namespace

int complete_ring_and_time(LidarSweep& sweep, const LidarGeometry& g) {
  auto& pts = sweep.points;
  if (g.rings < 0) throw Error("complete_ring_and_time: negative ring count");
  if (!(g.rotation_hz > 0)) throw Error("complete_ring_and_time: rotation_hz must be positive");
  int rings = g.rings;
  if (!sweep.has_ring && !pts.empty()) {
    if (rings == 0) {
      rings = rings_from_scan_lines(pts);
      if (rings == 0) rings = rings_from_histogram(pts);
    } else {
      double lo = g.min_elevation_deg * kDeg, hi = g.max_elevation_deg * kDeg;
      if (!(hi > lo)) {  // not given: the data's extremes
        lo = 1e9;
        hi = -1e9;
        for (const auto& p : pts) {
          lo = std::min(lo, elevation(p));
          hi = std::max(hi, elevation(p));
        }
      }
      const double step = rings > 1 ? (hi - lo) / (rings - 1) : 1.0;
      for (auto& p : pts) {
        const long r = rings > 1 && step > 0 ? std::lround((elevation(p) - lo) / step) : 0;
        p.ring = static_cast<std::uint16_t>(std::clamp<long>(r, 0, rings - 1));
      }
    }
    sweep.has_ring = true;
  } else if (rings == 0) {
    for (const auto& p : pts) rings = std::max(rings, p.ring + 1);
  }
  if (!sweep.has_time && !pts.empty()) {
    const double period = 1.0 / g.rotation_hz;
    const double az0 = std::atan2(double(pts[0].y), double(pts[0].x));
    for (auto& p : pts) {
      const double az = std::atan2(double(p.y), double(p.x));
      if (!std::isfinite(az)) {
        p.time = 0.0f;
        continue;
      }
      double swept = g.clockwise ? az0 - az : az - az0;
      swept = std::fmod(swept, 2 * kPi);
      if (swept < 0) swept += 2 * kPi;
      p.time = static_cast<float>(swept / (2 * kPi) * period);
    }
    sweep.has_time = true;
  }
  if (!pts.empty()) {
    float tmax = 0.0f;
    for (const auto& p : pts) tmax = std::max(tmax, p.time);
    if (tmax > 0) sweep.duration_s = tmax;
  }
  return std::max(rings, pts.empty() ? g.rings : 1);
}

void deskew(std::vector<PointXYZIRT>& points, const SweepMotion& m) {
  const std::size_t n = m.t_s.size();
  if (n == 0) return;
  if (m.R_ref_l.size() != n || m.p_ref_l.size() != n) throw Error("deskew: SweepMotion vectors differ in length");
  for (std::size_t k = 1; k < n; ++k)
    if (!(m.t_s[k] > m.t_s[k - 1])) throw Error("deskew: SweepMotion times must increase");
  // Per-segment work, kept between sweeps (no allocation per sweep once running).
  thread_local std::vector<Eigen::Quaterniond> q;
  thread_local std::vector<char> small;
  thread_local std::vector<Eigen::Vector3d> w;  // log(R_k' R_k+1) per segment
  q.resize(n);
  for (std::size_t k = 0; k < n; ++k) q[k] = Eigen::Quaterniond(m.R_ref_l[k]).normalized();
  small.assign(n, 0);
  w.assign(n, Eigen::Vector3d::Zero());
  for (std::size_t k = 0; k + 1 < n; ++k) {
    small[k] = q[k].angularDistance(q[k + 1]) < 0.05;  // [rad]
    if (small[k]) w[k] = so3_log(m.R_ref_l[k].transpose() * m.R_ref_l[k + 1]);
  }
  std::size_t seg = 0;
  for (auto& pt : points) {
    const double t = std::isfinite(pt.time) ? double(pt.time) : m.t_s.front();
    const Eigen::Vector3d v(pt.x, pt.y, pt.z);
    Eigen::Vector3d x;
    if (n == 1 || t <= m.t_s.front()) {
      x = m.R_ref_l.front() * v + m.p_ref_l.front();
    } else if (t >= m.t_s.back()) {
      x = m.R_ref_l.back() * v + m.p_ref_l.back();
    } else {
      if (!(m.t_s[seg] <= t && t < m.t_s[seg + 1]))
        seg = static_cast<std::size_t>(std::upper_bound(m.t_s.begin(), m.t_s.end(), t) - m.t_s.begin()) - 1;
      const double a = (t - m.t_s[seg]) / (m.t_s[seg + 1] - m.t_s[seg]);
      const Eigen::Vector3d p = (1 - a) * m.p_ref_l[seg] + a * m.p_ref_l[seg + 1];
      if (small[seg]) {
        // Between IMU samples the attitude changes by well under a degree: R_k exp(a [w]x) to second
        // order in the angle (third-order error: 2e-8 rad at 0.3 deg), applied to the point as
        // v + a w x v + (a w) x (a w x v) / 2, without a sin / acos or a matrix product per point.
        const Eigen::Vector3d aw = a * w[seg];
        const Eigen::Vector3d c1 = aw.cross(v);
        x = m.R_ref_l[seg] * (v + c1 + 0.5 * aw.cross(c1)) + p;
      } else {  // larger steps take the slerp
        x = q[seg].slerp(a, q[seg + 1]).toRotationMatrix() * v + p;
      }
    }
    pt.x = static_cast<float>(x.x());
    pt.y = static_cast<float>(x.y());
    pt.z = static_cast<float>(x.z());
  }
}

}  // namespace gilnav
