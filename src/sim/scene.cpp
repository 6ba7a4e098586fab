// Scene ray casting: slab test (boxes), quadratic (vertical cylinders), plane or terrain (ground), uniform
// 2D grid.
#include "gilnav/sim/scene.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "gilnav/core/error.hpp"

namespace gilnav {
namespace {

constexpr double kTMin = 1e-9;  // hits closer than this to the origin are ignored
constexpr double kInf = std::numeric_limits<double>::infinity();

bool hit_box(const SceneBox& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, double& t,
             Eigen::Vector3d& n) {
  double t_near = -kInf, t_far = kInf;
  int axis = -1;
  double sign = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) {
      if (o[k] < b.lo[k] || o[k] > b.hi[k]) return false;
      continue;
    }
    const double inv = 1.0 / d[k];
    double ta = (b.lo[k] - o[k]) * inv, tb = (b.hi[k] - o[k]) * inv;
    if (ta > tb) std::swap(ta, tb);
    if (ta > t_near) {
      t_near = ta;
      axis = k;
      sign = d[k] > 0.0 ? -1.0 : 1.0;
    }
    t_far = std::min(t_far, tb);
  }
  if (axis < 0 || t_near > t_far || t_near <= kTMin || t_near > t_max) return false;
  t = t_near;
  n = Eigen::Vector3d::Zero();
  n[axis] = sign;
  return true;
}

bool hit_cylinder(const SceneCylinder& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max,
                  double& t, Eigen::Vector3d& n) {
  const double ox = o.x() - c.centre_m.x(), oy = o.y() - c.centre_m.y();
  const double r2 = c.radius_m * c.radius_m;
  double best = kInf;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 0.0) {
    const double b = ox * d.x() + oy * d.y(), cc = ox * ox + oy * oy - r2;
    const double disc = b * b - a * cc;
    if (disc >= 0.0 && cc > 0.0) {
      const double ts = (-b - std::sqrt(disc)) / a;
      const double z = o.z() + ts * d.z();
      if (ts > kTMin && ts <= t_max && z >= c.z0_m && z <= c.z1_m) {
        best = ts;
        n = Eigen::Vector3d(ox + ts * d.x(), oy + ts * d.y(), 0.0) / c.radius_m;
      }
    }
  }
  auto cap = [&](double zc, double nz) {
    const double tc = (zc - o.z()) / d.z();
    if (tc <= kTMin || tc > t_max || tc >= best) return;
    const double px = ox + tc * d.x(), py = oy + tc * d.y();
    if (px * px + py * py > r2) return;
    best = tc;
    n = Eigen::Vector3d(0.0, 0.0, nz);
  };
  if (d.z() < 0.0 && o.z() > c.z1_m) cap(c.z1_m, 1.0);
  if (d.z() > 0.0 && o.z() < c.z0_m) cap(c.z0_m, -1.0);
  if (best == kInf) return false;
  t = best;
  return true;
}

}  // namespace

std::string to_string(SurfaceKind k) {
  switch (k) {
    case SurfaceKind::Ground: return "ground";
    case SurfaceKind::Building: return "building";
    case SurfaceKind::Overpass: return "overpass";
    case SurfaceKind::Tunnel: return "tunnel";
    case SurfaceKind::Pole: return "pole";
    case SurfaceKind::Tree: return "tree";
    case SurfaceKind::Vehicle: return "vehicle";
    case SurfaceKind::Pedestrian: return "pedestrian";
    case SurfaceKind::Furniture: return "furniture";
    case SurfaceKind::Frontage: return "frontage";
    case SurfaceKind::Canopy: return "canopy";
  }
  return "unknown";
}

Scene::Scene(double ground_z_m, double grid_cell_m) : ground_z_(ground_z_m), cell_(grid_cell_m) {
  if (!(grid_cell_m > 0.0)) throw Error("Scene: grid_cell_m must be > 0");
}

