// Street life for the LiDAR: frontage, vehicles, pedestrians, furniture, railings, signboards, tree
// crowns (see add_street_life in scene.hpp).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "gilnav/core/error.hpp"
#include "gilnav/sim/scene.hpp"
#include "route_geometry.hpp"
#include "sim_random.hpp"

namespace gilnav {
namespace {

using route_geometry::oriented_aabb;
using route_geometry::Polyline;
using route_geometry::RouteIndex;
using sim_random::uniform;
using sim_random::uniform01;

// Density presets, open sky / suburban / dense (scene.hpp lists them beside the options).
struct Preset {
  double sidewalk_m, frontage, parked, moving, bus, pedestrians, furniture, railing, signs, lead, follower;
};
constexpr Preset kPreset[3] = {{3.0, 0.0, 0.5, 0.5, 0.05, 0.2, 0.5, 0.0, 0.0, 0.1, 0.1},
                               {4.0, 0.4, 4.0, 3.0, 0.1, 5.0, 3.0, 0.2, 0.5, 0.4, 0.4},
                               {5.0, 0.95, 8.0, 12.0, 0.3, 25.0, 8.0, 0.6, 8.0, 0.8, 0.8}};

double pick(double v, double preset) { return v < 0.0 ? preset : v; }

// One independent stream per kind of object (the city's own stream is untouched).
std::mt19937_64 stream(std::uint64_t seed, std::uint64_t kind) { return std::mt19937_64(sim_random::mix64(seed ^ kind)); }

Polyline make_polyline(const std::vector<Eigen::Vector2d>& pts) {
  Polyline r;
  for (const auto& q : pts) {
    if (!q.allFinite()) throw Error("add_street_life: path point is not finite");
    if (!r.p.empty() && (q - r.p.back()).norm() < 1e-6) continue;
    r.s.push_back(r.p.empty() ? 0.0 : r.s.back() + (q - r.p.back()).norm());
    r.p.push_back(q);
  }
  return r;
}

// Maximal runs [x0, x1] (leg coordinates, step 1 m) of samples where ok(x) holds, at least min_len long.
template <typename F>
std::vector<std::pair<double, double>> runs(double length, double min_len, F&& ok) {
  std::vector<std::pair<double, double>> out;
  double start = -1.0, last = -1.0;
  for (double x = 0.0; x <= length + 1e-9; x += 1.0) {
    if (ok(x)) {
      if (start < 0.0) start = x;
      last = x;
    } else if (start >= 0.0) {
      if (last - start >= min_len) out.emplace_back(start, last);
      start = -1.0;
    }
  }
  if (start >= 0.0 && last - start >= min_len) out.emplace_back(start, last);
  return out;
}

}  // namespace

void add_street_life(Scene& scene, const std::vector<Eigen::Vector2d>& route_en_m, const SceneOptions& opt,
                     const std::vector<Eigen::Vector2d>& driven_path_en_m) {
  validate(opt);
  if (!opt.street_life) return;
  const Polyline r = make_polyline(route_en_m);
  if (r.p.size() < 2) throw Error("add_street_life: the route needs at least two distinct points");
  Polyline path = make_polyline(driven_path_en_m);
  if (path.p.size() < 2) path = r;
  const Preset& pr = kPreset[static_cast<int>(opt.density)];
  const double half_w = opt.street_width_m / 2.0;
  const double sidewalk = std::min(pick(opt.sidewalk_width_m, pr.sidewalk_m), 0.35 * half_w);
  const double kerb = half_w - sidewalk;  // kerb line, from the centre line
  const double p_frontage = pick(opt.frontage_fill_probability, pr.frontage);
  const double parked = pick(opt.parked_vehicles_per_100m, pr.parked);
  const double moving = pick(opt.moving_vehicles_per_100m, pr.moving);
  const double bus = pick(opt.bus_fraction, pr.bus);
  const double pedestrians = pick(opt.pedestrians_per_100m, pr.pedestrians);
  const double furniture = pick(opt.furniture_per_100m, pr.furniture);
  const double railing = pick(opt.railing_fraction, pr.railing);
  const double signs = pick(opt.signboards_per_100m, pr.signs);
  const double clearance = opt.ego_clearance_m;

  const RouteIndex near_route(r, half_w + 1.0);                 // exact below half_w + 1
  const RouteIndex near_path(path, clearance + 0.1);
  const Terrain* ter = scene.terrain();
  auto base_low = [&](const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
    return ter ? ter->height_range(lo, hi).first - opt.terrain_footing_m : scene.ground_z_m();
  };
  auto base_at = [&](const Eigen::Vector2d& c) { return scene.ground_height_m(c.x(), c.y()); };
  auto in_tunnel = [&](double s0, double s1) { return opt.tunnel && s1 >= opt.tunnel_s0_m && s0 <= opt.tunnel_s1_m; };
  // Out of every other street: no part nearer to the route centre line than min_dist (the offset it was
  // placed at from its own leg).
  auto off_streets = [&](const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double min_dist) {
    return near_route.rect_distance(lo, hi) >= min_dist - 1e-6;
  };
  auto off_path = [&](const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double c) {
    return near_path.rect_distance(lo, hi) >= c;
  };

  std::vector<SceneBox> boxes;
  std::vector<SceneCylinder> cylinders;
  std::vector<MovingBox> movers;
  auto box_on_ground = [&](const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double height, SurfaceKind k) {
    const Eigen::Vector2d c = 0.5 * (lo + hi);
    boxes.push_back({Eigen::Vector3d(lo.x(), lo.y(), base_low(lo, hi)), Eigen::Vector3d(hi.x(), hi.y(), base_at(c) + height), k});
  };

  std::mt19937_64 rng_front = stream(opt.seed, 0x46524f4e54414745ULL), rng_lane = stream(opt.seed, 0x4c414e4553ULL),
                  rng_park = stream(opt.seed, 0x5041524b4544ULL), rng_walk = stream(opt.seed, 0x57414c4b4552ULL),
                  rng_furn = stream(opt.seed, 0x4655524eULL), rng_rail = stream(opt.seed, 0x5241494cULL),
                  rng_sign = stream(opt.seed, 0x5349474eULL), rng_tree = stream(opt.seed, 0x43524f574eULL);

  // Traffic lanes per side at k lane widths (buses fit with 0.3 m to the kerb); a kerb lane for
  // parking beyond the outermost one when there is room.
  std::vector<double> lanes;
  for (int k = 1; k <= 2; ++k)
    if (k * opt.lane_width_m + 1.25 <= kerb - 0.3) lanes.push_back(k * opt.lane_width_m);
  const double park_off = kerb - 1.1;
  const bool parking = (lanes.empty() ? 0.0 : lanes.back() + 1.25) + 0.3 <= kerb - 2.2;

  for (size_t i = 1; i < r.p.size(); ++i) {
    const Eigen::Vector2d p0 = r.p[i - 1], t = (r.p[i] - r.p[i - 1]).normalized();
    const double len = r.s[i] - r.s[i - 1], s_leg = r.s[i - 1];
    for (int side = -1; side <= 1; side += 2) {
      const Eigen::Vector2d n = side * Eigen::Vector2d(-t.y(), t.x());  // outwards, towards this side's facade
      auto at = [&](double x, double d) { return Eigen::Vector2d(p0 + x * t + d * n); };
      auto rect = [&](double x, double d, double a, double b, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
        oriented_aabb(at(x, d), t, a, b, lo, hi);
      };
      Eigen::Vector2d lo, hi;

      // Frontage: gaps in the building line (no Building within 1.5 m outwards of a point 0.3 m inside
      // the facade line), filled in pieces of <= 15 m.
      if (p_frontage > 0.0) {
        const auto gaps = runs(len, 2.0, [&](double x) {
          if (in_tunnel(s_leg + x, s_leg + x)) return false;
          const Eigen::Vector2d q = at(x, half_w - 0.3);
          const auto h = scene.cast(Eigen::Vector3d(q.x(), q.y(), base_at(q) + 1.0), Eigen::Vector3d(n.x(), n.y(), 0.0), 1.5);
          return !(h && h->kind == SurfaceKind::Building);
        });
        for (const auto& [x0, x1] : gaps) {
          const bool fill = uniform01(rng_front) < p_frontage;
          const int pieces = static_cast<int>(std::ceil((x1 - x0) / 15.0));
          const double step = (x1 - x0) / pieces;
          for (int k = 0; k < pieces; ++k) {
            const double h = uniform(rng_front, opt.frontage_height_min_m, opt.frontage_height_max_m);
            rect(x0 + (k + 0.5) * step, half_w + 1e-3 + opt.frontage_depth_m / 2, step / 2, opt.frontage_depth_m / 2, lo, hi);
            if (fill && off_streets(lo, hi, half_w)) box_on_ground(lo, hi, h, SurfaceKind::Frontage);
          }
        }
      }

      // Moving vehicles: one flow per lane and clear stretch, one speed per flow (no overtaking: the
      // vehicles keep their spacing), direction by side.
      for (double off : lanes) {
        if (!(moving > 0.0)) break;
        const auto stretches = runs(len, 20.0, [&](double x) {
          rect(x, off, 6.0, 1.25, lo, hi);
          return off_path(lo, hi, clearance) && off_streets(lo, hi, off - 1.25);
        });
        for (const auto& [x0, x1] : stretches) {
          const double L = x1 - x0;
          const double v = uniform(rng_lane, opt.vehicle_speed_min_m_s, opt.vehicle_speed_max_m_s) * (side < 0 ? 1.0 : -1.0);
          // Vehicles one behind the other, mean spacing 100 / moving (front to front, >= length + 1.5 m),
          // the last keeping 1.5 m to the first across the wrap.
          const double mean_gap = std::max(1.5, 100.0 / moving - 5.5);
          double x = uniform(rng_lane, 0.0, 2.0 * mean_gap), first_rear = x;
          while (true) {
            const bool is_bus = uniform01(rng_lane) < bus;
            const double l = is_bus ? 12.0 : uniform(rng_lane, 3.8, 5.0), w = is_bus ? 2.5 : 1.8;
            const double h = is_bus ? uniform(rng_lane, 3.0, 4.4) : uniform(rng_lane, 1.4, 1.9);
            const double gap = uniform(rng_lane, 1.5, 2.0 * mean_gap - 1.5);
            if (x + l + 1.5 > first_rear + L) break;
            MovingBox m;
            m.a_m = at(x0, off);
            m.b_m = at(x1, off);
            oriented_aabb(Eigen::Vector2d::Zero(), t, l / 2, w / 2, lo, hi);
            m.half_size_m = hi;
            m.height_m = h;
            m.s0_m = std::fmod(x + l / 2, L);
            m.speed_m_s = v;
            m.kind = SurfaceKind::Vehicle;
            movers.push_back(m);
            x += l + gap;
          }
        }
      }

      // Parked vehicles in the kerb lane.
      if (parking && parked > 0.0) {
        const double mean_gap = std::max(1.0, 100.0 / parked - 4.6);
        for (double x = uniform(rng_park, 0.0, 2.0 * mean_gap); x < len;) {
          const double l = uniform(rng_park, 3.8, 5.5), h = uniform(rng_park, 1.4, 2.2);
          rect(x + l / 2, park_off, l / 2, 0.9, lo, hi);
          if (x + l < len && !in_tunnel(s_leg + x, s_leg + x + l) && off_path(lo, hi, clearance) &&
              off_streets(lo, hi, park_off - 0.9))
            box_on_ground(lo, hi, h, SurfaceKind::Vehicle);
          x += l + uniform(rng_park, 0.5, 2.0 * mean_gap - 0.5);
        }
      }

      // Sidewalk stretches (out of every other street, not in the tunnel): pedestrians, furniture, railings.
      const double mid = 0.5 * (kerb + half_w);
      const auto walks = runs(len, 5.0, [&](double x) {
        rect(x, mid, 0.5, sidewalk / 2, lo, hi);
        return !in_tunnel(s_leg + x - 0.5, s_leg + x + 0.5) && off_streets(lo, hi, kerb);
      });
      for (const auto& [x0, x1] : walks) {
        const double L = x1 - x0;
        const int n_walk = static_cast<int>(std::floor(pedestrians * L / 100.0 + uniform01(rng_walk)));
        for (int k = 0; k < n_walk; ++k) {
          const double d = uniform(rng_walk, kerb + 0.4, half_w - 0.4);
          const bool standing = uniform01(rng_walk) < 0.2;
          const double v = uniform(rng_walk, 0.8, 1.6) * (uniform01(rng_walk) < 0.5 ? -1.0 : 1.0);
          MovingBox m;
          m.a_m = at(x0, d);
          m.b_m = at(x1, d);
          oriented_aabb(Eigen::Vector2d::Zero(), t, 0.25, 0.25, lo, hi);
          m.half_size_m = hi;
          m.height_m = uniform(rng_walk, 1.5, 1.9);
          m.s0_m = uniform(rng_walk, 0.0, L);
          m.speed_m_s = standing ? 0.0 : v;
          m.kind = SurfaceKind::Pedestrian;
          movers.push_back(m);
        }
        const int n_furn = static_cast<int>(std::floor(furniture * L / 100.0 + uniform01(rng_furn)));
        for (int k = 0; k < n_furn; ++k) {
          const double x = uniform(rng_furn, x0, x1), u = uniform01(rng_furn);
          if (u < 0.3) {  // bollard / sign post
            const Eigen::Vector2d q = at(x, kerb + 0.3);
            cylinders.push_back({q, 0.1, base_at(q) - opt.terrain_footing_m, base_at(q) + uniform(rng_furn, 0.9, 2.8),
                                 SurfaceKind::Furniture});
          } else {  // bin, cabinet, kiosk
            const bool kiosk = u > 0.9;
            const double a = kiosk ? uniform(rng_furn, 0.8, 1.5) : uniform(rng_furn, 0.2, 0.5);
            const double b = kiosk ? 0.6 : uniform(rng_furn, 0.2, 0.4);
            rect(x, kerb + 0.3 + b, a, b, lo, hi);
            box_on_ground(lo, hi, kiosk ? 2.5 : uniform(rng_furn, 0.8, 1.6), SurfaceKind::Furniture);
          }
        }
        // Railings along the kerb, pieces of 20 m (1 m open between pieces).
        for (double x = x0; x + 2.0 < x1; x += 20.0) {
          const double e = std::min(x + 19.0, x1);
          const bool present = uniform01(rng_rail) < railing;
          rect(0.5 * (x + e), kerb + 0.1, 0.5 * (e - x), 0.03, lo, hi);
          if (present) box_on_ground(lo, hi, 1.1, SurfaceKind::Furniture);
        }
      }

      // Signboards out from the facade (3-15 m up: above buses), anywhere but the tunnel.
      const int n_sign = static_cast<int>(std::floor(signs * len / 100.0 + uniform01(rng_sign)));
      for (int k = 0; k < n_sign; ++k) {
        const double x = uniform(rng_sign, 0.0, len), depth = uniform(rng_sign, 1.0, std::min(sidewalk + 1.5, 6.0));
        const double th = uniform01(rng_sign) < 0.7 ? uniform(rng_sign, 0.2, 0.6) : uniform(rng_sign, 2.0, 6.0);
        const double z0 = uniform(rng_sign, 4.6, 12.0), hgt = uniform(rng_sign, 1.0, 6.0);
        rect(x, half_w - depth / 2, th / 2, depth / 2, lo, hi);
        if (in_tunnel(s_leg + x - th, s_leg + x + th) || !off_streets(lo, hi, half_w - depth)) continue;
        const double g = base_at(at(x, half_w));
        boxes.push_back({Eigen::Vector3d(lo.x(), lo.y(), g + z0), Eigen::Vector3d(hi.x(), hi.y(), g + z0 + hgt),
                         SurfaceKind::Furniture});
      }
    }
  }

  // Tree crowns over the trunks, above the LiDAR and the cars (>= 2.6 m), not out over the traffic lanes.
  if (opt.tree_canopy_radius_m > 0.0) {
    for (const SceneCylinder& c : scene.cylinders()) {
      if (c.kind != SurfaceKind::Tree) continue;
      double rad = uniform(rng_tree, 0.6, 1.0) * opt.tree_canopy_radius_m;
      rad = std::min(rad, near_route.point_distance(c.centre_m) - (kerb - 0.5));
      if (rad < 0.8) continue;
      const double g = base_at(c.centre_m);
      const double z0 = std::max(g + 2.6, c.z0_m + 0.45 * (c.z1_m - c.z0_m));
      if (c.z1_m + 0.5 <= z0 + 0.5) continue;
      cylinders.push_back({c.centre_m, rad, z0, c.z1_m + 0.5, SurfaceKind::Canopy});
    }
  }

  for (const auto& b : boxes) scene.add_box(b);
  for (const auto& c : cylinders) scene.add_cylinder(c);
  for (const auto& m : movers) scene.add_moving_box(m);
  scene.build_index();
}

void add_ego_lane_traffic(Scene& scene, const SceneOptions& opt, const std::vector<double>& ego_t_s,
                          const std::vector<Eigen::Vector2d>& ego_en_m) {
  validate(opt);
  if (!opt.street_life || ego_t_s.size() < 2) return;
  if (ego_t_s.size() != ego_en_m.size()) throw Error("add_ego_lane_traffic: ego_t_s and ego_en_m differ in size");
  const Preset& pr = kPreset[static_cast<int>(opt.density)];
  const double p_lead = pick(opt.lead_vehicle_probability, pr.lead);
  const double p_follow = pick(opt.follower_vehicle_probability, pr.follower);
  const double bus = pick(opt.bus_fraction, pr.bus);
  // Arc length of the ego path at each sample, and the point at an arc length.
  std::vector<double> arc(ego_t_s.size(), 0.0);
  for (size_t k = 1; k < arc.size(); ++k) arc[k] = arc[k - 1] + (ego_en_m[k] - ego_en_m[k - 1]).norm();
  auto point_at = [&](double s, Eigen::Vector2d& q, Eigen::Vector2d& tangent) {
    if (s < 0.0 || s > arc.back()) return false;
    size_t j = std::upper_bound(arc.begin(), arc.end(), s) - arc.begin();
    j = std::min(std::max<size_t>(j, 1), arc.size() - 1);
    size_t i = j - 1;
    while (i > 0 && arc[j] - arc[i] < 1e-6) --i;  // a stop: step back to a sample that moved
    if (arc[j] - arc[i] < 1e-6) return false;
    const double u = std::clamp((s - arc[i]) / (arc[j] - arc[i]), 0.0, 1.0);
    q = ego_en_m[i] + u * (ego_en_m[j] - ego_en_m[i]);
    tangent = (ego_en_m[j] - ego_en_m[i]).normalized();
    return true;
  };
  std::mt19937_64 rng = stream(opt.seed, 0x45474f4c414e45ULL);
  const double block_s = 15.0, t_end = ego_t_s.back();
  for (double b0 = ego_t_s.front(); b0 < t_end; b0 += block_s) {
    for (int dir = 1; dir >= -1; dir -= 2) {  // ahead, behind
      const bool present = uniform01(rng) < (dir > 0 ? p_lead : p_follow);
      const bool is_bus = uniform01(rng) < bus;
      const double l = is_bus ? 12.0 : uniform(rng, 3.8, 5.0), w = is_bus ? 2.5 : 1.8;
      const double h = is_bus ? uniform(rng, 3.0, 4.4) : uniform(rng, 1.4, 1.9);
      const double gap0 = uniform(rng, 1.0, 3.0), headway = uniform(rng, 0.8, 1.6);
      if (!present) continue;
      MovingBox m;
      m.height_m = h;
      m.kind = SurfaceKind::Vehicle;
      Eigen::Vector2d half = Eigen::Vector2d::Zero();
      for (size_t k = 0; k < ego_t_s.size(); ++k) {
        if (ego_t_s[k] < b0 || ego_t_s[k] > std::min(b0 + block_s, t_end)) continue;
        const size_t k0 = k > 0 ? k - 1 : k, k1 = std::min(k + 1, ego_t_s.size() - 1);
        const double speed = ego_t_s[k1] > ego_t_s[k0] ? (arc[k1] - arc[k0]) / (ego_t_s[k1] - ego_t_s[k0]) : 0.0;
        const double s = arc[k] + dir * (2.3 + gap0 + headway * speed + l / 2);
        Eigen::Vector2d q, tangent, lo, hi;
        if (!point_at(s, q, tangent)) continue;
        oriented_aabb(Eigen::Vector2d::Zero(), tangent, l / 2, w / 2, lo, hi);
        half = half.cwiseMax(hi);
        m.track_t_s.push_back(ego_t_s[k]);
        m.track_en_m.push_back(q);
      }
      if (m.track_t_s.size() < 2) continue;
      m.half_size_m = half;  // the largest footprint of the block (a turn widens it)
      scene.add_moving_box(m);
    }
  }
}

}  // namespace gilnav
