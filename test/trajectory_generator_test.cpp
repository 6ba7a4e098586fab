#include "gilnav/sim/trajectory_generator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/io/trajectory.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

// Time at which the arc length reaches s (s(t) is non-decreasing).
double time_at_s(const TrajectoryGenerator& g, double s) {
  double lo = 0.0, hi = g.duration_s();
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (g.sample(mid).s_m < s ? lo : hi) = mid;
  }
  return hi;
}

void expect_continuous_at(const TrajectoryGenerator& g, double t, const char* what) {
  const double eps = 1e-7, h = 1e-3;
  const Truth a = g.sample(t - eps), b = g.sample(t + eps);
  EXPECT_LT((a.v_enu0 - b.v_enu0).norm(), 1e-6) << what << " at t = " << t;
  EXPECT_LT((a.a_enu0 - b.a_enu0).norm(), 1e-5) << what << " at t = " << t;
  EXPECT_LT((a.w_eb_b - b.w_eb_b).norm(), 1e-5) << what << " at t = " << t;
  // Finite differences straddling the join agree with the analytic derivatives at it.
  const Truth c = g.sample(t), m = g.sample(t - h), p = g.sample(t + h);
  EXPECT_LT(((p.p_enu0 - m.p_enu0) / (2 * h) - c.v_enu0).norm(), 1e-5) << what << " at t = " << t;
  EXPECT_LT(((p.v_enu0 - m.v_enu0) / (2 * h) - c.a_enu0).norm(), 1e-4) << what << " at t = " << t;
  // One-sided differences from either side agree with each other (no kink in v, no jump in a).
  EXPECT_LT(((p.v_enu0 - c.v_enu0) / h - (c.v_enu0 - m.v_enu0) / h).norm(), 1e-2) << what << " at t = " << t;
  // No kink in the angular rate either (the angular acceleration is continuous).
  EXPECT_LT(((p.w_eb_b - c.w_eb_b) / h - (c.w_eb_b - m.w_eb_b) / h).norm(), 1e-2) << what << " at t = " << t;
}

TEST(TrajectoryGenerator, ContinuousAcrossSegmentAndSpeedJoins) {
  const TrajectoryGenerator g(demo_trajectory_options());
  const auto joins_s = g.curvature_joins_s();
  ASSERT_GE(joins_s.size(), 6u);  // two turns of three pieces each, straights between
  for (double s : joins_s) {
    const double t = time_at_s(g, s);
    ASSERT_GT(g.sample(t).speed_m_s, 1.0);
    expect_continuous_at(g, t, "curvature join");
  }
  const auto joins_t = g.speed_joins_t();
  ASSERT_GE(joins_t.size(), 6u);
  for (double t : joins_t) expect_continuous_at(g, t, "speed join");
  // Ends of the lane changes and hills.
  for (double s : {40.0, 80.0, 420.0, 470.0, 340.0, 460.0}) expect_continuous_at(g, time_at_s(g, s), "lane change / hill end");
}

TEST(TrajectoryGenerator, DerivativesMatchFiniteDifferencesEverywhere) {
  const TrajectoryGenerator g(demo_trajectory_options());
  const double h = 1e-3;
  double max_v = 0.0, max_a = 0.0, max_w = 0.0, max_jump_a = 0.0;
  Eigen::Vector3d a_prev = g.sample(0.0).a_enu0;
  for (double t = 0.0; t <= g.duration_s(); t += 0.01) {
    const Truth c = g.sample(t), m = g.sample(t - h), p = g.sample(t + h);
    max_v = std::max(max_v, ((p.p_ecef - m.p_ecef) / (2 * h) - c.v_ecef).norm());
    max_a = std::max(max_a, ((p.v_ecef - m.v_ecef) / (2 * h) - c.a_ecef).norm());
    const Eigen::Vector3d w_fd = so3_log(m.R_e_b.transpose() * p.R_e_b) / (2 * h);
    max_w = std::max(max_w, (w_fd - c.w_eb_b).norm());
    max_jump_a = std::max(max_jump_a, (c.a_enu0 - a_prev).norm());
    a_prev = c.a_enu0;
  }
  EXPECT_LT(max_v, 1e-5);
  EXPECT_LT(max_a, 1e-4);
  EXPECT_LT(max_w, 1e-5);
  EXPECT_LT(max_jump_a, 0.1);  // 0.01 s steps: |jerk| < 10 m/s^3, no jumps
}