int Scene::add_box(const SceneBox& b) {
  if (!((b.hi - b.lo).minCoeff() > 0.0) || !b.lo.allFinite() || !b.hi.allFinite())
    throw Error("Scene::add_box: the box must have hi > lo on every axis");
  if (boxes_.size() + 1 >= static_cast<size_t>(kCylinderIdBase)) throw Error("Scene::add_box: too many boxes");
  boxes_.push_back(b);
  indexed_ = false;
  return static_cast<int>(boxes_.size()) - 1;
}

int Scene::add_cylinder(const SceneCylinder& c) {
  if (!(c.radius_m > 0.0) || !(c.z1_m > c.z0_m)) throw Error("Scene::add_cylinder: need radius_m > 0 and z1_m > z0_m");
  cylinders_.push_back(c);
  indexed_ = false;
  return kCylinderIdBase + static_cast<int>(cylinders_.size()) - 1;
}

int Scene::add_moving_box(const MovingBox& m) {
  const double len = (m.b_m - m.a_m).norm();
  if (!m.a_m.allFinite() || !m.b_m.allFinite() || !(len > 1e-6))
    throw Error("Scene::add_moving_box: the stretch a_m -> b_m must be finite and longer than 1e-6 m");
  if (!(m.half_size_m.minCoeff() > 0.0) || !m.half_size_m.allFinite() || !(m.height_m > 0.0) ||
      !std::isfinite(m.height_m))
    throw Error("Scene::add_moving_box: need half_size_m > 0 and height_m > 0");
  if (!std::isfinite(m.s0_m) || !std::isfinite(m.speed_m_s))
    throw Error("Scene::add_moving_box: s0_m and speed_m_s must be finite");
  if (m.track_t_s.size() != m.track_en_m.size()) throw Error("Scene::add_moving_box: track_t_s and track_en_m differ in size");
  for (size_t k = 0; k < m.track_t_s.size(); ++k)
    if (!std::isfinite(m.track_t_s[k]) || !m.track_en_m[k].allFinite() || (k > 0 && !(m.track_t_s[k] > m.track_t_s[k - 1])))
      throw Error("Scene::add_moving_box: the track needs finite points at increasing times");
  moving_.push_back(m);
  return kMovingIdBase + static_cast<int>(moving_.size()) - 1;
}

std::optional<SceneBox> Scene::moving_box_at(int m, double t_s) const {
  const MovingBox& mb = moving_.at(static_cast<size_t>(m));
  Eigen::Vector2d c;
  if (!mb.track_t_s.empty()) {
    const auto& tt = mb.track_t_s;
    if (t_s < tt.front() || t_s > tt.back()) return std::nullopt;
    const size_t j = std::min<size_t>(std::upper_bound(tt.begin(), tt.end(), t_s) - tt.begin(), tt.size() - 1);
    const size_t i = j == 0 ? 0 : j - 1;
    const double u = tt[j] > tt[i] ? (t_s - tt[i]) / (tt[j] - tt[i]) : 0.0;
    c = mb.track_en_m[i] + std::clamp(u, 0.0, 1.0) * (mb.track_en_m[j] - mb.track_en_m[i]);
  } else {
    const Eigen::Vector2d ab = mb.b_m - mb.a_m;
    const double len = ab.norm();
    double s = std::fmod(mb.s0_m + mb.speed_m_s * t_s, len);
    if (s < 0.0) s += len;
    c = mb.a_m + (s / len) * ab;
  }
  const double z = ground_height_m(c.x(), c.y());
  SceneBox b;
  b.lo = Eigen::Vector3d(c.x() - mb.half_size_m.x(), c.y() - mb.half_size_m.y(), z - 0.05);
  b.hi = Eigen::Vector3d(c.x() + mb.half_size_m.x(), c.y() + mb.half_size_m.y(), z + mb.height_m);
  b.kind = mb.kind;
  return b;
}

