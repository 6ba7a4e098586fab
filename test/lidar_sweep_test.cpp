// Sweep preparation (lidar/sweep_preparation.hpp) and LOAM features / feature frame matching
// (lidar/feature_extraction.hpp, feature_frame.hpp) on synthetic sweeps: a VLP-16-like pattern ray cast
// against a ground plane and two boxes, exact motion, analytic planes and lines.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/lidar/feature_frame.hpp"
#include "gilnav/lidar/sweep_preparation.hpp"

using namespace gilnav;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kRings = 16, kColumns = 1800;
constexpr double kGround = -1.8;

struct Box {
  Eigen::Vector3d lo, hi;
};
const Box kBoxes[] = {{{8, 4, kGround}, {20, 14, 6}}, {{-25, -18, kGround}, {-10, -7, 8}}};

// Range of the first hit of the ray o + t d (ground or box), or -1.
double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double best = 1e9;
  if (d.z() < -1e-9) best = (kGround - o.z()) / d.z();
  for (const auto& b : kBoxes) {
    double t0 = 0, t1 = 1e9;
    bool hit = true;
    for (int k = 0; k < 3 && hit; ++k) {
      if (std::abs(d(k)) < 1e-12) {
        hit = o(k) >= b.lo(k) && o(k) <= b.hi(k);
        continue;
      }
      double a = (b.lo(k) - o(k)) / d(k), c = (b.hi(k) - o(k)) / d(k);
      if (a > c) std::swap(a, c);
      t0 = std::max(t0, a);
      t1 = std::min(t1, c);
      hit = t0 <= t1;
    }
    if (hit && t0 > 0) best = std::min(best, t0);
  }
  return best < 150.0 ? best : -1.0;
}

double ring_elevation_deg(int r) { return -15.0 + 2.0 * r; }

// One sweep, column-major firing order (all lasers of a column together), head turning clockwise from
// +x over 0.1 s; the sensor at rest (pose identity) unless `motion` gives T_ref_l(t); each point in the
// LiDAR frame at its firing time. Noise sigma_m along the beam.
std::vector<PointXYZIRT> sweep(double sigma_m, const std::function<Eigen::Isometry3d(double)>& motion = nullptr,
                               bool ring_major = false) {
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, sigma_m);
  std::vector<PointXYZIRT> out;
  auto fire = [&](int j, int r) {
    const double t = 0.1 * j / kColumns;
    const double az = -2 * kPi * j / kColumns, el = ring_elevation_deg(r) * kPi / 180.0;
    const Eigen::Vector3d d_l(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const Eigen::Isometry3d T = motion ? motion(t) : Eigen::Isometry3d::Identity();
    const double range = cast(T.translation(), T.linear() * d_l);
    if (range < 0) return;
    const Eigen::Vector3d x = d_l * (range + (sigma_m > 0 ? noise(rng) : 0.0));
    PointXYZIRT p;
    p.x = static_cast<float>(x.x());
    p.y = static_cast<float>(x.y());
    p.z = static_cast<float>(x.z());
    p.ring = static_cast<std::uint16_t>(r);
    p.time = static_cast<float>(t);
    out.push_back(p);
  };
  if (ring_major)
    for (int r = kRings - 1; r >= 0; --r)
      for (int j = 0; j < kColumns; ++j) fire(j, r);
  else
    for (int j = 0; j < kColumns; ++j)
      for (int r = 0; r < kRings; ++r) fire(j, r);
  return out;
}

LidarSweep stripped(const std::vector<PointXYZIRT>& pts) {
  LidarSweep s;
  s.points = pts;
  for (auto& p : s.points) {
    p.ring = 0;
    p.time = 0;
  }
  return s;
}

// Distance from x to the nearest vertical box edge (corner line), and whether x lies on a face or the ground.
double vertical_edge_distance(const Eigen::Vector3d& x) {
  double best = 1e9;
  for (const auto& b : kBoxes)
    for (double cx : {b.lo.x(), b.hi.x()})
      for (double cy : {b.lo.y(), b.hi.y()}) best = std::min(best, std::hypot(x.x() - cx, x.y() - cy));
  return best;
}
double surface_distance(const Eigen::Vector3d& x) {
  double best = std::abs(x.z() - kGround);
  for (const auto& b : kBoxes)
    for (int k = 0; k < 3; ++k)
      for (double v : {b.lo(k), b.hi(k)}) {
        Eigen::Vector3d y = x;
        y(k) = v;
        if ((y.array() >= b.lo.array() - 1e-6).all() && (y.array() <= b.hi.array() + 1e-6).all())
          best = std::min(best, std::abs(x(k) - v));
      }
  return best;
}

}  // namespace