TEST(TrajectoryGenerator, SpeedReachesZeroAtStops) {
  const TrajectoryOptions o = demo_trajectory_options();
  const TrajectoryGenerator g(o);
  ASSERT_EQ(o.stops.size(), 1u);
  const double t_stop = time_at_s(g, o.stops[0].s_m);
  for (double dt : {0.0, 1.0, 0.5 * o.stops[0].duration_s, o.stops[0].duration_s - 1e-3}) {
    const Truth tr = g.sample(t_stop + dt);
    EXPECT_LT(tr.speed_m_s, 1e-9) << dt;
    EXPECT_LT(tr.a_enu0.norm(), 1e-9) << dt;
    EXPECT_NEAR(tr.s_m, o.stops[0].s_m, 1e-6);
  }
  EXPECT_GT(g.sample(t_stop + o.stops[0].duration_s + 3.0).speed_m_s, 0.1);
  EXPECT_GT(g.sample(t_stop - 3.0).speed_m_s, 0.1);
  // Start and end at rest, at the ends of the route.
  EXPECT_EQ(g.sample(0.5).speed_m_s, 0.0);
  const Truth end = g.sample(g.duration_s() - 0.5);
  EXPECT_LT(end.speed_m_s, 1e-9);
  EXPECT_NEAR(end.s_m, g.route_length_m(), 1e-6);
  // Cruise speed reached on a straight in the original lane; the speed profile holds for the centre line,
  // so a vehicle offset to the outside of a turn (the lane change at s = 40 m) goes faster by 1 + d/R.
  double vmax = 0.0;
  for (double t = 0.0; t < g.duration_s(); t += 0.05) vmax = std::max(vmax, g.sample(t).speed_m_s);
  EXPECT_GT(vmax, 0.99 * o.cruise_speed_m_s);
  EXPECT_LT(vmax, (1.0 + 3.5 / o.turn_radius_m) * 1.01 * o.cruise_speed_m_s);
  const Truth cruise = g.sample(time_at_s(g, 100.0));  // straight, between the ramps
  EXPECT_NEAR(cruise.speed_m_s, o.cruise_speed_m_s, 1e-9);
}

TEST(TrajectoryGenerator, HeadingAndPitchFollowTheVelocity) {
  const TrajectoryGenerator g(demo_trajectory_options());
  int moving = 0;
  double heading_change = 0.0, prev_heading = 0.0, max_roll = 0.0, max_pitch = 0.0;
  for (double t = 0.0; t < g.duration_s(); t += 0.1) {
    const Truth tr = g.sample(t);
    max_roll = std::max(max_roll, std::abs(tr.euler.roll));
    max_pitch = std::max(max_pitch, std::abs(tr.euler.pitch));
    if (tr.speed_m_s < 0.2) continue;
    ++moving;
    const Eigen::Vector3d x_b = tr.R_e_b.col(0);
    EXPECT_LT((x_b - tr.v_ecef.normalized()).norm(), 1e-9) << t;
    const Geodetic geo = geodetic_from_ecef(tr.p_ecef);
    const Eigen::Vector3d v_ned = R_ned_ecef(geo.lat, geo.lon) * tr.v_ecef;
    EXPECT_NEAR(wrap_pi(tr.euler.heading - std::atan2(v_ned.y(), v_ned.x())), 0.0, 1e-9) << t;
    EXPECT_NEAR(tr.euler.pitch, std::atan2(-v_ned.z(), std::hypot(v_ned.x(), v_ned.y())), 1e-9) << t;
    if (moving > 1) heading_change += wrap_pi(tr.euler.heading - prev_heading);
    prev_heading = tr.euler.heading;
  }
  EXPECT_GT(moving, 500);
  // Demo: right turn then left turn, back to north.
  EXPECT_NEAR(heading_change, 0.0, 1e-3);
  EXPECT_GT(max_roll, 0.01);   // coordinated-turn fraction 0.2
  EXPECT_GT(max_pitch, 0.03);  // hill: 6 m over 120 m
  // The last waypoint is reached (the route ends on the last leg; lane changes cancel).
  const Truth end = g.sample(g.duration_s());
  EXPECT_NEAR(end.p_enu0.x(), 200.0, 1e-6);
  EXPECT_NEAR(end.p_enu0.z(), 6.0, 1e-9);
}

