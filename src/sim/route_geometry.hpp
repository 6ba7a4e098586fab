// Route geometry shared by the city and street-life generators, private to src/sim: the route as a
// polyline with arc length, point/segment/rectangle distances, and a bucketed route index.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <utility>
#include <vector>

namespace gilnav::route_geometry {

struct Polyline {
  std::vector<Eigen::Vector2d> p;
  std::vector<double> s;  // cumulative arc length
  double length() const { return s.back(); }
  // Point and unit tangent at arc length x (clamped to the route).
  void at(double x, Eigen::Vector2d& c, Eigen::Vector2d& t) const {
    x = std::clamp(x, 0.0, length());
    size_t i = std::upper_bound(s.begin(), s.end(), x) - s.begin();
    i = std::min(std::max<size_t>(i, 1), p.size() - 1);
    t = (p[i] - p[i - 1]).normalized();
    c = p[i - 1] + (x - s[i - 1]) * t;
  }
};

inline double point_segment_distance(const Eigen::Vector2d& q, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double u = std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + u * ab - q).norm();
}

// Distance between a segment and an axis-aligned rectangle (0 when they touch or overlap).
inline double segment_rect_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& lo,
                             const Eigen::Vector2d& hi) {
  // Overlap test: clip the segment against the rectangle (Liang-Barsky).
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = b - a;
  bool hit = true;
  for (int k = 0; k < 2 && hit; ++k) {
    if (d[k] == 0.0) {
      hit = a[k] >= lo[k] && a[k] <= hi[k];
      continue;
    }
    double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    hit = t0 <= t1;
  }
  if (hit) return 0.0;
  auto rect_dist = [&](const Eigen::Vector2d& q) { return (lo - q).cwiseMax(q - hi).cwiseMax(0.0).norm(); };
  double best = std::min(rect_dist(a), rect_dist(b));
  const Eigen::Vector2d corners[4] = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
  for (const auto& c : corners) best = std::min(best, point_segment_distance(c, a, b));
  return best;
}

// The route's segments bucketed in square cells, so that "is this object within `limit` of the
// route" looks at the nearby segments only (a scan of every segment per object made the scene of a
// 2 h drive take a minute). Distances below the limit are exact, and equal to those of a full scan;
// beyond it the result is only known to be >= limit.
class RouteIndex {
 public:
  RouteIndex(const Polyline& r, double limit) : r_(r), limit_(limit), cell_(std::max(4.0 * limit, 20.0)) {
    for (size_t i = 1; i < r.p.size(); ++i) {
      const Eigen::Vector2d lo = r.p[i - 1].cwiseMin(r.p[i]), hi = r.p[i - 1].cwiseMax(r.p[i]);
      for (long x = key(lo.x()); x <= key(hi.x()); ++x)
        for (long y = key(lo.y()); y <= key(hi.y()); ++y) cells_[{x, y}].push_back(i);
    }
  }
  double rect_distance(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const {
    double best = std::numeric_limits<double>::infinity();
    visit(lo, hi, [&](size_t i) { best = std::min(best, segment_rect_distance(r_.p[i - 1], r_.p[i], lo, hi)); });
    return best;
  }
  double point_distance(const Eigen::Vector2d& q) const {
    double best = std::numeric_limits<double>::infinity();
    visit(q, q, [&](size_t i) { best = std::min(best, point_segment_distance(q, r_.p[i - 1], r_.p[i])); });
    return best;
  }

 private:
  long key(double v) const { return static_cast<long>(std::floor(v / cell_)); }
  template <typename F>
  void visit(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, F&& f) const {
    for (long x = key(lo.x() - limit_); x <= key(hi.x() + limit_); ++x)
      for (long y = key(lo.y() - limit_); y <= key(hi.y() + limit_); ++y) {
        const auto it = cells_.find({x, y});
        if (it == cells_.end()) continue;
        for (size_t i : it->second) f(i);
      }
  }
  const Polyline& r_;
  double limit_, cell_;
  std::map<std::pair<long, long>, std::vector<size_t>> cells_;
};

// Axis-aligned bound of an oriented rectangle: centre c, unit tangent t, half length a (along t), half width b.
inline void oriented_aabb(const Eigen::Vector2d& c, const Eigen::Vector2d& t, double a, double b, Eigen::Vector2d& lo,
                   Eigen::Vector2d& hi) {
  const Eigen::Vector2d n(-t.y(), t.x());
  const Eigen::Vector2d h(a * std::abs(t.x()) + b * std::abs(n.x()), a * std::abs(t.y()) + b * std::abs(n.y()));
  lo = c - h;
  hi = c + h;
}

}  // namespace gilnav::route_geometry