TEST(LidarSweepPreparation, RingAndTimeFromElevationAndAzimuth) {
  const auto truth = sweep(0.0);
  ASSERT_GT(truth.size(), 10000u);
  for (const bool ring_major : {false, true}) {
    // Rings are estimated among the lasers that returned anything (the upper ones see only the boxes,
    // some nothing): the estimate must group the points exactly as the truth and keep the order.
    // Ring-major (KITTI-like) order: the lower 8 lasers, which see the ground all around (a laser with
    // returns at one azimuth only is indistinguishable from the next one starting there).
    auto t2 = truth;
    if (ring_major) {
      t2 = sweep(0.0, nullptr, true);
      t2.erase(std::remove_if(t2.begin(), t2.end(), [](const PointXYZIRT& p) { return p.ring > 7; }), t2.end());
    }
    std::map<int, std::set<int>> est_of_truth;
    for (const auto& p : t2) est_of_truth[p.ring];
    LidarSweep s = stripped(t2);
    EXPECT_EQ(complete_ring_and_time(s, LidarGeometry{}), static_cast<int>(est_of_truth.size())) << "ring_major " << ring_major;
    ASSERT_TRUE(s.has_ring && s.has_time);
    double dt_max = 0;
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      est_of_truth[t2[i].ring].insert(s.points[i].ring);
      // Time from the azimuth swept since the first point (which may be after column 0: sky).
      // Periodic: a point at the first point's azimuth may come out as 0 or as one period.
      const double d = std::fmod(std::abs(double(s.points[i].time) - (double(t2[i].time) - double(t2[0].time))) + 0.1, 0.1);
      dt_max = std::max(dt_max, std::min(d, 0.1 - d));
    }
    int expected = 0;
    for (const auto& [r, est] : est_of_truth) {
      ASSERT_EQ(est.size(), 1u) << "truth ring " << r << " split, ring_major " << ring_major;
      EXPECT_EQ(*est.begin(), expected++) << "truth ring " << r << ", ring_major " << ring_major;
    }
    EXPECT_LT(dt_max, 1e-5);
    EXPECT_NEAR(s.duration_s, 0.1, 2e-4);
  }
  // Given ring count and elevation limits: binned.
  LidarSweep s = stripped(truth);
  LidarGeometry g;
  g.rings = kRings;
  g.min_elevation_deg = -15;
  g.max_elevation_deg = 15;
  EXPECT_EQ(complete_ring_and_time(s, g), kRings);
  for (std::size_t i = 0; i < s.points.size(); ++i) ASSERT_EQ(s.points[i].ring, truth[i].ring);
  // A file's own ring/time are kept.
  LidarSweep kept;
  kept.points = truth;
  kept.has_ring = kept.has_time = true;
  complete_ring_and_time(kept, LidarGeometry{});
  EXPECT_EQ(kept.points[123].ring, truth[123].ring);
  // Empty sweep: no crash.
  LidarSweep e;
  EXPECT_NO_THROW(complete_ring_and_time(e, LidarGeometry{}));
  LidarGeometry bad;
  bad.rotation_hz = 0;
  EXPECT_THROW(complete_ring_and_time(s, bad), Error);
}

TEST(LidarSweepPreparation, DeskewUndoesAKnownMotionExactly) {
  // The sensor moves at 10 m/s along x and turns at 30 deg/s; reference = sweep end (t = 0.1 s).
  auto T_w_l = [](double t) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = so3_exp(Eigen::Vector3d(0, 0, 30.0 * kPi / 180.0 * t));
    T.translation() = Eigen::Vector3d(10.0 * t, 0.0, 0.0);
    return T;
  };
  const Eigen::Isometry3d T_ref = T_w_l(0.1);
  const auto raw = sweep(0.0, T_w_l);
  SweepMotion m;
  for (int k = 0; k <= 20; ++k) {  // samples every 5 ms
    const double t = 0.005 * k;
    const Eigen::Isometry3d T = T_ref.inverse() * T_w_l(t);
    m.t_s.push_back(t);
    m.R_ref_l.push_back(T.linear());
    m.p_ref_l.push_back(T.translation());
  }
  auto pts = raw;
  deskew(pts, m);
  double err = 0, moved = 0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const Eigen::Vector3d x(raw[i].x, raw[i].y, raw[i].z);
    const Eigen::Vector3d want = T_ref.inverse() * T_w_l(raw[i].time) * x;
    err = std::max(err, (Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z) - want).norm());
    moved = std::max(moved, (want - x).norm());
  }
  EXPECT_GT(moved, 0.9);   // the motion is real (about 1 m and 3 deg over the sweep)
  EXPECT_LT(err, 2e-5);    // float storage; slerp/linear interpolation exact for this motion
  // An empty motion leaves the points alone; bad motions are errors.
  auto same = raw;
  deskew(same, SweepMotion());
  EXPECT_EQ(same[77].x, raw[77].x);
  SweepMotion bad = m;
  bad.t_s[3] = bad.t_s[2];
  EXPECT_THROW(deskew(same, bad), Error);
}