std::vector<int> Scene::moving_near(const Eigen::Vector2d& p, double radius_m, double t0_s, double t1_s) const {
  std::vector<int> out;
  for (size_t i = 0; i < moving_.size(); ++i) {
    const MovingBox& mb = moving_[i];
    if (!mb.track_t_s.empty()) {  // keyframed: present at either end of the span, or in between
      if (t1_s < mb.track_t_s.front() || t0_s > mb.track_t_s.back()) continue;
      const auto b0 = moving_box_at(static_cast<int>(i), std::max(t0_s, mb.track_t_s.front()));
      const auto b1 = moving_box_at(static_cast<int>(i), std::min(t1_s, mb.track_t_s.back()));
      const Eigen::Vector2d c0 = 0.5 * (b0->lo + b0->hi).head<2>(), c1 = 0.5 * (b1->lo + b1->hi).head<2>();
      if ((c0 - p).norm() <= radius_m + mb.half_size_m.norm() + (c1 - c0).norm()) out.push_back(static_cast<int>(i));
      continue;
    }
    const double travel = std::abs(mb.speed_m_s) * std::abs(t1_s - t0_s);
    const double reach = radius_m + mb.half_size_m.norm() + travel;
    // Where it is at t0 (a wrap within the span moves it to the other end: test both ends then).
    const SceneBox b = *moving_box_at(static_cast<int>(i), t0_s);
    const Eigen::Vector2d c = 0.5 * (b.lo + b.hi).head<2>();
    const bool may_wrap = travel > 0.0 && std::min((c - mb.a_m).norm(), (c - mb.b_m).norm()) <= travel + 1e-9;
    if ((c - p).norm() <= reach || (may_wrap && std::min((mb.a_m - p).norm(), (mb.b_m - p).norm()) <= reach))
      out.push_back(static_cast<int>(i));
  }
  return out;
}

std::vector<Scene::PlacedBox> Scene::place_moving(const std::vector<int>& moving, double t_s) const {
  std::vector<PlacedBox> out;
  out.reserve(moving.size());
  for (int i : moving)
    if (const std::optional<SceneBox> b = moving_box_at(i, t_s)) out.push_back({i, *b});
  return out;
}

std::optional<Hit> Scene::cast_with(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m,
                                    const std::vector<PlacedBox>& placed) const {
  std::optional<Hit> best = cast(origin, dir, max_range_m);
  if (placed.empty()) return best;
  const Eigen::Vector3d d = dir.normalized();
  for (const PlacedBox& pb : placed) {
    double t = 0.0;
    Eigen::Vector3d nrm;
    if (!hit_box(pb.box, origin, d, best ? best->range_m : max_range_m, t, nrm)) continue;
    Hit h;
    h.range_m = t;
    h.point = origin + t * d;
    h.normal = nrm;
    h.object_id = kMovingIdBase + pb.moving_index;
    h.kind = pb.box.kind;
    best = h;
  }
  return best;
}

