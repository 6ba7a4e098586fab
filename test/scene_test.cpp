#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>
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

namespace {

// A straight 2 km street along x with the hk_canyon city (36 m wide, 20-100 m, every lot built).
SceneOptions deep_street_options() {
  SceneOptions o;
  o.density = CityDensity::DenseHighRise;
  o.seed = 7;
  o.street_width_m = 36.0;
  o.height_min_m = 20.0;
  o.height_max_m = 100.0;
  o.building_probability = 1.0;
  o.pole_spacing_m = 0.0;
  return o;
}

// Epochs every 2 m along the centre line (1.5 m up) against 16 fixed satellite directions (azimuths
// every 22.5 deg, elevations 25-60 deg): the number in line of sight per epoch.
std::vector<double> los_counts(const Scene& s) {
  std::vector<Eigen::Vector3d> dirs;
  for (int k = 0; k < 16; ++k) {
    const double az = k * 22.5 * M_PI / 180.0, el = (25.0 + 5.0 * (k % 8)) * M_PI / 180.0;
    dirs.emplace_back(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
  }
  std::vector<double> n;
  for (double x = 50.0; x <= 1950.0; x += 2.0) {
    const Eigen::Vector3d p(x, 0.0, 1.5);
    int los = 0;
    for (const auto& d : dirs) los += s.line_of_sight(p, p + 3000.0 * d);
    n.push_back(los);
  }
  return n;
}

// Correlation of the series with itself lag samples later.
double autocorrelation(const std::vector<double>& v, size_t lag) {
  double m = 0.0;
  for (double x : v) m += x;
  m /= v.size();
  double c0 = 0.0, c = 0.0;
  for (size_t i = 0; i < v.size(); ++i) c0 += (v[i] - m) * (v[i] - m);
  for (size_t i = 0; i + lag < v.size(); ++i) c += (v[i] - m) * (v[i + lag] - m);
  return c / c0;
}

// Share of epochs with fewer than 4 in line of sight.
double blocked_share(const std::vector<double>& n) {
  return static_cast<double>(std::count_if(n.begin(), n.end(), [](double x) { return x < 4; })) / n.size();
}

}  // namespace

TEST(Scene, StreetDepthFactorIsSharedAlongAPieceAndOffIsTheOldScene) {
  const std::vector<Eigen::Vector2d> route = {{0.0, 0.0}, {2000.0, 0.0}};
  SceneOptions o = deep_street_options();
  const Scene off = generate_scene(route, o);
  // Pieces with a factor of 1 are the scene without pieces, box for box.
  o.street_segment_length_m = 200.0;
  const Scene unit = generate_scene(route, o);
  ASSERT_EQ(unit.boxes().size(), off.boxes().size());
  for (size_t i = 0; i < off.boxes().size(); ++i) {
    EXPECT_EQ(unit.boxes()[i].lo, off.boxes()[i].lo);
    EXPECT_EQ(unit.boxes()[i].hi, off.boxes()[i].hi);
  }
  // Factors 0.4-1.6: same footprints, every height scaled by its piece's factor, one factor per piece on
  // both sides (the lot's piece is where its centre lies along the route: x here).
  o.street_height_factor_min = 0.4;
  o.street_height_factor_max = 1.6;
  const Scene on = generate_scene(route, o);
  ASSERT_EQ(on.boxes().size(), off.boxes().size());
  std::map<int, std::vector<double>> factor;  // piece -> height ratios
  for (size_t i = 0; i < off.boxes().size(); ++i) {
    const auto &a = off.boxes()[i], &b = on.boxes()[i];
    EXPECT_EQ(a.lo, b.lo);
    EXPECT_EQ(a.hi.head<2>(), b.hi.head<2>());
    const double f = (b.hi.z() - o.ground_z_m) / (a.hi.z() - o.ground_z_m);
    EXPECT_GE(f, 0.4 - 1e-9);
    EXPECT_LE(f, 1.6 + 1e-9);
    factor[static_cast<int>(std::floor(0.5 * (a.lo.x() + a.hi.x()) / 200.0))].push_back(f);
  }
  ASSERT_GE(factor.size(), 9u);
  double fmin = 10.0, fmax = 0.0;
  for (const auto& [piece, fs] : factor) {
    for (double f : fs) EXPECT_NEAR(f, fs.front(), 1e-9) << "piece " << piece;
    fmin = std::min(fmin, fs.front());
    fmax = std::max(fmax, fs.front());
  }
  EXPECT_GT(fmax - fmin, 0.5);  // the pieces differ
  o.street_height_factor_min = 0.0;
  EXPECT_THROW(generate_scene(route, o), OptionError);
}

TEST(Scene, StreetPiecesCorrelateTheSkyAlongTheRoute) {
  const std::vector<Eigen::Vector2d> route = {{0.0, 0.0}, {2000.0, 0.0}};
  SceneOptions o = deep_street_options();
  const std::vector<double> off = los_counts(generate_scene(route, o));
  o.street_segment_length_m = 200.0;
  o.street_height_factor_min = 0.4;
  o.street_height_factor_max = 1.6;
  const std::vector<double> on = los_counts(generate_scene(route, o));
  // Measured (seed 7): the LOS count's correlation with itself 50 m on is 0.009 without pieces, 0.391
  // with them; the share of epochs with < 4 in view 0.166 and 0.115 (the shallow pieces open more sky
  // than the deep ones take away).
  EXPECT_LT(std::abs(autocorrelation(off, 25)), 0.1);
  EXPECT_GT(autocorrelation(on, 25), 0.35);
  const double share_off = blocked_share(off), share_on = blocked_share(on);
  EXPECT_GT(share_off, 0.14);
  EXPECT_LT(share_on, 0.13);
}