TEST(LidarFeatures, PlanesOnSurfacesEdgesOnCorners) {
  const auto pts = sweep(0.01);
  FeatureCloud fc;
  extract_features(pts, kRings, FeatureOptions(), &fc);
  ASSERT_GT(fc.planes.size(), 200u);
  ASSERT_GT(fc.edges.size(), 4u);
  EXPECT_GT(fc.candidates, 10000);
  int planes_off = 0;
  for (const auto& x : fc.planes) planes_off += surface_distance(x) > 0.05;
  EXPECT_EQ(planes_off, 0);
  // Edges: on the boxes' vertical corners or on the occlusion-free boundaries of the boxes (top edges);
  // none in the middle of a face or of the ground.
  int edges_on_corners = 0, edges_mid = 0;
  for (const auto& x : fc.edges) {
    const bool corner = vertical_edge_distance(x) < 0.3;
    edges_on_corners += corner;
    bool near_box_boundary = false;
    for (const auto& b : kBoxes)
      near_box_boundary |= (x.array() > b.lo.array() - 0.3).all() && (x.array() < b.hi.array() + 0.3).all() &&
                           (std::abs(x.z() - b.hi.z()) < 0.3 || std::abs(x.z() - kGround) < 0.3 || corner);
    edges_mid += !near_box_boundary;
  }
  EXPECT_GE(edges_on_corners, 4) << fc.edges.size() << " edges";
  EXPECT_LE(edges_mid, static_cast<int>(fc.edges.size()) / 10);
  // Bounded counts.
  FeatureOptions few;
  few.max_edges = 3;
  few.max_planes = 10;
  extract_features(pts, kRings, few, &fc);
  EXPECT_LE(fc.edges.size(), 3u);
  EXPECT_EQ(fc.planes.size(), 10u);
}

TEST(LidarFeatures, FeaturelessSweepsGiveNone) {
  FeatureCloud fc;
  extract_features({}, kRings, FeatureOptions(), &fc);
  EXPECT_TRUE(fc.edges.empty() && fc.planes.empty());
  // Everything outside the range window.
  FeatureOptions o;
  o.min_range_m = 200;
  o.max_range_m = 300;
  extract_features(sweep(0.01), kRings, o, &fc);
  EXPECT_TRUE(fc.edges.empty() && fc.planes.empty());
  EXPECT_EQ(fc.candidates, 0);
  // Too few points in a ring, and rings beyond the count given.
  std::vector<PointXYZIRT> few(5);
  for (int i = 0; i < 5; ++i) {
    few[i].x = 10;
    few[i].y = static_cast<float>(i) * 0.1f;
    few[i].ring = static_cast<std::uint16_t>(i == 4 ? 100 : 0);
  }
  EXPECT_NO_THROW(extract_features(few, 16, FeatureOptions(), &fc));
  EXPECT_TRUE(fc.edges.empty() && fc.planes.empty());
}

TEST(LidarFeatures, OptionsLoadFromConfig) {
  Config cfg = Config::from_string("lidar:\n  features:\n    max_planes: 77\n    min_range_m: 2\n  match:\n    plane_neighbours: 6\n");
  FeatureOptions f;
  MatchOptions m;
  f.load(cfg);
  m.load(cfg);
  EXPECT_EQ(f.max_planes, 77);
  EXPECT_EQ(f.min_range_m, 2.0);
  EXPECT_EQ(m.plane_neighbours, 6);
  EXPECT_NO_THROW(cfg.require_all_used());
  Config bad = Config::from_string("lidar:\n  features:\n    min_range_m: 50\n    max_range_m: 10\n");
  EXPECT_THROW(f.load(bad), ConfigError);
  Config bad2 = Config::from_string("lidar:\n  match:\n    plane_neighbours: 2\n");
  EXPECT_THROW(m.load(bad2), ConfigError);
}

