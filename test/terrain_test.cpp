#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gilnav/core/error.hpp"
#include "gilnav/sim/scene.hpp"
#include "gilnav/sim/terrain.hpp"
#include "gilnav/sim/trajectory_generator.hpp"

using namespace gilnav;

namespace {

double u01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

// A ramp z = 0.1 x (planar: every bilinear patch is exact) over [-50, 50]^2, 2 m cells.
Terrain ramp() {
  return Terrain::sample({-50.0, -50.0}, {50.0, 50.0}, 2.0, [](double x, double) { return 0.1 * x; });
}

// A smooth hill: 6 m high Gaussian of 20 m sigma at the origin, over [-100, 100]^2, 2 m cells.
double hill_fn(double x, double y) { return 6.0 * std::exp(-(x * x + y * y) / (2.0 * 400.0)); }
Terrain hill() { return Terrain::sample({-100.0, -100.0}, {100.0, 100.0}, 2.0, hill_fn); }

// A route with a -3 m and a +3 m hill on its straights, at cruise speed most of the time.
TrajectoryOptions hilly_route() {
  TrajectoryOptions o = demo_trajectory_options();
  o.stops.clear();
  o.hills = {{20.0, 100.0, -3.0}, {200.0, 60.0, 3.0}, {330.0, 80.0, 3.0}};
  return o;
}

}  // namespace

TEST(Terrain, BilinearHeightGradientAndRange) {
  // Nodes 0, 1, 2, 4 on the unit square: H = u + 2 v + u v.
  const Terrain t({0.0, 0.0}, 1.0, 2, 2, {0.0, 1.0, 2.0, 4.0});
  EXPECT_DOUBLE_EQ(t.height(0.5, 0.5), 0.5 + 1.0 + 0.25);
  EXPECT_DOUBLE_EQ(t.height(1.0, 1.0), 4.0);
  EXPECT_TRUE(t.gradient(0.25, 0.5).isApprox(Eigen::Vector2d(1.5, 2.25)));
  // Beyond the grid the edge continues.
  EXPECT_DOUBLE_EQ(t.height(-5.0, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(t.height(7.0, 9.0), 4.0);
  EXPECT_TRUE(t.gradient(-5.0, 0.5).isApprox(Eigen::Vector2d(0.0, 2.0)));
  const auto r = t.height_range({0.25, 0.25}, {0.5, 0.75});
  EXPECT_DOUBLE_EQ(r.first, t.height(0.25, 0.25));
  EXPECT_DOUBLE_EQ(r.second, t.height(0.5, 0.75));
  EXPECT_THROW(Terrain({0.0, 0.0}, 1.0, 1, 2, {0.0, 1.0}), Error);
  EXPECT_THROW(Terrain({0.0, 0.0}, 0.0, 2, 2, {0.0, 1.0, 2.0, 3.0}), Error);
}

TEST(Terrain, RampHandComputed) {
  const Terrain t = ramp();
  // Straight down from (10, 0, 5): the ground is at z = 1.
  auto h = t.intersect({10.0, 0.0, 5.0}, {0.0, 0.0, -1.0}, 100.0);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 4.0, 1e-12);
  EXPECT_TRUE(h->normal.isApprox(Eigen::Vector3d(-0.1, 0.0, 1.0).normalized(), 1e-12));
  // Horizontal towards +x from (0, 3, 2): 0.1 x = 2 at x = 20.
  h = t.intersect({0.0, 3.0, 2.0}, {1.0, 0.0, 0.0}, 100.0);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 20.0, 1e-9);
  // Oblique (unit direction (0.6, 0, -0.8)) from (-20, 7.3, 1): 1 - 0.8 t = 0.1 (-20 + 0.6 t) -> t = 3 / 0.86.
  h = t.intersect({-20.0, 7.3, 1.0}, {0.6, 0.0, -0.8}, 100.0);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 3.0 / 0.86, 1e-12);
  EXPECT_FALSE(t.intersect({-20.0, 7.3, 1.0}, {0.6, 0.0, -0.8}, 3.0));  // range too short
  // Parallel to the slope 1 m above it: never.
  EXPECT_FALSE(t.intersect({-40.0, 0.0, -3.0}, Eigen::Vector3d(1.0, 0.0, 0.1).normalized(), 1000.0));
  // Past the grid (x > 50) the ground continues at z = 5: hit at x = 60 going down at 45 deg from z = 15.
  h = t.intersect({50.0, 0.0, 15.0}, Eigen::Vector3d(1.0, 0.0, -1.0).normalized(), 100.0);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 10.0 * std::sqrt(2.0), 1e-9);
  EXPECT_TRUE(h->normal.isApprox(Eigen::Vector3d::UnitZ()));  // the edge continues flat
  // From below (inside the solid) or on the surface: no hit, as for the scene's other solids.
  EXPECT_FALSE(t.intersect({10.0, 0.0, 0.5}, {0.0, 0.0, 1.0}, 100.0));
  EXPECT_FALSE(t.intersect({10.0, 0.0, 0.5}, {0.0, 0.0, -1.0}, 100.0));
  EXPECT_FALSE(t.intersect({10.0, 0.0, 1.0}, {0.0, 0.0, -1.0}, 100.0));
  // Standing 1e-10 above it: the ground it stands on is within 1e-9 and ignored (like the flat plane).
  EXPECT_FALSE(t.intersect({10.0, 0.0, 1.0 + 1e-10}, {0.0, 0.0, -1.0}, 100.0));
  EXPECT_TRUE(t.intersect({10.0, 0.0, 1.0 + 1e-6}, {0.0, 0.0, -1.0}, 100.0));
}