std::optional<Hit> Scene::cast_at(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m,
                                  double t_s, const std::vector<int>* moving) const {
  if (moving) return cast_with(origin, dir, max_range_m, place_moving(*moving, t_s));
  std::vector<int> all(moving_.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  return cast_with(origin, dir, max_range_m, place_moving(all, t_s));
}

void Scene::set_terrain(Terrain t) { terrain_ = std::make_shared<const Terrain>(std::move(t)); }

bool Scene::hit_ground(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, bool brute_force,
                       Hit& h) const {
  if (terrain_) {
    // The normal only once the ground is the nearest hit (at the end of cast / cast_brute_force).
    if (brute_force) {
      const auto th = terrain_->intersect_brute_force(o, d, t_max);
      if (!th) return false;
      h.range_m = th->t;
    } else {
      const auto t = terrain_->intersect_range(o, d, t_max);
      if (!t) return false;
      h.range_m = *t;
    }
    h.normal = Eigen::Vector3d::UnitZ();
  } else {
    if (!(d.z() < 0.0 && o.z() > ground_z_)) return false;
    const double t = (ground_z_ - o.z()) / d.z();
    if (!(t > kTMin && t <= t_max)) return false;
    h.range_m = t;
    h.normal = Eigen::Vector3d::UnitZ();
  }
  h.object_id = kGroundId;
  h.kind = SurfaceKind::Ground;
  return true;
}

void Scene::build_index() {
  cells_.clear();
  nx_ = ny_ = 0;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> fp;  // footprint per object, in id order
  std::vector<int> ids;
  for (size_t i = 0; i < boxes_.size(); ++i) {
    fp.emplace_back(boxes_[i].lo.head<2>(), boxes_[i].hi.head<2>());
    ids.push_back(static_cast<int>(i));
  }
  for (size_t i = 0; i < cylinders_.size(); ++i) {
    const Eigen::Vector2d r = Eigen::Vector2d::Constant(cylinders_[i].radius_m);
    fp.emplace_back(cylinders_[i].centre_m - r, cylinders_[i].centre_m + r);
    ids.push_back(kCylinderIdBase + static_cast<int>(i));
  }
  indexed_ = true;
  if (fp.empty()) return;
  Eigen::Vector2d lo = fp[0].first, hi = fp[0].second;
  for (const auto& f : fp) {
    lo = lo.cwiseMin(f.first);
    hi = hi.cwiseMax(f.second);
  }
  grid_lo_ = lo;
  nx_ = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell_)));
  cells_.assign(static_cast<size_t>(nx_) * ny_, {});
  auto clampi = [](int v, int n) { return std::min(std::max(v, 0), n - 1); };
  for (size_t k = 0; k < fp.size(); ++k) {
    const int x0 = clampi(static_cast<int>(std::floor((fp[k].first.x() - lo.x()) / cell_)), nx_);
    const int x1 = clampi(static_cast<int>(std::floor((fp[k].second.x() - lo.x()) / cell_)), nx_);
    const int y0 = clampi(static_cast<int>(std::floor((fp[k].first.y() - lo.y()) / cell_)), ny_);
    const int y1 = clampi(static_cast<int>(std::floor((fp[k].second.y() - lo.y()) / cell_)), ny_);
    for (int iy = y0; iy <= y1; ++iy)
      for (int ix = x0; ix <= x1; ++ix) cells_[ix + static_cast<size_t>(nx_) * iy].push_back(ids[k]);
  }
}

bool Scene::hit_object(int id, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, Hit& h) const {
  double t = 0.0;
  Eigen::Vector3d n;
  if (id >= kCylinderIdBase) {
    const auto& c = cylinders_[id - kCylinderIdBase];
    if (!hit_cylinder(c, o, d, t_max, t, n)) return false;
    h.kind = c.kind;
  } else {
    const auto& b = boxes_[id];
    if (!hit_box(b, o, d, t_max, t, n)) return false;
    h.kind = b.kind;
  }
  h.range_m = t;
  h.normal = n;
  h.object_id = id;
  return true;
}

std::optional<Hit> Scene::cast_brute_force(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                           double max_range_m) const {
  const Eigen::Vector3d d = dir.normalized();
  Hit best;
  best.range_m = kInf;
  Hit h;
  for (size_t i = 0; i < boxes_.size(); ++i)
    if (hit_object(static_cast<int>(i), origin, d, std::min(max_range_m, best.range_m), h)) best = h;
  for (size_t i = 0; i < cylinders_.size(); ++i)
    if (hit_object(kCylinderIdBase + static_cast<int>(i), origin, d, std::min(max_range_m, best.range_m), h))
      best = h;
  if (hit_ground(origin, d, std::min(max_range_m, best.range_m), true, h) && h.range_m < best.range_m) best = h;
  if (best.range_m == kInf) return std::nullopt;
  best.point = origin + best.range_m * d;
  if (terrain_ && best.object_id == kGroundId) best.normal = terrain_->normal(best.point.x(), best.point.y());
  return best;
}

