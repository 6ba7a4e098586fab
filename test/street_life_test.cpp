// Street life for the LiDAR (issue 10): frontage, vehicles, pedestrians, furniture (add_street_life,
// add_ego_lane_traffic, lidar_scene), moving boxes in the scene and the LiDAR, and the LiDAR realism
// figures (lidar_realism.hpp) on synthetic clouds and the real UrbanNav scan.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <vector>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/io/point_cloud.hpp"
#include "gilnav/sim/dataset.hpp"
#include "gilnav/sim/lidar_realism.hpp"
#include "gilnav/sim/lidar_sim.hpp"
#include "gilnav/sim/scenario.hpp"
#include "test_util.hpp"

using namespace gilnav;

namespace {

double point_route_distance(const Eigen::Vector2d& q, const std::vector<Eigen::Vector2d>& r) {
  double best = 1e300;
  for (size_t i = 1; i < r.size(); ++i) {
    const Eigen::Vector2d ab = r[i] - r[i - 1];
    const double u = std::clamp((q - r[i - 1]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (r[i - 1] + u * ab - q).norm());
  }
  return best;
}

// Distance from the footprint of b to the polyline r (sampled finely along r: exact to ~1 cm).
double footprint_route_distance(const SceneBox& b, const std::vector<Eigen::Vector2d>& r) {
  double best = 1e300;
  for (size_t i = 1; i < r.size(); ++i) {
    const double len = (r[i] - r[i - 1]).norm();
    for (double u = 0.0; u <= len; u += 0.01) {
      const Eigen::Vector2d q = r[i - 1] + (u / len) * (r[i] - r[i - 1]);
      best = std::min(best, (b.lo.head<2>() - q).cwiseMax(q - b.hi.head<2>()).cwiseMax(0.0).norm());
    }
  }
  return best;
}

// A dense city along the demo drive (turns, a lane change, a stop, a hill) and what the LiDAR sees there.
struct StreetWorld {
  Scenario sc;
  TrajectoryGenerator traj{demo_trajectory_options()};
  Scene city, seen;
  std::vector<Eigen::Vector2d> route, path;
  explicit StreetWorld(std::uint64_t seed = 7, CityDensity density = CityDensity::DenseHighRise) {
    sc.trajectory = demo_trajectory_options();
    sc.scene.density = density;
    sc.scene.seed = seed;
    sc.scene.street_width_m = 36.0;  // lanes at 3.5 and 7 m each side, a parking lane on both
    route = sc.trajectory.waypoints_en_m;
    city = generate_scene(route, sc.scene, traj.road_centre_line());
    seen = lidar_scene(sc, traj, city);
    for (double t = 0.0; t <= traj.duration_s(); t += 0.1) path.push_back(traj.sample(t).p_enu0.head<2>());
  }
};

const StreetWorld& world() {
  static const StreetWorld w;
  return w;
}

Eigen::Vector3d to_enu0(const SensorPose& p, const Eigen::Vector3d& p_l) { return p.R_enu0_l * p_l + p.p_enu0_l; }

}  // namespace

TEST(StreetLife, DeterministicForTheSeedAndTheCityUnchanged) {
  const StreetWorld& a = world();
  const StreetWorld b(7), c(8);
  ASSERT_EQ(a.seen.boxes().size(), b.seen.boxes().size());
  ASSERT_EQ(a.seen.cylinders().size(), b.seen.cylinders().size());
  ASSERT_EQ(a.seen.moving_boxes().size(), b.seen.moving_boxes().size());
  for (size_t i = 0; i < a.seen.boxes().size(); ++i) {
    EXPECT_EQ(a.seen.boxes()[i].lo, b.seen.boxes()[i].lo);
    EXPECT_EQ(a.seen.boxes()[i].hi, b.seen.boxes()[i].hi);
  }
  for (size_t i = 0; i < a.seen.moving_boxes().size(); ++i) {
    const SceneBox x = *a.seen.moving_box_at(static_cast<int>(i), 12.3), y = *b.seen.moving_box_at(static_cast<int>(i), 12.3);
    EXPECT_EQ(x.lo, y.lo);
    EXPECT_EQ(x.hi, y.hi);
  }
  // Another seed, another street.
  bool differ = c.seen.moving_boxes().size() != a.seen.moving_boxes().size() || c.seen.boxes().size() != a.seen.boxes().size();
  for (size_t i = 0; !differ && i < a.seen.boxes().size(); ++i) differ = a.seen.boxes()[i].hi != c.seen.boxes()[i].hi;
  EXPECT_TRUE(differ);
  // The city (what the GNSS sees) comes first and unchanged; the street life is a lot of objects.
  ASSERT_GT(a.seen.boxes().size(), a.city.boxes().size() + 50);
  for (size_t i = 0; i < a.city.boxes().size(); ++i) EXPECT_EQ(a.seen.boxes()[i].hi, a.city.boxes()[i].hi);
  EXPECT_TRUE(a.city.moving_boxes().empty());
  EXPECT_GT(a.seen.moving_boxes().size(), 50u);
  std::map<SurfaceKind, int> kinds;
  for (const auto& bx : a.seen.boxes()) ++kinds[bx.kind];
  for (const auto& cy : a.seen.cylinders()) ++kinds[cy.kind];
  for (const auto& m : a.seen.moving_boxes()) ++kinds[m.kind];
  for (SurfaceKind k : {SurfaceKind::Frontage, SurfaceKind::Vehicle, SurfaceKind::Pedestrian, SurfaceKind::Furniture,
                        SurfaceKind::Canopy})
    EXPECT_GT(kinds[k], 3) << to_string(k);
  // Off: the bare city.
  Scenario off = a.sc;
  off.scene.street_life = false;
  const Scene bare = lidar_scene(off, a.traj, a.city);
  EXPECT_EQ(bare.boxes().size(), a.city.boxes().size());
  EXPECT_EQ(bare.cylinders().size(), a.city.cylinders().size());
  EXPECT_TRUE(bare.moving_boxes().empty());
}

TEST(StreetLife, ObjectsStandWhereTheyBelong) {
  const StreetWorld& w = world();
  const double half_w = w.sc.scene.street_width_m / 2, kerb = half_w - 5.0;  // dense sidewalk 5 m
  const size_t nb = w.city.boxes().size();
  int frontage = 0, parked = 0;
  for (size_t i = nb; i < w.seen.boxes().size(); ++i) {
    const SceneBox& b = w.seen.boxes()[i];
    const double d = footprint_route_distance(b, w.route);
    if (b.kind == SurfaceKind::Frontage) {  // behind the facade line, low
      EXPECT_GE(d, half_w - 1e-6);
      EXPECT_LE(b.hi.z() - b.lo.z(), w.sc.scene.frontage_height_max_m + 0.6);
      ++frontage;
    } else if (b.kind == SurfaceKind::Vehicle) {  // parked: in the kerb lane, clear of the ego's path
      EXPECT_GE(d, kerb - 2.2 - 1e-6);
      EXPECT_LE(d, kerb);
      EXPECT_GE(footprint_route_distance(b, w.path), w.sc.scene.ego_clearance_m - 0.05);
      ++parked;
    } else if (b.lo.z() < w.city.ground_height_m(b.lo.x(), b.lo.y()) + 1.0) {  // furniture on the sidewalk
      EXPECT_GE(d, kerb - 1e-6) << i;
    }
  }
  EXPECT_GT(frontage, 3);
  EXPECT_GT(parked, 3);
  // Moving objects over the drive: vehicles in their lanes and never on the ego's path, pedestrians on
  // the sidewalks; the ego-lane traffic ahead of or behind the ego, never on it.
  int checked = 0;
  for (double t = 0.0; t < w.traj.duration_s(); t += 2.0) {
    const Eigen::Vector2d ego = w.traj.sample(t).p_enu0.head<2>();
    for (size_t i = 0; i < w.seen.moving_boxes().size(); ++i) {
      const MovingBox& m = w.seen.moving_boxes()[i];
      const auto b = w.seen.moving_box_at(static_cast<int>(i), t);
      if (!b) continue;
      const Eigen::Vector2d c = 0.5 * (b->lo + b->hi).head<2>();
      if ((c - ego).norm() > 60.0) continue;
      ++checked;
      const double d = point_route_distance(c, w.route);
      if (m.kind == SurfaceKind::Pedestrian) {
        EXPECT_GE(d, kerb + 0.4 - 1e-6);
        EXPECT_LE(d, half_w - 0.4 + 1e-6);
      } else if (m.track_t_s.empty()) {  // a lane flow: one or two lane widths out, clear of the path
        EXPECT_TRUE(std::abs(d - 3.5) < 1e-6 || std::abs(d - 7.0) < 1e-6) << d;
        EXPECT_GE(footprint_route_distance(*b, w.path), w.sc.scene.ego_clearance_m - 0.05);
      } else {  // lead / follower: >= 1 m bumper to bumper from the ego (4.6 m long around its centre)
        EXPECT_GE((c - ego).norm(), 2.3 + 1.0 + 1.9 - 0.3);
      }
    }
  }
  EXPECT_GT(checked, 200);
}

TEST(StreetLife, MovingObjectsMoveAndTheLidarSeesThemMove) {
  const StreetWorld& w = world();
  LidarOptions o;
  o.model = hdl32e_model();
  o.range_noise_m = 0.0;
  const LidarSimulator sim(w.seen, w.traj, o);
  const int k0 = 150, k1 = 160;  // 1 s apart
  const LidarScan s0 = sim.scan(k0), s1 = sim.scan(k1);
  // Every moving-object point lies on its box as placed at the point's firing time.
  std::map<int, int> seen0;
  std::map<int, std::pair<int, int>> off_old;  // scan 1: points of an object, and those off its scan-0 place
  for (const auto* sp : {&s0, &s1}) {
    for (const LidarPoint& p : sp->points) {
      if (p.object_id < Scene::kMovingIdBase) continue;
      const int m = p.object_id - Scene::kMovingIdBase;
      const Eigen::Vector3d q = to_enu0(sim.pose(sp->t_start_s + p.time_s), p.p_l);
      auto dist = [&](double t) {
        const SceneBox b = *w.seen.moving_box_at(m, t);
        return (b.lo - q).cwiseMax(q - b.hi).cwiseMax(0.0).norm();
      };
      EXPECT_LT(dist(sp->t_start_s + p.time_s), 1e-6);
      if (sp == &s0) {
        ++seen0[m];
      } else {
        auto& c = off_old[m];
        ++c.first;
        c.second += dist(s0.t_start_s + p.time_s) > 0.1;  // off where it was 1 s earlier
      }
    }
  }
  // The lane-flow cars (not buses) faster than 3 m/s seen in both scans: in the second scan (1 s later)
  // most of their points lie off their first-scan place (moved 3-10 m), the box moved by speed x 1 s.
  int moved = 0;
  for (const auto& [m, n1] : off_old) {
    const MovingBox& mb = w.seen.moving_boxes()[static_cast<size_t>(m)];
    if (seen0[m] < 30 || n1.first < 30 || !mb.track_t_s.empty() || mb.kind != SurfaceKind::Vehicle ||
        std::abs(mb.speed_m_s) < 3.0 || mb.half_size_m.maxCoeff() > 3.0)
      continue;
    EXPECT_GT(n1.second, n1.first / 2) << m;
    const SceneBox a = *w.seen.moving_box_at(m, s0.t_start_s), b = *w.seen.moving_box_at(m, s1.t_start_s);
    const double shift = (0.5 * (b.lo + b.hi) - 0.5 * (a.lo + a.hi)).head<2>().norm();
    if (shift < 12.0) {  // (unless it wrapped round its stretch)
      EXPECT_NEAR(shift, std::abs(mb.speed_m_s) * 1.0, 1e-6);
    }
    ++moved;
  }
  EXPECT_GE(moved, 2);
  // The per-column preselection of the movers loses nothing: brute force (every mover, cast_at) gives
  // the same returns on a sample of columns.
  std::map<std::pair<int, int>, double> range0;
  for (const LidarPoint& p : s0.points) range0[{p.column, p.ring}] = p.p_l.norm();
  const double period = 0.1;
  int compared = 0;
  for (int j = 0; j < sim.columns(); j += 37) {
    const SensorPose ps = sim.pose(s0.t_start_s + j * period / sim.columns());
    const double az = -j * o.model.azimuth_step_deg * M_PI / 180.0;
    for (int i = 0; i < static_cast<int>(o.model.elevation_deg.size()); ++i) {
      const double el = o.model.elevation_deg[i] * M_PI / 180.0;
      const Eigen::Vector3d d_l(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const auto h = w.seen.cast_at(ps.p_enu0_l, ps.R_enu0_l * d_l, o.model.max_range_m, s0.t_start_s + j * period / sim.columns());
      const bool in_range = h && h->range_m >= o.model.min_range_m && h->range_m <= o.model.max_range_m;
      const auto it = range0.find({j, i});
      ASSERT_EQ(in_range, it != range0.end()) << j << " " << i;
      if (in_range) {
        EXPECT_NEAR(h->range_m, it->second, 1e-6);
      }
      ++compared;
    }
  }
  EXPECT_GT(compared, 1000);
}

TEST(StreetLife, MovingBoxesAreSeenByTheLidarOnly) {
  Scene s(0.0, 10.0);
  s.add_box({Eigen::Vector3d(50, -5, 0), Eigen::Vector3d(60, 5, 30), SurfaceKind::Building});
  s.build_index();
  MovingBox m;
  m.a_m = Eigen::Vector2d(0, 0);
  m.b_m = Eigen::Vector2d(40, 0);
  m.half_size_m = Eigen::Vector2d(2, 1);
  m.s0_m = 10.0;
  m.speed_m_s = 5.0;
  const int id = s.add_moving_box(m);
  EXPECT_EQ(id, Scene::kMovingIdBase);
  // At t = 1 s the centre is at x = 15; at t = 7 s: 10 + 35 = 45 -> wraps to 5.
  EXPECT_NEAR(0.5 * (s.moving_box_at(0, 1.0)->lo.x() + s.moving_box_at(0, 1.0)->hi.x()), 15.0, 1e-12);
  EXPECT_NEAR(0.5 * (s.moving_box_at(0, 7.0)->lo.x() + s.moving_box_at(0, 7.0)->hi.x()), 5.0, 1e-12);
  const Eigen::Vector3d o(0, 0, 1), d(1, 0, 0);
  EXPECT_EQ(s.cast(o, d, 100.0)->object_id, 0);               // the GNSS / static cast: the building
  EXPECT_NEAR(s.cast_at(o, d, 100.0, 1.0)->range_m, 13.0, 1e-9);  // the LiDAR: the vehicle at x 13..17
  EXPECT_EQ(s.cast_at(o, d, 100.0, 1.0)->kind, SurfaceKind::Vehicle);
  EXPECT_TRUE(s.line_of_sight(o, Eigen::Vector3d(40, 0, 1)));
  EXPECT_EQ(s.moving_near(Eigen::Vector2d(15, 0), 1.0, 1.0, 1.1).size(), 1u);
  EXPECT_TRUE(s.moving_near(Eigen::Vector2d(15, 50), 1.0, 1.0, 1.1).empty());
  // Keyframed: absent outside its track.
  MovingBox k;
  k.half_size_m = Eigen::Vector2d(1, 1);
  k.track_t_s = {2.0, 4.0};
  k.track_en_m = {Eigen::Vector2d(20, 10), Eigen::Vector2d(30, 10)};
  s.add_moving_box(k);
  EXPECT_FALSE(s.moving_box_at(1, 1.9).has_value());
  EXPECT_NEAR(s.moving_box_at(1, 3.0)->lo.x(), 24.0, 1e-12);
  EXPECT_FALSE(s.moving_box_at(1, 4.1).has_value());
  MovingBox bad = m;
  bad.b_m = bad.a_m;
  EXPECT_THROW(s.add_moving_box(bad), Error);
  bad = k;
  bad.track_t_s = {2.0, 2.0};
  EXPECT_THROW(s.add_moving_box(bad), Error);
}

TEST(StreetLife, PresetsAndBadKeysNamed) {
  const StreetWorld open(7, CityDensity::OpenSky), sub(7, CityDensity::Suburban);
  const StreetWorld& dense = world();
  EXPECT_LT(open.seen.moving_boxes().size(), sub.seen.moving_boxes().size());
  EXPECT_LT(sub.seen.moving_boxes().size(), dense.seen.moving_boxes().size());
  EXPECT_LT(open.seen.boxes().size() - open.city.boxes().size(), sub.seen.boxes().size() - sub.city.boxes().size());
  SceneOptions o;
  o.lane_width_m = 1.0;
  try {
    validate(o);
    ADD_FAILURE() << "lane_width_m 1 accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "lane_width_m");
  }
  o = SceneOptions();
  o.moving_vehicles_per_100m = 30.0;
  EXPECT_THROW(validate(o), OptionError);
  o = SceneOptions();
  o.frontage_height_max_m = 1.0;
  EXPECT_THROW(validate(o), OptionError);
  for (const std::string set : {"scene.sidewalk_width_m=9", "scene.bus_fraction=2", "scene.pedestrians_per_100m=500"}) {
    Config cfg = Config::from_file(std::string(GILNAV_SOURCE_DIR) + "/config/scenarios/hk_canyon.yaml");
    cfg.set_override(set);
    try {
      Scenario::load(cfg);
      ADD_FAILURE() << set << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(set.substr(0, set.find('='))), std::string::npos) << e.what();
    }
  }
}

TEST(LidarRealism, KnownGroundShareAndRangesOnASyntheticCloud) {
  std::vector<Eigen::Vector3d> p;
  // 600 ground points 2 m below the sensor (+-0.1 m) within 12 m, 300 on a wall 12 m away spread over
  // 1-31 m above the ground (one per 0.1 m: at most a handful in any 0.3 m band there), 100 more on the
  // ground 20-40 m away (beyond the 15 m of the search: not ground by the definition).
  for (int i = 0; i < 600; ++i) {
    const double r = 2.0 + 10.0 * i / 600.0, a = 0.37 * i;
    p.emplace_back(r * std::cos(a), r * std::sin(a), -2.0 + 0.1 * std::sin(1.7 * i));
  }
  for (int i = 0; i < 300; ++i) p.emplace_back(12.0, -5.0 + 0.03 * i, -1.0 + 0.1 * i);
  for (int i = 0; i < 100; ++i) p.emplace_back(20.0 + 0.2 * i, 0.0, -2.0);
  const LidarScanFigures f = lidar_scan_figures(p);
  EXPECT_EQ(f.points, 1000);
  EXPECT_NEAR(f.ground_share, 0.6, 1e-12);
  EXPECT_NEAR(f.ground_band_z_m, -2.1, 0.02);
  // A wider search takes the far ground in too.
  LidarFigureOptions wide;
  wide.ground_radius_m = 50.0;
  EXPECT_NEAR(lidar_scan_figures(p, wide).ground_share, 0.7, 1e-12);
  // Ranges 1, 2, ..., 100 m: p50 50.5 m, p90 90.1 m (linear interpolation), NaN ignored.
  std::vector<Eigen::Vector3d> line;
  for (int i = 1; i <= 100; ++i) line.emplace_back(0.0, static_cast<double>(i), 0.0);
  line.emplace_back(std::nan(""), 0.0, 0.0);
  const LidarScanFigures g = lidar_scan_figures(line);
  EXPECT_EQ(g.points, 100);
  EXPECT_NEAR(g.range_p50_m, 50.5, 1e-9);
  EXPECT_NEAR(g.range_p90_m, 90.1, 1e-9);
  const LidarFigureSummary s = summarize({f, g});
  EXPECT_EQ(s.scans, 2);
  EXPECT_NEAR(s.ground_share_mean, 0.5 * (f.ground_share + g.ground_share), 1e-12);
  EXPECT_NEAR(s.range_p90_max_m, 90.1, 1e-9);
  LidarFigureOptions bad;
  bad.ground_band_m = 0.0;
  EXPECT_THROW(lidar_scan_figures(p, bad), Error);
}

TEST(LidarRealism, RealUrbanNavScan) {
  const std::string path = test::shared_data("urbannav-tst-2021-05-17/lidar/urbannav_hdl32e_single_scan_2.pcd");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found (../shared/data beside the repository)";
  std::vector<Eigen::Vector3d> p;
  for (const PointXYZIRT& q : read_pcd(path)) p.emplace_back(q.x, q.y, q.z);
  const LidarScanFigures f = lidar_scan_figures(p);
  EXPECT_EQ(f.points, 64672);
  // Measured: ground 21.6 % (band at z -2.22 m), range p50 7.0 m, p90 18.2 m.
  EXPECT_NEAR(f.ground_share, 0.216, 0.003);
  EXPECT_NEAR(f.ground_band_z_m, -2.22, 0.02);
  EXPECT_NEAR(f.range_p50_m, 7.0, 0.1);
  EXPECT_NEAR(f.range_p90_m, 18.2, 0.1);
}

// The shipped dense canyon against the real scan (ground 21.6 %, p90 18.2 m), two seeds of five scans
// each (every 6 s of 30 s): street life brings the ground share from ~70 % (the bare city) down to
// 27 / 35 % and the range p90 to 15 / 18 m (seeds 1 / 2; the bounds sit just outside).
TEST(LidarRealism, HkCanyonStreetLifeNearTheRealScan) {
  for (long long seed : {1, 2}) {
    for (bool life : {true, false}) {
      Config cfg = Config::from_file(std::string(GILNAV_SOURCE_DIR) + "/config/scenarios/hk_canyon.yaml");
      cfg.set_override("scenario.duration_s=31");
      if (!life) cfg.set_override("scene.street_life=false");
      const Scenario sc = Scenario::load(cfg, seed);
      const TrajectoryGenerator traj(sc.trajectory);
      const Scene city = generate_scene(sc.trajectory.waypoints_en_m, sc.scene, traj.road_centre_line());
      const Scene seen = lidar_scene(sc, traj, city);
      const LidarSimulator sim(seen, traj, sc.lidar);
      std::vector<LidarScanFigures> figs;
      for (int k = 60; k <= 300; k += 60) {
        std::vector<Eigen::Vector3d> p;
        for (const LidarPoint& q : sim.scan(k).points) p.push_back(q.p_l);
        figs.push_back(lidar_scan_figures(p));
      }
      const LidarFigureSummary m = summarize(figs);
      if (!life) {
        EXPECT_GT(m.ground_share_mean, 0.6) << seed;
        EXPECT_GT(m.range_p90_mean_m, 30.0) << seed;
        continue;
      }
      EXPECT_LT(m.ground_share_mean, 0.38) << seed;
      EXPECT_GT(m.ground_share_mean, 0.24) << seed;
      EXPECT_LT(m.range_p90_mean_m, 20.0) << seed;
      EXPECT_GT(m.range_p90_mean_m, 13.0) << seed;
      EXPECT_GT(m.points_mean, 65000.0) << seed;
    }
  }
}
