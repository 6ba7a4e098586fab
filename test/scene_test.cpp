#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gilnav/core/error.hpp"
#include "gilnav/sim/scene.hpp"

using namespace gilnav;

namespace {

Scene simple_scene() {
  Scene s(0.0, 5.0);
  s.add_box({Eigen::Vector3d(10, -5, 0), Eigen::Vector3d(20, 5, 30), SurfaceKind::Building});
  s.add_cylinder({Eigen::Vector2d(0, 10), 0.5, 0.0, 8.0, SurfaceKind::Pole});
  s.build_index();
  return s;
}

const std::vector<Eigen::Vector2d> kRoute = {{0.0, 0.0}, {0.0, 160.0}, {200.0, 160.0}, {200.0, 420.0}};

}  // namespace

TEST(Scene, BoxHitHandComputed) {
  const Scene s = simple_scene();
  auto h = s.cast(Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(1, 0, 0), 100.0);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range_m, 10.0, 1e-12);
  EXPECT_TRUE(h->normal.isApprox(Eigen::Vector3d(-1, 0, 0)));
  EXPECT_EQ(h->object_id, 0);
  EXPECT_EQ(h->kind, SurfaceKind::Building);
  // Oblique: direction (1, 0.3, 0.4) normalised, enters x = 10 at t = 10 |d| / dx.
  const Eigen::Vector3d d(1, 0.3, 0.4);
  h = s.cast(Eigen::Vector3d(0, 0, 2), d, 100.0);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range_m, 10.0 * d.norm(), 1e-12);
  EXPECT_TRUE(h->point.isApprox(Eigen::Vector3d(10, 3, 6)));
  // Roof from above.
  h = s.cast(Eigen::Vector3d(15, 0, 40), Eigen::Vector3d(0, 0, -1), 100.0);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range_m, 10.0, 1e-12);
  EXPECT_TRUE(h->normal.isApprox(Eigen::Vector3d(0, 0, 1)));
  // Max range shorter than the box: no hit.
  EXPECT_FALSE(s.cast(Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(1, 0, 0), 9.9));
}

TEST(Scene, CylinderAndGroundHitHandComputed) {
  const Scene s = simple_scene();
  auto h = s.cast(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 1, 0), 100.0);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range_m, 9.5, 1e-12);
  EXPECT_TRUE(h->normal.isApprox(Eigen::Vector3d(0, -1, 0)));
  EXPECT_EQ(h->object_id, Scene::kCylinderIdBase);
  // Off-centre: x = 0.3 hits at y = 10 - sqrt(0.25 - 0.09) = 9.6.
  h = s.cast(Eigen::Vector3d(0.3, 0, 1), Eigen::Vector3d(0, 1, 0), 100.0);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range_m, 9.6, 1e-12);
  EXPECT_TRUE(h->normal.isApprox(Eigen::Vector3d(0.6, -0.8, 0)));
  // Top cap.
  h = s.cast(Eigen::Vector3d(0.1, 10, 12), Eigen::Vector3d(0, 0, -1), 100.0);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range_m, 4.0, 1e-12);
  // Ground at 45 deg from 2 m height.
  h = s.cast(Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(-1, 0, -1), 100.0);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range_m, 2.0 * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(h->object_id, Scene::kGroundId);
  EXPECT_TRUE(h->point.isApprox(Eigen::Vector3d(-2, 0, 0)));
  // Sky.
  EXPECT_FALSE(s.cast(Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(-1, 0, 0.1), 1000.0));
}

TEST(Scene, LineOfSightAndReflection) {
  const Scene s = simple_scene();
  EXPECT_FALSE(s.line_of_sight(Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(30, 0, 2)));
  EXPECT_TRUE(s.line_of_sight(Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(9, 0, 2)));
  EXPECT_TRUE(s.line_of_sight(Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(20, 0, 80)));  // passes x = 10 at z = 41
  // Satellite to the west, low: its signal reflects off the facade x = 10 back to the receiver at the origin.
  const Eigen::Vector3d sat = Eigen::Vector3d(-1, 0, 0.5).normalized();
  const auto r = s.reflection(Eigen::Vector3d(0, 0, 2), sat);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->point.x(), 10.0, 1e-9);
  EXPECT_NEAR(r->point.z(), 2.0 + 10.0 * 0.5, 1e-9);  // image at x = 20, climbing 0.5 per metre
  EXPECT_NEAR(r->extra_path_m, std::sqrt(125.0) + 7.5 / std::sqrt(1.25), 1e-9);  // |P - R| - (P - R).s
}