std::optional<Hit> Scene::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m) const {
  if (!indexed_) return cast_brute_force(origin, dir, max_range_m);
  const Eigen::Vector3d d = dir.normalized();
  Hit best;
  best.range_m = kInf;
  // Ground first: it bounds the walk.
  hit_ground(origin, d, max_range_m, false, best);
  if (nx_ > 0) {
    // Clip the ray to the grid rectangle.
    double t0 = 0.0, t1 = std::min(max_range_m, best.range_m);
    const double hi[2] = {grid_lo_.x() + nx_ * cell_, grid_lo_.y() + ny_ * cell_};
    bool inside = true;
    for (int k = 0; k < 2 && inside; ++k) {
      if (d[k] == 0.0) {
        inside = origin[k] >= grid_lo_[k] && origin[k] <= hi[k];
        continue;
      }
      double ta = (grid_lo_[k] - origin[k]) / d[k], tb = (hi[k] - origin[k]) / d[k];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      inside = t0 <= t1;
    }
    if (inside) {
      const Eigen::Vector3d p = origin + t0 * d;
      int ix = std::min(std::max(static_cast<int>(std::floor((p.x() - grid_lo_.x()) / cell_)), 0), nx_ - 1);
      int iy = std::min(std::max(static_cast<int>(std::floor((p.y() - grid_lo_.y()) / cell_)), 0), ny_ - 1);
      const int sx = d.x() > 0.0 ? 1 : -1, sy = d.y() > 0.0 ? 1 : -1;
      double tnx = kInf, tny = kInf;
      const double dtx = d.x() != 0.0 ? cell_ / std::abs(d.x()) : kInf;
      const double dty = d.y() != 0.0 ? cell_ / std::abs(d.y()) : kInf;
      if (d.x() != 0.0) tnx = (grid_lo_.x() + (ix + (sx > 0 ? 1 : 0)) * cell_ - origin.x()) / d.x();
      if (d.y() != 0.0) tny = (grid_lo_.y() + (iy + (sy > 0 ? 1 : 0)) * cell_ - origin.y()) / d.y();
      Hit h;
      while (true) {
        for (int id : cells_[ix + static_cast<size_t>(nx_) * iy])
          if (hit_object(id, origin, d, std::min(max_range_m, best.range_m), h)) best = h;
        const double t_exit = std::min(std::min(tnx, tny), t1);
        if (best.range_m <= t_exit || t_exit >= t1) break;
        if (tnx < tny) {
          ix += sx;
          tnx += dtx;
        } else {
          iy += sy;
          tny += dty;
        }
        if (ix < 0 || ix >= nx_ || iy < 0 || iy >= ny_) break;
      }
    }
  }
  if (best.range_m == kInf) return std::nullopt;
  best.point = origin + best.range_m * d;
  if (terrain_ && best.object_id == kGroundId) best.normal = terrain_->normal(best.point.x(), best.point.y());
  return best;
}

bool Scene::line_of_sight(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const Eigen::Vector3d ab = b - a;
  const double len = ab.norm();
  if (len <= 2e-6) return true;
  return !cast(a, ab, len - 1e-6).has_value();
}