TEST(Terrain, HillAgainstFineMarchingAndBruteForce) {
  const Terrain t = hill();
  EXPECT_NEAR(t.max_height(), 6.0, 1e-12);
  std::mt19937_64 g(5);
  int hits = 0;
  for (int k = 0; k < 1500; ++k) {
    const Eigen::Vector3d o(-150.0 + 300.0 * u01(g), -150.0 + 300.0 * u01(g), 0.2 + 10.0 * u01(g));
    const Eigen::Vector3d d = Eigen::Vector3d(u01(g) - 0.5, u01(g) - 0.5, 0.3 * (u01(g) - 0.7)).normalized();
    const auto a = t.intersect(o, d, 300.0), b = t.intersect_brute_force(o, d, 300.0);
    ASSERT_EQ(a.has_value(), b.has_value()) << k;
    if (o.z() <= t.height(o.x(), o.y())) {
      EXPECT_FALSE(a) << k;
      continue;
    }
    // Independent check by marching in 2 cm steps: above the ground before the hit, on it at the hit.
    const double end = a ? a->t : 300.0;
    for (double s = 0.0; s < end - 0.02; s += 0.02) {
      const Eigen::Vector3d p = o + s * d;
      ASSERT_GT(p.z(), t.height(p.x(), p.y()) - 1e-9) << k << " s " << s;
    }
    if (!a) continue;
    ++hits;
    EXPECT_NEAR(a->t, b->t, 1e-9) << k;
    const Eigen::Vector3d p = o + a->t * d;
    EXPECT_NEAR(p.z(), t.height(p.x(), p.y()), 1e-9) << k;
    EXPECT_TRUE(a->normal.isApprox(t.normal(p.x(), p.y()), 1e-6)) << k;
    EXPECT_LT(t.distance(p), 1e-9);
  }
  EXPECT_GT(hits, 700);
  // The top of the hill, hand computed: straight down onto the node at the summit.
  const auto top = t.intersect({0.0, 0.0, 10.0}, {0.0, 0.0, -1.0}, 100.0);
  ASSERT_TRUE(top);
  EXPECT_NEAR(top->t, 4.0, 1e-12);
}

TEST(Terrain, DistanceToSurface) {
  const Terrain t = ramp();
  // Distance to the plane z = 0.1 x: |z - 0.1 x| / sqrt(1.01).
  EXPECT_NEAR(t.distance({10.0, 3.0, 2.0}), 1.0 / std::sqrt(1.01), 1e-9);
  EXPECT_NEAR(t.distance({-10.0, 3.0, -2.0}), 1.0 / std::sqrt(1.01), 1e-9);
  EXPECT_EQ(t.distance({10.0, 3.0, 1.0}), 0.0);
  const Terrain h = hill();
  // Never more than the vertical distance; close to the brute-force nearest sample.
  const Eigen::Vector3d p(15.0, 4.0, 7.0);
  double best = 1e9;
  for (double x = 5.0; x <= 25.0; x += 0.02)
    for (double y = -6.0; y <= 14.0; y += 0.02) best = std::min(best, (p - Eigen::Vector3d(x, y, h.height(x, y))).norm());
  EXPECT_LE(h.distance(p), std::abs(p.z() - h.height(p.x(), p.y())));
  EXPECT_NEAR(h.distance(p), best, 2e-3);
}