TEST(Scene, GridMatchesBruteForce) {
  SceneOptions o;
  o.density = CityDensity::DenseHighRise;
  o.seed = 7;
  o.overpass = true;
  o.overpass_s_m = 80.0;
  const Scene s = generate_scene(kRoute, o);
  ASSERT_GT(s.boxes().size(), 20u);
  std::mt19937_64 g(3);
  auto u = [&](double a, double b) { return a + (b - a) * static_cast<double>(g() >> 11) * 0x1.0p-53; };
  int hits = 0;
  for (int k = 0; k < 20000; ++k) {
    const Eigen::Vector3d o3(u(-50, 250), u(-50, 470), u(0, 60));
    const Eigen::Vector3d d(u(-1, 1), u(-1, 1), u(-1, 1));
    if (d.norm() < 1e-3) continue;
    const auto a = s.cast(o3, d, 300.0), b = s.cast_brute_force(o3, d, 300.0);
    ASSERT_EQ(a.has_value(), b.has_value()) << k;
    if (!a) continue;
    ++hits;
    EXPECT_NEAR(a->range_m, b->range_m, 1e-9) << k;
    EXPECT_EQ(a->object_id, b->object_id) << k;
  }
  EXPECT_GT(hits, 10000);
}

TEST(Scene, DeterministicForSeedAndStreetKeptClear) {
  SceneOptions o;
  o.seed = 42;
  const Scene a = generate_scene(kRoute, o), b = generate_scene(kRoute, o);
  ASSERT_EQ(a.boxes().size(), b.boxes().size());
  for (size_t i = 0; i < a.boxes().size(); ++i) {
    EXPECT_EQ(a.boxes()[i].lo, b.boxes()[i].lo);
    EXPECT_EQ(a.boxes()[i].hi, b.boxes()[i].hi);
  }
  ASSERT_EQ(a.cylinders().size(), b.cylinders().size());
  o.seed = 43;
  const Scene c = generate_scene(kRoute, o);
  bool differ = c.boxes().size() != a.boxes().size();
  for (size_t i = 0; !differ && i < a.boxes().size(); ++i) differ = a.boxes()[i].hi != c.boxes()[i].hi;
  EXPECT_TRUE(differ);
  // Heights within the suburban preset; no building within street_width / 2 of the route legs.
  for (const auto& bx : a.boxes()) {
    EXPECT_GE(bx.hi.z() - bx.lo.z(), 6.0);
    EXPECT_LE(bx.hi.z() - bx.lo.z(), 15.0);
    for (size_t i = 1; i < kRoute.size(); ++i)
      for (double u = 0; u <= 1.0; u += 0.01) {
        const Eigen::Vector2d q = kRoute[i - 1] + u * (kRoute[i] - kRoute[i - 1]);
        const Eigen::Vector2d out = (bx.lo.head<2>() - q).cwiseMax(q - bx.hi.head<2>()).cwiseMax(0.0);
        EXPECT_GE(out.norm(), o.street_width_m / 2 - 1e-9);
      }
  }
  EXPECT_GT(a.boxes().size(), 20u);
  EXPECT_GT(a.cylinders().size(), 20u);
}