std::vector<Scene::Reflection> Scene::reflections(const Eigen::Vector3d& receiver, const Eigen::Vector3d& sat_dir,
                                                 double max_distance_m) const {
  const Eigen::Vector3d s = sat_dir.normalized();
  std::vector<Reflection> out;
  for (size_t i = 0; i < boxes_.size(); ++i) {
    const SceneBox& b = boxes_[i];
    for (int axis = 0; axis < 2; ++axis) {
      for (int side = 0; side < 2; ++side) {
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        n[axis] = side ? 1.0 : -1.0;
        const double plane = side ? b.hi[axis] : b.lo[axis];
        const double dist = n[axis] * (receiver[axis] - plane);  // receiver height above the facade plane
        const double ns = n.dot(s);
        if (dist <= 0.0 || ns <= 1e-9) continue;
        Eigen::Vector3d image = receiver;
        image[axis] -= 2.0 * n[axis] * dist;
        const Eigen::Vector3d p = image + (dist / ns) * s;
        const int other = 1 - axis;
        if (p[other] < b.lo[other] || p[other] > b.hi[other] || p.z() < b.lo.z() || p.z() > b.hi.z()) continue;
        const Eigen::Vector3d rp = p - receiver;
        if (rp.norm() > max_distance_m) continue;
        const Eigen::Vector3d p_out = p + 1e-6 * n;
        if (!line_of_sight(receiver, p_out) || cast(p_out, s, 1e4)) continue;
        out.push_back(Reflection{p, n, static_cast<int>(i), rp.norm() - rp.dot(s)});
      }
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Reflection& a, const Reflection& b) { return a.extra_path_m < b.extra_path_m; });
  return out;
}

std::optional<Scene::Reflection> Scene::reflection(const Eigen::Vector3d& receiver, const Eigen::Vector3d& sat_dir,
                                                   double max_distance_m) const {
  std::vector<Reflection> all = reflections(receiver, sat_dir, max_distance_m);
  if (all.empty()) return std::nullopt;
  return all.front();
}

namespace {

// The 8 edges of a box (4 roof edges, 4 vertical corners), each with its point of the shortest path
// receiver -> edge -> far source along s (Keller's law in closed form, clamped to the edge's ends) and
// the outward bisector of the two faces meeting there.
struct EdgePoint {
  Eigen::Vector3d point, out;
};

std::vector<EdgePoint> keller_edge_points(const SceneBox& b, const Eigen::Vector3d& receiver, const Eigen::Vector3d& s) {
  struct Edge {
    Eigen::Vector3d a, e, out;
  };
  std::vector<Edge> edges;
  const double xs[2] = {b.lo.x(), b.hi.x()}, ys[2] = {b.lo.y(), b.hi.y()};
  for (int i = 0; i < 2; ++i) {
    const double sg = i ? 1.0 : -1.0;
    // roof edges along x (at y = ys[i]) and along y (at x = xs[i])
    edges.push_back({Eigen::Vector3d(b.lo.x(), ys[i], b.hi.z()), Eigen::Vector3d(b.hi.x(), ys[i], b.hi.z()),
                     Eigen::Vector3d(0.0, sg, 1.0).normalized()});
    edges.push_back({Eigen::Vector3d(xs[i], b.lo.y(), b.hi.z()), Eigen::Vector3d(xs[i], b.hi.y(), b.hi.z()),
                     Eigen::Vector3d(sg, 0.0, 1.0).normalized()});
    for (int j = 0; j < 2; ++j)  // vertical corners
      edges.push_back({Eigen::Vector3d(xs[i], ys[j], b.lo.z()), Eigen::Vector3d(xs[i], ys[j], b.hi.z()),
                       Eigen::Vector3d(sg, j ? 1.0 : -1.0, 0.0).normalized()});
  }
  std::vector<EdgePoint> out;
  for (const Edge& ed : edges) {
    const Eigen::Vector3d u = ed.e - ed.a;
    const double len = u.norm();
    if (len <= 0.0) continue;
    const Eigen::Vector3d e = u / len, w = ed.a - receiver;
    const double c = e.dot(s), w_par = w.dot(e), w_perp = (w - w_par * e).norm();
    if (w_perp < 1e-9) continue;  // the receiver on the edge line
    // d/dtau (|w + tau e| - (w + tau e) . s) = 0  <=>  the path makes the angle acos(c) with the edge
    const double tau = std::abs(c) >= 1.0 - 1e-12 ? (c > 0.0 ? len : 0.0)  // edge along the ray
                                                  : c * w_perp / std::sqrt(1.0 - c * c) - w_par;
    out.push_back({ed.a + std::clamp(tau, 0.0, len) * e, ed.out});
  }
  return out;
}

}  // namespace