TEST(Terrain, RoadFollowingTerrainKeepsTheImuAboveTheGroundAllAlongTheDrive) {
  const TrajectoryGenerator traj(hilly_route());
  const auto road = traj.road_centre_line();
  ASSERT_GT(road.size(), 500u);
  EXPECT_NEAR(road.back().z(), 3.0, 1e-12);
  const double g = -0.5;
  const Terrain t = road_following_terrain(road, g);
  double worst = 0.0;
  for (double s = 0.0; s <= traj.duration_s(); s += 0.05) {
    const Truth tr = traj.sample(s);
    worst = std::max(worst, std::abs(tr.p_enu0.z() - t.height(tr.p_enu0.x(), tr.p_enu0.y()) + g));
  }
  RecordProperty("imu_height_error_m", std::to_string(worst));
  EXPECT_LT(worst, 1e-2);  // bilinear 2 m cells on the 3 m / 60 m ramp: ~4 mm
  // Beside the road the terrain keeps the road's height (a plateau sideways).
  const Eigen::Vector2d c = traj.centre_en_m(60.0);
  EXPECT_NEAR(t.height(c.x() + 30.0, c.y()), g + traj.road_height_m(60.0), 1e-3);
  EXPECT_THROW(road_following_terrain({road[0]}, g), Error);
}

TEST(Terrain, SceneWithTerrainGridMatchesBruteForce) {
  const TrajectoryGenerator traj(hilly_route());
  SceneOptions o;
  o.density = CityDensity::Suburban;
  o.seed = 9;
  o.overpass = true;
  o.overpass_s_m = 250.0;
  const Scene s = generate_scene(traj.options().waypoints_en_m, o, traj.road_centre_line());
  ASSERT_NE(s.terrain(), nullptr);
  std::mt19937_64 g(3);
  auto u = [&](double a, double b) { return a + (b - a) * u01(g); };
  int hits = 0, ground = 0;
  for (int k = 0; k < 20000; ++k) {
    const Eigen::Vector3d o3(u(-50, 250), u(-50, 470), u(-4, 30));
    const Eigen::Vector3d d(u(-1, 1), u(-1, 1), u(-1, 0.5));
    if (d.norm() < 1e-3) continue;
    const auto a = s.cast(o3, d, 300.0), b = s.cast_brute_force(o3, d, 300.0);
    ASSERT_EQ(a.has_value(), b.has_value()) << k;
    if (!a) continue;
    ++hits;
    ground += a->object_id == Scene::kGroundId;
    EXPECT_NEAR(a->range_m, b->range_m, 1e-9) << k;
    EXPECT_EQ(a->object_id, b->object_id) << k;
    EXPECT_LT(s.distance_to_surface(a->point), 1e-7) << k;
    if (a->object_id == Scene::kGroundId) {
      EXPECT_NEAR(a->point.z(), s.ground_height_m(a->point.x(), a->point.y()), 1e-9) << k;
      EXPECT_GT(a->normal.z(), 0.0) << k;  // steep only at the one-cell steps between streets
    }
  }
  EXPECT_GT(hits, 10000);
  EXPECT_GT(ground, 3000);
  // A segment into the ground is blocked by it; one above it is not.
  const Eigen::Vector2d c = traj.centre_en_m(300.0);
  const double z = s.ground_height_m(c.x(), c.y());
  EXPECT_FALSE(s.line_of_sight({c.x(), c.y() - 5.0, z + 0.5}, {c.x(), c.y() + 5.0, z - 0.5}));
  EXPECT_TRUE(s.line_of_sight({c.x(), c.y() - 5.0, z + 0.5}, {c.x(), c.y() + 5.0, z + 0.5}));
}