TEST(LidarFeatureFrame, MatchesPlanesAndLines) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n01(0.0, 1.0);
  FeatureCloud fc;
  // Plane z = 0.1 x - 0.2 y + 2 on a 0.25 m grid; a line along (1, 1, 0.5) from (0, 0, 5); a blob.
  const Eigen::Vector3d normal = Eigen::Vector3d(-0.1, 0.2, 1.0).normalized();
  for (int i = -20; i <= 20; ++i)
    for (int j = -20; j <= 20; ++j) {
      const double x = 0.25 * i, y = 0.25 * j;
      fc.planes.emplace_back(x, y, 0.1 * x - 0.2 * y + 2.0 + 0.005 * n01(rng));
    }
  const Eigen::Vector3d dir = Eigen::Vector3d(1, 1, 0.5).normalized();
  for (int k = 0; k < 40; ++k) fc.edges.push_back(Eigen::Vector3d(0, 0, 5) + 0.2 * k * dir + 0.01 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)));
  for (int k = 0; k < 40; ++k) fc.edges.push_back(Eigen::Vector3d(20, -20, 0) + 0.3 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)));
  FeatureFrame frame;
  frame.build(fc);
  EXPECT_EQ(frame.features().planes.size(), fc.planes.size());
  // The lattice's own tolerances (the defaults are tuned for real sweeps: 8 neighbours over 1.5 m,
  // 3 cm flatness, 0.3 m spread across rings).
  MatchOptions opt;
  opt.plane_neighbours = 5;
  opt.max_neighbour_distance_m = 1.0;
  opt.plane_max_rms_m = 0.1;
  opt.plane_min_spread_m = 0.0;
  opt.line_min_spread_m = 0.0;
  PlaneFeature pl;
  const Eigen::Vector3d q(1.1, -0.7, 0.1 * 1.1 + 0.2 * 0.7 + 2.0 + 0.3);
  ASSERT_TRUE(frame.match_plane(q, opt, &pl));
  EXPECT_GT(std::abs(pl.n.dot(normal)), 0.999);
  EXPECT_NEAR(std::abs(pl.n.dot(q - pl.a)), 0.3 / std::sqrt(1 + 0.01 + 0.04) * 1.0, 0.02);
  EXPECT_FALSE(frame.match_plane(Eigen::Vector3d(50, 50, 50), opt, &pl));  // nothing near
  LineFeature ln;
  const Eigen::Vector3d ql = Eigen::Vector3d(0, 0, 5) + 3.0 * dir + Eigen::Vector3d(0.1, -0.1, 0);
  ASSERT_TRUE(frame.match_line(ql, opt, &ln));
  EXPECT_GT(std::abs(ln.u.dot(dir)), 0.995);
  EXPECT_FALSE(frame.match_line(Eigen::Vector3d(20, -20, 0), opt, &ln));  // blob: not a line
  // Edge points are not planes, plane points are a plane only when flat enough.
  FeatureCloud rough;  // a 0.5 m cubic lattice: neighbours within the distance, never flat
  for (int i = -6; i <= 6; ++i)
    for (int j = -6; j <= 6; ++j)
      for (int k = -6; k <= 6; ++k) rough.planes.emplace_back(0.5 * i, 0.5 * j, 0.5 * k);
  FeatureFrame f2;
  f2.build(rough);
  int flat = 0;
  for (int k = 0; k < 50; ++k) flat += f2.match_plane(Eigen::Vector3d(n01(rng), n01(rng), n01(rng)) + Eigen::Vector3d(0.1, 0.2, 0.15), opt, &pl);
  EXPECT_LE(flat, 3);  // a query at a face centre has 4 coplanar lattice points nearest: a true plane
  // Moved-from frame: no match, no crash; empty frame likewise.
  FeatureFrame moved = std::move(frame);
  EXPECT_FALSE(frame.match_plane(q, opt, &pl));  // NOLINT(bugprone-use-after-move)
  EXPECT_TRUE(moved.match_plane(q, opt, &pl));
  FeatureFrame empty;
  empty.build(FeatureCloud());
  EXPECT_FALSE(empty.match_line(q, opt, &ln));
}

TEST(LidarFeatureFrame, SweepFeaturesMatchTheirOwnSweep) {
  // Features of a noisy sweep matched in the frame of a second noisy sweep from the same place: most
  // planes and lines find a partner, and the residuals are at the noise level.
  FeatureCloud a, b;
  extract_features(sweep(0.01), kRings, FeatureOptions(), &a);
  std::vector<PointXYZIRT> other = sweep(0.01);
  std::mt19937 rng(5);
  std::normal_distribution<double> n01(0.0, 0.01);
  for (auto& p : other) p.x += static_cast<float>(n01(rng));
  extract_features(other, kRings, FeatureOptions(), &b);
  FeatureFrame frame;
  frame.build(a);
  // The lattice's own tolerances (the defaults are tuned for real sweeps: 8 neighbours over 1.5 m,
  // 3 cm flatness, 0.3 m spread across rings).
  MatchOptions opt;
  opt.plane_neighbours = 5;
  opt.max_neighbour_distance_m = 1.0;
  opt.plane_max_rms_m = 0.1;
  opt.plane_min_spread_m = 0.0;
  opt.line_min_spread_m = 0.0;
  int planes = 0;
  double worst = 0;
  for (const auto& x : b.planes) {
    PlaneFeature pl;
    if (!frame.match_plane(x, opt, &pl)) continue;
    ++planes;
    worst = std::max(worst, std::abs(pl.n.dot(x - pl.a)));
  }
  EXPECT_GT(planes, static_cast<int>(b.planes.size()) * 7 / 10) << b.planes.size();
  EXPECT_LT(worst, 0.15);
}
