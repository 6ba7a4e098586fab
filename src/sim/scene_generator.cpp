// City generation along a route: buildings, poles/trees, tunnel, overpass, optionally on a terrain that
// follows the road (see scene.hpp).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "gilnav/core/error.hpp"
#include "gilnav/sim/scene.hpp"
#include "route_geometry.hpp"
#include "sim_random.hpp"

namespace gilnav {
namespace {

using sim_random::uniform;
using sim_random::uniform01;
using route_geometry::oriented_aabb;
using route_geometry::Polyline;
using route_geometry::RouteIndex;


void require(bool ok, const char* name, const char* rule) {
  if (!ok) throw OptionError(name, std::string("SceneOptions.") + name + " " + rule);
}

}  // namespace

void validate(const SceneOptions& o) {
  require(o.street_width_m > 0.0 && std::isfinite(o.street_width_m), "street_width_m", "must be > 0");
  require(std::isfinite(o.ground_z_m), "ground_z_m", "must be finite");
  require(o.building_length_min_m > 0.0, "building_length_min_m", "must be > 0");
  require(o.building_length_max_m >= o.building_length_min_m, "building_length_max_m", "must be >= building_length_min_m");
  require(o.building_depth_min_m > 0.0, "building_depth_min_m", "must be > 0");
  require(o.building_depth_max_m >= o.building_depth_min_m, "building_depth_max_m", "must be >= building_depth_min_m");
  require(o.gap_min_m >= 0.0, "gap_min_m", "must be >= 0");
  require(o.gap_max_m >= o.gap_min_m, "gap_max_m", "must be >= gap_min_m");
  if (o.height_min_m >= 0.0 || o.height_max_m >= 0.0) {
    require(o.height_min_m > 0.0, "height_min_m", "must be > 0 (or both heights negative for the preset)");
    require(o.height_max_m >= o.height_min_m, "height_max_m", "must be >= height_min_m");
  }
  require(o.building_probability <= 1.0, "building_probability", "must be <= 1 (negative for the preset)");
  require(o.street_segment_length_m >= 0.0 && std::isfinite(o.street_segment_length_m), "street_segment_length_m",
          "must be >= 0 (0 = off)");
  require(o.street_height_factor_min > 0.0 && std::isfinite(o.street_height_factor_min), "street_height_factor_min",
          "must be > 0");
  require(o.street_height_factor_max >= o.street_height_factor_min && std::isfinite(o.street_height_factor_max),
          "street_height_factor_max", "must be >= street_height_factor_min");
  require(o.pole_spacing_m >= 0.0, "pole_spacing_m", "must be >= 0");
  require(o.pole_radius_m > 0.0, "pole_radius_m", "must be > 0");
  require(o.pole_height_m > 0.0, "pole_height_m", "must be > 0");
  require(o.tree_probability >= 0.0 && o.tree_probability <= 1.0, "tree_probability", "must be in [0, 1]");
  require(o.kerb_offset_m >= 0.0 && o.kerb_offset_m < o.street_width_m / 2, "kerb_offset_m",
          "must be in [0, street_width_m / 2)");
  if (o.tunnel) {
    require(o.tunnel_s1_m > o.tunnel_s0_m && o.tunnel_s0_m >= 0.0, "tunnel_s1_m", "must be > tunnel_s0_m >= 0");
    require(o.tunnel_height_m > 0.0, "tunnel_height_m", "must be > 0");
    require(o.tunnel_wall_m > 0.0, "tunnel_wall_m", "must be > 0");
  }
  if (o.overpass) {
    require(o.overpass_s_m >= 0.0, "overpass_s_m", "must be >= 0");
    require(o.overpass_width_m > 0.0, "overpass_width_m", "must be > 0");
    require(o.overpass_clearance_m > 0.0, "overpass_clearance_m", "must be > 0");
    require(o.overpass_deck_m > 0.0, "overpass_deck_m", "must be > 0");
  }
  require(o.grid_cell_m > 0.0, "grid_cell_m", "must be > 0");
  require(o.terrain_cell_m > 0.0 && std::isfinite(o.terrain_cell_m), "terrain_cell_m", "must be > 0");
  require(o.terrain_margin_m >= 0.0 && std::isfinite(o.terrain_margin_m), "terrain_margin_m", "must be >= 0");
  require(o.terrain_footing_m >= 0.0 && std::isfinite(o.terrain_footing_m), "terrain_footing_m", "must be >= 0");
  // Street life: negative = the preset; otherwise within range.
  auto preset_or = [&](double v, double hi, const char* name, const char* rule) {
    require(std::isfinite(v) && v <= hi, name, rule);
  };
  preset_or(o.sidewalk_width_m, 0.35 * o.street_width_m / 2, "sidewalk_width_m", "must be <= 0.35 x street_width_m / 2 (negative for the preset)");
  require(o.lane_width_m >= 2.5 && o.lane_width_m <= 5.0, "lane_width_m", "must be in [2.5, 5]");
  require(o.ego_clearance_m >= 1.0 && std::isfinite(o.ego_clearance_m), "ego_clearance_m", "must be >= 1");
  preset_or(o.frontage_fill_probability, 1.0, "frontage_fill_probability", "must be <= 1 (negative for the preset)");
  require(o.frontage_height_min_m > 0.0, "frontage_height_min_m", "must be > 0");
  require(o.frontage_height_max_m >= o.frontage_height_min_m && std::isfinite(o.frontage_height_max_m),
          "frontage_height_max_m", "must be >= frontage_height_min_m");
  require(o.frontage_depth_m > 0.0 && std::isfinite(o.frontage_depth_m), "frontage_depth_m", "must be > 0");
  preset_or(o.parked_vehicles_per_100m, 20.0, "parked_vehicles_per_100m", "must be <= 20 (negative for the preset)");
  preset_or(o.moving_vehicles_per_100m, 15.0, "moving_vehicles_per_100m", "must be <= 15 (negative for the preset)");
  preset_or(o.bus_fraction, 1.0, "bus_fraction", "must be <= 1 (negative for the preset)");
  require(o.vehicle_speed_min_m_s >= 0.0, "vehicle_speed_min_m_s", "must be >= 0");
  require(o.vehicle_speed_max_m_s >= o.vehicle_speed_min_m_s && o.vehicle_speed_max_m_s <= 40.0,
          "vehicle_speed_max_m_s", "must be in [vehicle_speed_min_m_s, 40]");
  preset_or(o.pedestrians_per_100m, 100.0, "pedestrians_per_100m", "must be <= 100 (negative for the preset)");
  preset_or(o.furniture_per_100m, 50.0, "furniture_per_100m", "must be <= 50 (negative for the preset)");
  preset_or(o.railing_fraction, 1.0, "railing_fraction", "must be <= 1 (negative for the preset)");
  preset_or(o.signboards_per_100m, 50.0, "signboards_per_100m", "must be <= 50 (negative for the preset)");
  preset_or(o.lead_vehicle_probability, 1.0, "lead_vehicle_probability", "must be <= 1 (negative for the preset)");
  preset_or(o.follower_vehicle_probability, 1.0, "follower_vehicle_probability", "must be <= 1 (negative for the preset)");
  require(o.tree_canopy_radius_m >= 0.0 && o.tree_canopy_radius_m <= 6.0, "tree_canopy_radius_m", "must be in [0, 6]");
}

Scene generate_scene(const std::vector<Eigen::Vector2d>& route_en_m, const SceneOptions& opt) {
  return generate_scene(route_en_m, opt, {});
}

Scene generate_scene(const std::vector<Eigen::Vector2d>& route_en_m, const SceneOptions& opt,
                     const std::vector<Eigen::Vector3d>& road_centre_enu_m) {
  validate(opt);
  Polyline r;
  for (const auto& q : route_en_m) {
    if (!q.allFinite()) throw Error("generate_scene: route point is not finite");
    if (!r.p.empty() && (q - r.p.back()).norm() < 1e-6) continue;
    r.s.push_back(r.p.empty() ? 0.0 : r.s.back() + (q - r.p.back()).norm());
    r.p.push_back(q);
  }
  if (r.p.size() < 2) throw Error("generate_scene: the route needs at least two distinct points");

  double hmin = opt.height_min_m, hmax = opt.height_max_m, prob = opt.building_probability;
  const double preset[3][3] = {{3.0, 8.0, 0.15}, {6.0, 15.0, 0.8}, {30.0, 150.0, 0.95}};
  const auto& pr = preset[static_cast<int>(opt.density)];
  if (hmin < 0.0) {
    hmin = pr[0];
    hmax = pr[1];
  }
  if (prob < 0.0) prob = pr[2];

  std::mt19937_64 rng(opt.seed);
  Scene scene(opt.ground_z_m, opt.grid_cell_m);
  const double half_w = opt.street_width_m / 2.0, g = opt.ground_z_m;
  bool hilly = false;
  for (const auto& q : road_centre_enu_m) {
    if (!q.allFinite()) throw Error("generate_scene: road centre line point is not finite");
    hilly = hilly || std::abs(q.z()) > 1e-9;
  }
  if (hilly)
    scene.set_terrain(road_following_terrain(road_centre_enu_m, g, opt.terrain_cell_m, opt.terrain_margin_m));
  const Terrain* ter = scene.terrain();
  // Where objects stand: the bottom at the lowest ground under the footprint (minus the footing), the
  // height from the ground at the centre. Flat: exactly ground_z_m, as without a terrain.
  auto base_low = [&](const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
    return ter ? ter->height_range(lo, hi).first - opt.terrain_footing_m : g;
  };
  auto base_at = [&](const Eigen::Vector2d& c) { return ter ? ter->height(c) : g; };
  auto in_tunnel = [&](double s0, double s1) { return opt.tunnel && s1 >= opt.tunnel_s0_m && s0 <= opt.tunnel_s1_m; };
  // Height factor of the street piece at arc length x: counter-based (piece index hashed with the seed),
  // so the lots' own draws from rng stay those of the scene without it.
  auto street_factor = [&](double x) {
    if (!(opt.street_segment_length_m > 0.0)) return 1.0;
    const auto k = static_cast<std::uint64_t>(std::max(0.0, std::floor(x / opt.street_segment_length_m)));
    const double u = sim_random::u01(sim_random::mix64(sim_random::mix64(opt.seed ^ 0x5f3759df57ee7d3aULL) + k));
    return opt.street_height_factor_min + (opt.street_height_factor_max - opt.street_height_factor_min) * u;
  };

  // Exact below the distances the tests below compare with: half the street width (buildings) and the
  // pole line's offset.
  const RouteIndex near_route(r, std::max(half_w, half_w - opt.kerb_offset_m));

  // Buildings, each side walked separately along the whole route.
  for (int side = -1; side <= 1; side += 2) {
    double s = uniform(rng, 0.0, opt.gap_max_m);
    while (s < r.length()) {
      const double len = uniform(rng, opt.building_length_min_m, opt.building_length_max_m);
      const double depth = uniform(rng, opt.building_depth_min_m, opt.building_depth_max_m);
      const double height = uniform(rng, hmin, hmax) * street_factor(s + len / 2);
      const bool present = uniform01(rng) < prob;
      const double gap = uniform(rng, opt.gap_min_m, opt.gap_max_m);
      Eigen::Vector2d c, t;
      r.at(s + len / 2, c, t);
      const Eigen::Vector2d n = side * Eigen::Vector2d(-t.y(), t.x());  // side -1: right, +1: left
      // Footprint half sizes: length along the dominant axis of the tangent.
      const bool x_major = std::abs(t.x()) >= std::abs(t.y());
      const Eigen::Vector2d h = x_major ? Eigen::Vector2d(len / 2, depth / 2) : Eigen::Vector2d(depth / 2, len / 2);
      const double support = h.x() * std::abs(n.x()) + h.y() * std::abs(n.y());
      const Eigen::Vector2d centre = c + (half_w + support + 1e-3) * n;
      const Eigen::Vector2d lo = centre - h, hi = centre + h;
      const double along = 2.0 * (h.x() * std::abs(t.x()) + h.y() * std::abs(t.y()));
      if (present && !in_tunnel(s, s + along) && near_route.rect_distance(lo, hi) >= half_w)
        scene.add_box({Eigen::Vector3d(lo.x(), lo.y(), base_low(lo, hi)),
                       Eigen::Vector3d(hi.x(), hi.y(), base_at(centre) + height), SurfaceKind::Building});
      s += along + gap;
    }
  }

  // Poles on both sides, a tree between two poles with tree_probability.
  if (opt.pole_spacing_m > 0.0) {
    const double off = half_w - opt.kerb_offset_m;
    for (int side = -1; side <= 1; side += 2) {
      for (double s = opt.pole_spacing_m / 2; s < r.length(); s += opt.pole_spacing_m) {
        const bool tree = uniform01(rng) < opt.tree_probability;
        const double tr = uniform(rng, 0.3, 0.6), th = uniform(rng, 4.0, 10.0);
        for (int k = 0; k < 2; ++k) {
          const double sk = s + k * opt.pole_spacing_m / 2;
          if (k == 1 && !tree) continue;
          if (sk >= r.length() || in_tunnel(sk - 1.0, sk + 1.0)) continue;
          Eigen::Vector2d c, t;
          r.at(sk, c, t);
          const Eigen::Vector2d q = c + side * off * Eigen::Vector2d(-t.y(), t.x());
          const double rad = k == 0 ? opt.pole_radius_m : tr;
          if (near_route.point_distance(q) < off - 1e-6) continue;  // would stand in the street at a corner
          const Eigen::Vector2d rr = Eigen::Vector2d::Constant(rad);
          scene.add_cylinder({q, rad, base_low(q - rr, q + rr), base_at(q) + (k == 0 ? opt.pole_height_m : th),
                              k == 0 ? SurfaceKind::Pole : SurfaceKind::Tree});
        }
      }
    }
  }

  // Tunnel: walls at +-half_w and a roof, as axis-aligned boxes over pieces of <= 2 m (one per leg piece
  // when the leg is axis-aligned; on a terrain, one per 5 cm of road height change).
  if (opt.tunnel) {
    const double s1 = std::min(opt.tunnel_s1_m, r.length()), wall = opt.tunnel_wall_m;
    for (size_t i = 1; i < r.p.size(); ++i) {
      const double a = std::max(opt.tunnel_s0_m, r.s[i - 1]), b = std::min(s1, r.s[i]);
      if (b <= a) continue;
      const Eigen::Vector2d t = (r.p[i] - r.p[i - 1]).normalized();
      const bool axis = std::abs(t.x()) < 1e-12 || std::abs(t.y()) < 1e-12;
      // Pieces [x_k, x_k+1] along the leg: one on an axis-aligned leg, <= 2 m on a diagonal one; on a
      // terrain an axis-aligned leg is cut wherever the road has risen or fallen 5 cm since the last cut
      // (a level stretch stays one piece, a grade becomes a staircase of <= 5 cm steps).
      std::vector<std::pair<double, double>> piece;  // (centre offset from a, half length)
      if (ter && axis) {
        auto z_at = [&](double x) { return ter->height(r.p[i - 1] + (x - r.s[i - 1]) * t); };
        double x0 = a, z0 = z_at(a);
        for (double x = a + 0.5; x < b; x += 0.5)
          if (std::abs(z_at(x) - z0) > 0.05) {
            piece.emplace_back(0.5 * (x0 + x) - a, 0.5 * (x - x0));
            x0 = x;
            z0 = z_at(x);
          }
        piece.emplace_back(0.5 * (x0 + b) - a, 0.5 * (b - x0));
      } else {
        const int pieces = axis ? 1 : static_cast<int>(std::ceil((b - a) / 2.0));
        const double step = (b - a) / pieces;
        for (int k = 0; k < pieces; ++k) piece.emplace_back((k + 0.5) * step, step / 2);
      }
      const Eigen::Vector2d n(-t.y(), t.x());
      for (const auto& [mid, half] : piece) {
        const Eigen::Vector2d c = r.p[i - 1] + (a - r.s[i - 1] + mid) * t;
        Eigen::Vector2d lo, hi;
        const double roof = base_at(c) + opt.tunnel_height_m;
        for (int side = -1; side <= 1; side += 2) {
          oriented_aabb(c + side * (half_w + wall / 2) * n, t, half, wall / 2, lo, hi);
          scene.add_box({Eigen::Vector3d(lo.x(), lo.y(), base_low(lo, hi)), Eigen::Vector3d(hi.x(), hi.y(), roof),
                         SurfaceKind::Tunnel});
        }
        oriented_aabb(c, t, half, half_w + wall, lo, hi);
        scene.add_box({Eigen::Vector3d(lo.x(), lo.y(), roof), Eigen::Vector3d(hi.x(), hi.y(), roof + wall),
                       SurfaceKind::Tunnel});
      }
    }
  }

  // Overpass: a deck across the route at overpass_s_m, reaching a street width beyond each facade line.
  if (opt.overpass) {
    Eigen::Vector2d c, t, lo, hi;
    r.at(opt.overpass_s_m, c, t);
    oriented_aabb(c, t, opt.overpass_width_m / 2, 1.5 * opt.street_width_m, lo, hi);
    const double deck = base_at(c) + opt.overpass_clearance_m;
    scene.add_box({Eigen::Vector3d(lo.x(), lo.y(), deck), Eigen::Vector3d(hi.x(), hi.y(), deck + opt.overpass_deck_m),
                   SurfaceKind::Overpass});
  }
  scene.build_index();
  return scene;
}

}  // namespace gilnav