TEST(Terrain, ObjectsStandOnTheTerrainAndSeedsAreDeterministic) {
  const TrajectoryGenerator traj(hilly_route());
  const auto road = traj.road_centre_line();
  SceneOptions o;
  o.seed = 21;
  o.tunnel = true;
  o.tunnel_s0_m = 30.0;
  o.tunnel_s1_m = 110.0;  // on the -3 m hill
  const Scene flat = generate_scene(traj.options().waypoints_en_m, o);
  const Scene a = generate_scene(traj.options().waypoints_en_m, o, road);
  const Scene b = generate_scene(traj.options().waypoints_en_m, o, road);
  ASSERT_NE(a.terrain(), nullptr);
  EXPECT_EQ(a.terrain()->heights(), b.terrain()->heights());
  ASSERT_EQ(a.boxes().size(), b.boxes().size());
  for (size_t i = 0; i < a.boxes().size(); ++i) {
    EXPECT_EQ(a.boxes()[i].lo, b.boxes()[i].lo);
    EXPECT_EQ(a.boxes()[i].hi, b.boxes()[i].hi);
  }
  ASSERT_EQ(a.cylinders().size(), b.cylinders().size());
  // The same draws as the flat city, standing on the terrain.
  int buildings = 0;
  for (size_t i = 0; i < flat.boxes().size() && flat.boxes()[i].kind == SurfaceKind::Building; ++i) {
    const SceneBox &f = flat.boxes()[i], &h = a.boxes()[i];
    ASSERT_EQ(h.kind, SurfaceKind::Building);
    EXPECT_EQ(f.lo.head<2>(), h.lo.head<2>());
    EXPECT_EQ(f.hi.head<2>(), h.hi.head<2>());
    const Eigen::Vector2d c = 0.5 * (h.lo + h.hi).head<2>();
    EXPECT_NEAR(h.hi.z() - a.ground_height_m(c.x(), c.y()), f.hi.z() - o.ground_z_m, 0.01) << i;
    for (double x = h.lo.x(); x <= h.hi.x(); x += 0.5)
      for (double y = h.lo.y(); y <= h.hi.y(); y += 0.5) ASSERT_LE(h.lo.z(), a.ground_height_m(x, y)) << i;
    ++buildings;
  }
  EXPECT_GT(buildings, 20);
  ASSERT_EQ(flat.cylinders().size(), a.cylinders().size());
  for (size_t i = 0; i < a.cylinders().size(); ++i) {
    const SceneCylinder &f = flat.cylinders()[i], &h = a.cylinders()[i];
    const double z = a.ground_height_m(h.centre_m.x(), h.centre_m.y());
    EXPECT_NEAR(h.z1_m - z, f.z1_m - f.z0_m, 0.01) << i;
    EXPECT_LE(h.z0_m, z - o.terrain_footing_m + 0.01) << i;
  }
  // In the tunnel on the hill: the roof tunnel_height_m above the road, the walls half a street away.
  for (const double s : {40.0, 70.0, 100.0}) {
    const Eigen::Vector2d c = traj.centre_en_m(s);
    const double z = a.ground_height_m(c.x(), c.y());
    const auto up = a.cast({c.x(), c.y(), z + 1.0}, {0.0, 0.0, 1.0}, 100.0);
    ASSERT_TRUE(up) << s;
    EXPECT_EQ(up->kind, SurfaceKind::Tunnel);
    EXPECT_NEAR(up->point.z() - z, o.tunnel_height_m, 0.15) << s;  // 2 m staircase pieces on the grade
    const auto side = a.cast({c.x(), c.y(), z + 1.0}, {1.0, 0.0, 0.0}, 100.0);
    ASSERT_TRUE(side) << s;
    EXPECT_NEAR(side->range_m, o.street_width_m / 2, 1e-6) << s;
  }
  // No hills: the flat plane, exactly the first overload's scene.
  TrajectoryOptions level = hilly_route();
  level.hills.clear();
  const TrajectoryGenerator lt(level);
  const Scene l = generate_scene(level.waypoints_en_m, o, lt.road_centre_line());
  EXPECT_EQ(l.terrain(), nullptr);
  ASSERT_EQ(l.boxes().size(), flat.boxes().size());
  for (size_t i = 0; i < l.boxes().size(); ++i) EXPECT_EQ(l.boxes()[i].hi, flat.boxes()[i].hi);
}