std::vector<Scene::Diffraction> Scene::diffractions(const Eigen::Vector3d& receiver, const Eigen::Vector3d& sat_dir,
                                                    double sky_ray_length_m) const {
  const Eigen::Vector3d s = sat_dir.normalized();
  std::vector<Diffraction> out;
  const std::optional<Hit> hit = cast(receiver, s, sky_ray_length_m);
  if (!hit || hit->object_id < 0 || hit->object_id >= kCylinderIdBase) return out;
  for (const EdgePoint& ep : keller_edge_points(boxes_[static_cast<size_t>(hit->object_id)], receiver, s)) {
    const Eigen::Vector3d q = ep.point - receiver;
    const double along = q.dot(s);
    if (along <= 0.0) continue;
    const Eigen::Vector3d p_out = ep.point + 1e-4 * ep.out;
    if (!line_of_sight(receiver, p_out) || cast(p_out, s, sky_ray_length_m)) continue;
    out.push_back(Diffraction{ep.point, hit->object_id, q.norm() - along, along, (q - along * s).norm()});
  }
  return out;
}

std::vector<Scene::Diffraction> Scene::edges_near_ray(const Eigen::Vector3d& receiver, const Eigen::Vector3d& sat_dir,
                                                      double max_clearance_m, double max_along_m) const {
  const Eigen::Vector3d s = sat_dir.normalized();
  std::vector<Diffraction> out;
  for (size_t i = 0; i < boxes_.size(); ++i) {
    const SceneBox& b = boxes_[i];
    // Slab test of the ray against the box grown by max_clearance_m (a superset of the points that near).
    double t0 = 0.0, t1 = max_along_m;
    for (int k = 0; k < 3 && t0 <= t1; ++k) {
      const double lo = b.lo[k] - max_clearance_m - receiver[k], hi = b.hi[k] + max_clearance_m - receiver[k];
      if (std::abs(s[k]) < 1e-12) {
        if (lo > 0.0 || hi < 0.0) t0 = t1 + 1.0;
        continue;
      }
      const double ta = lo / s[k], tb = hi / s[k];
      t0 = std::max(t0, std::min(ta, tb));
      t1 = std::min(t1, std::max(ta, tb));
    }
    if (t0 > t1) continue;
    for (const EdgePoint& ep : keller_edge_points(b, receiver, s)) {
      const Eigen::Vector3d q = ep.point - receiver;
      const double along = q.dot(s), clearance = (q - along * s).norm();
      if (along <= 0.0 || along > max_along_m || clearance >= max_clearance_m) continue;
      if (!line_of_sight(receiver, ep.point + 1e-4 * ep.out)) continue;  // hidden behind the box itself
      out.push_back(Diffraction{ep.point, static_cast<int>(i), q.norm() - along, along, clearance});
    }
  }
  return out;
}

double Scene::distance_to_surface(const Eigen::Vector3d& p) const {
  double best = terrain_ ? terrain_->distance(p) : std::abs(p.z() - ground_z_);
  for (const auto& b : boxes_) {
    const Eigen::Vector3d out = (b.lo - p).cwiseMax(p - b.hi).cwiseMax(0.0);
    const double d = out.isZero(0.0) ? std::min((p - b.lo).minCoeff(), (b.hi - p).minCoeff()) : out.norm();
    best = std::min(best, d);
  }
  for (const auto& c : cylinders_) {
    const double q = (p.head<2>() - c.centre_m).norm();
    const double side = std::hypot(q - c.radius_m, std::clamp(p.z(), c.z0_m, c.z1_m) - p.z());
    const double rq = std::max(q - c.radius_m, 0.0);
    const double top = std::hypot(rq, p.z() - c.z1_m), bottom = std::hypot(rq, p.z() - c.z0_m);
    best = std::min({best, side, top, bottom});
  }
  return best;
}

}  // namespace gilnav