TEST(Scene, DensityPresetsAndTunnel) {
  SceneOptions o;
  o.density = CityDensity::OpenSky;
  const Scene open = generate_scene(kRoute, o);
  o.density = CityDensity::DenseHighRise;
  const Scene dense = generate_scene(kRoute, o);
  EXPECT_LT(open.boxes().size(), dense.boxes().size() / 3);
  for (const auto& b : open.boxes()) EXPECT_LE(b.hi.z() - b.lo.z(), 8.0);
  for (const auto& b : dense.boxes()) EXPECT_GE(b.hi.z() - b.lo.z(), 30.0);
  o.tunnel = true;
  o.tunnel_s0_m = 20.0;
  o.tunnel_s1_m = 120.0;
  const Scene t = generate_scene(kRoute, o);
  // Inside the tunnel the sky is closed; before it, it is open straight up.
  const auto up = t.cast(Eigen::Vector3d(0, 60, 1), Eigen::Vector3d(0, 0, 1), 100.0);
  ASSERT_TRUE(up);
  EXPECT_EQ(up->kind, SurfaceKind::Tunnel);
  EXPECT_NEAR(up->point.z(), o.ground_z_m + o.tunnel_height_m, 1e-9);
  const auto side = t.cast(Eigen::Vector3d(0, 60, 1), Eigen::Vector3d(1, 0, 0), 100.0);
  ASSERT_TRUE(side);
  EXPECT_NEAR(side->range_m, o.street_width_m / 2, 1e-9);
  EXPECT_FALSE(t.cast(Eigen::Vector3d(0, 5, 1), Eigen::Vector3d(0, 0, 1), 100.0));
}

TEST(Scene, BadParametersNamed) {
  auto msg = [](const SceneOptions& o) {
    try {
      generate_scene(kRoute, o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SceneOptions o;
  o.street_width_m = -3.0;
  EXPECT_NE(msg(o).find("street_width_m"), std::string::npos);
  o = SceneOptions();
  o.gap_max_m = 1.0;
  EXPECT_NE(msg(o).find("gap_max_m"), std::string::npos);
  o = SceneOptions();
  o.tunnel = true;
  o.tunnel_s0_m = 50.0;
  o.tunnel_s1_m = 10.0;
  EXPECT_NE(msg(o).find("tunnel_s1_m"), std::string::npos);
  o = SceneOptions();
  o.height_min_m = 10.0;
  o.height_max_m = 5.0;
  EXPECT_NE(msg(o).find("height_max_m"), std::string::npos);
  EXPECT_THROW(generate_scene({{0.0, 0.0}}, SceneOptions()), Error);
  Scene s;
  EXPECT_THROW(s.add_box({Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(0, 2, 2), SurfaceKind::Building}), Error);
}

TEST(Scene, FlatTerrainCastsLikeThePlane) {
  // A terrain at ground_z_m everywhere is the plane: same hits, ranges and normals.
  SceneOptions o;
  o.seed = 5;
  const Scene plane = generate_scene(kRoute, o);
  Scene flat = plane;
  flat.set_terrain(Terrain::sample({-100.0, -100.0}, {300.0, 520.0}, 2.0, [&](double, double) { return o.ground_z_m; }));
  flat.build_index();
  std::mt19937_64 g(8);
  auto u = [&](double a, double b) { return a + (b - a) * static_cast<double>(g() >> 11) * 0x1.0p-53; };
  int ground = 0;
  for (int k = 0; k < 5000; ++k) {
    const Eigen::Vector3d o3(u(-150, 350), u(-150, 570), u(-0.4, 20));
    const Eigen::Vector3d d(u(-1, 1), u(-1, 1), u(-1, 0.3));
    const auto a = plane.cast(o3, d, 300.0), b = flat.cast(o3, d, 300.0);
    ASSERT_EQ(a.has_value(), b.has_value()) << k;
    if (!a) continue;
    EXPECT_NEAR(a->range_m, b->range_m, 1e-9) << k;
    EXPECT_EQ(a->object_id, b->object_id) << k;
    EXPECT_TRUE(a->normal.isApprox(b->normal, 1e-12)) << k;
    ground += a->object_id == Scene::kGroundId;
    EXPECT_NEAR(plane.distance_to_surface(o3), flat.distance_to_surface(o3), 1e-9) << k;
  }
  EXPECT_GT(ground, 1500);
  // Below the ground (inside the solid): no ground hit either way.
  EXPECT_FALSE(flat.cast(Eigen::Vector3d(0, 5, -1), Eigen::Vector3d(0, 0, -1), 100.0));
  EXPECT_FALSE(flat.cast(Eigen::Vector3d(0, 5, o.ground_z_m), Eigen::Vector3d(0.1, 0, -1), 100.0));
}