TEST(TrajectoryGenerator, Deterministic) {
  const TrajectoryGenerator a(demo_trajectory_options()), b(demo_trajectory_options());
  for (double t : {0.0, 3.3, 17.25, 40.0, 77.7}) {
    const Truth x = a.sample(t), y = b.sample(t);
    EXPECT_EQ(x.p_ecef, y.p_ecef);
    EXPECT_EQ(x.v_ecef, y.v_ecef);
    EXPECT_EQ(x.a_ecef, y.a_ecef);
    EXPECT_EQ(x.R_e_b, y.R_e_b);
    EXPECT_EQ(x.w_eb_b, y.w_eb_b);
  }
}

TEST(TrajectoryGenerator, TruthTableAt200HzWritesAndReadsBack) {
  const TrajectoryGenerator g(demo_trajectory_options());
  const Trajectory tt = g.truth_table(200.0, 0.0, 10.0);
  ASSERT_EQ(tt.epochs.size(), 2001u);
  EXPECT_NEAR(tt.epochs[1].t - tt.epochs[0].t, 0.005, 1e-12);
  const auto dir = test::temp_dir("truth_table");
  const std::string path = (dir / "truth.csv").string();
  write_trajectory_csv(path, tt);
  const std::string full = (dir / "full.csv").string();
  write_truth_csv(full, g);
  const Trajectory all = read_trajectory_csv(full);
  EXPECT_EQ(all.epochs.size(), static_cast<size_t>(std::floor(g.duration_s() * 200.0 + 1e-9)) + 1);
  std::printf("demo drive: route %.1f m, %.1f s, %zu truth epochs at 200 Hz\n", g.route_length_m(), g.duration_s(), all.epochs.size());
  const Trajectory back = read_trajectory_csv(path);
  ASSERT_EQ(back.epochs.size(), tt.epochs.size());
  EXPECT_LT((back.epochs[1500].p_ecef - tt.epochs[1500].p_ecef).norm(), 1e-3);
  ASSERT_TRUE(back.epochs[1500].attitude.has_value());
  EXPECT_NEAR(back.epochs[1500].attitude->heading, tt.epochs[1500].attitude->heading, 1e-6);
}

TEST(TrajectoryGenerator, RejectsUnusableRoutes) {
  TrajectoryOptions o = demo_trajectory_options();
  o.waypoints_en_m = {{0.0, 0.0}};
  EXPECT_THROW(TrajectoryGenerator{o}, Error);
  o = demo_trajectory_options();
  o.waypoints_en_m = {{0.0, 0.0}, {0.0, 20.0}, {20.0, 20.0}};  // legs shorter than the turn set-back
  EXPECT_THROW(TrajectoryGenerator{o}, Error);
  o = demo_trajectory_options();
  o.stops = {{1e6, 1.0}};
  EXPECT_THROW(TrajectoryGenerator{o}, Error);
  o = demo_trajectory_options();
  o.lane_changes[0].length_m = 0.0;
  EXPECT_THROW(TrajectoryGenerator{o}, Error);
  o = demo_trajectory_options();
  o.waypoints_en_m = {{0.0, 0.0}, {0.0, 100.0}, {0.0, 0.0}};  // U-turn
  EXPECT_THROW(TrajectoryGenerator{o}, Error);
  // A straight route without turns, stops or lane changes works.
  o = demo_trajectory_options();
  o.waypoints_en_m = {{0.0, 0.0}, {100.0, 100.0}};
  o.stops.clear();
  o.lane_changes.clear();
  o.hills.clear();
  const TrajectoryGenerator g(o);
  EXPECT_NEAR(g.route_length_m(), std::sqrt(2.0) * 100.0, 1e-9);
  const Truth end = g.sample(g.duration_s());
  EXPECT_NEAR((end.p_enu0 - Eigen::Vector3d(100.0, 100.0, 0.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(end.euler.heading, kPi / 4, 1e-4);
}

}  // namespace
}  // namespace gilnav
