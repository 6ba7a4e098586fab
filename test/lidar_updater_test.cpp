// The MSCKF LiDAR updater on synthetic frames: a street (ground, two facades, a far wall, vertical
// edges) seen from two poses; the newest clone's error is corrected towards the truth, degenerate
// scenes update only the directions they constrain, the window stays bounded.
#include <gtest/gtest.h>

#include <random>

#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/filter/ekf_state.hpp"
#include "gilnav/filter/lidar_updater.hpp"
#include "gilnav/ins/nav_state.hpp"

namespace gilnav {
namespace {

const Eigen::Vector3d kOrigin(-2268026.8, 5009130.0, 3221132.4);  // ECEF-sized world coordinates

struct World {
  std::vector<Eigen::Vector3d> planes, edges;
};

// A street along x in a local frame: ground z = -1.8, facades y = +-9, far wall x = 35 (optional),
// poles every 7 m. Rotated into a tilted "world" and placed at ECEF-sized coordinates.
World street(bool walls, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 0.01);
  World w;
  auto add = [&](std::vector<Eigen::Vector3d>& v, const Eigen::Vector3d& p) { v.push_back(p + Eigen::Vector3d(n(rng), n(rng), n(rng))); };
  for (double x = -20; x <= 30; x += 0.5)
    for (double y = -8.5; y <= 8.5; y += 0.5) add(w.planes, {x, y, -1.8});
  if (walls) {
    for (double x = -20; x <= 30; x += 0.5)
      for (double z = -1.5; z <= 8; z += 0.5) {
        add(w.planes, {x, 9.0, z});
        add(w.planes, {x, -9.0, z});
      }
    for (double y = -8.5; y <= 8.5; y += 0.5)
      for (double z = -1.5; z <= 8; z += 0.5) add(w.planes, {35.0, y, z});
    for (double x = -14; x <= 28; x += 7)
      for (double z = -1.5; z <= 4; z += 0.1) {
        add(w.edges, {x, 7.0, z});
        add(w.edges, {x + 3.5, -7.0, z});
      }
  }
  return w;
}

const Eigen::Matrix3d kR_world = so3_exp(Eigen::Vector3d(0.3, -0.5, 1.1));  // local street -> world axes

Pose3d world_pose(const Eigen::Vector3d& p_local, double yaw) {
  Pose3d p;
  p.R = kR_world * so3_exp(Eigen::Vector3d(0, 0, yaw));
  p.p = kOrigin + kR_world * p_local;
  return p;
}

// The world's points (local street coordinates) in the LiDAR frame of a body pose.
FeatureCloud observe(const World& w, const Pose3d& pose, const Extrinsic& ext) {
  FeatureCloud f;
  auto to_l = [&](const Eigen::Vector3d& local) {
    const Eigen::Vector3d X = kOrigin + kR_world * local;
    return Eigen::Vector3d(ext.R_b_l.transpose() * (pose.R.transpose() * (X - pose.p) - ext.p_b_l));
  };
  for (const auto& p : w.planes) f.planes.push_back(to_l(p));
  for (const auto& p : w.edges) f.edges.push_back(to_l(p));
  return f;
}

Extrinsic lidar_on_roof() {
  Extrinsic e;
  e.R_b_l = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  e.p_b_l = Eigen::Vector3d(0.2, 0.0, -1.5);
  return e;
}

// INS block with a small covariance (the first clone is known to 1 mm / 0.001 deg).
EkfState ins_state() {
  EkfState s(15 + 6 * 8);
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(15, 15) * 1e-12;
  s.add_block({kBlockIns, 0}, 15, P);
  return s;
}

// Grows the INS attitude / position covariance (what the propagation between two frames would do).
void grow(EkfState& s, double att_sigma_rad, double pos_sigma_m) {
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(15, 15), Q = Eigen::MatrixXd::Zero(15, 15);
  Q.block<3, 3>(ins_idx::kAtt, ins_idx::kAtt).diagonal().setConstant(att_sigma_rad * att_sigma_rad);
  Q.block<3, 3>(ins_idx::kPos, ins_idx::kPos).diagonal().setConstant(pos_sigma_m * pos_sigma_m);
  s.propagate_block({kBlockIns, 0}, Phi, Q);
}

LidarUpdateOptions options() {
  LidarUpdateOptions o;
  o.sigma_line_m = 0.02;
  o.sigma_plane_m = 0.02;
  return o;
}

TEST(LidarUpdater, CorrectsTheNewestCloneTowardsTheTruth) {
  const World w = street(true, 1);
  const Extrinsic ext = lidar_on_roof();
  LidarUpdater up(options(), ext);
  EkfState s = ins_state();
  const Pose3d truth0 = world_pose({0, 0, 0}, 0.0), truth1 = world_pose({1.0, 0.05, 0.02}, 0.01);
  const GpsTime t0 = GpsTime::from_week_tow(2200, 1000.0);
  LidarFrameResult r = up.process(s, t0, truth0.R, truth0.p, ins_idx::kAtt, ins_idx::kPos, observe(w, truth0, ext));
  EXPECT_EQ(r.outcome, LidarFrameResult::Outcome::FirstFrame);
  grow(s, 0.5 * kDegToRad, 0.2);
  // The INS prediction of the second pose is off by 8 cm and 0.3 deg.
  const Eigen::Vector3d dp_true(0.05, -0.06, 0.03), dth_true = Eigen::Vector3d(0.1, -0.2, 0.2) * kDegToRad;
  const Eigen::Matrix3d R_pred = so3_exp(-dth_true) * truth1.R;
  const Eigen::Vector3d p_pred = truth1.p - dp_true;
  r = up.process(s, t0 + 0.1, R_pred, p_pred, ins_idx::kAtt, ins_idx::kPos, observe(w, truth1, ext));
  ASSERT_EQ(r.outcome, LidarFrameResult::Outcome::Applied) << lidar_outcome_name(r.outcome);
  EXPECT_EQ(r.degenerate_directions, 0);
  EXPECT_GT(r.correspondences, 1000);
  EXPECT_EQ(r.rows, 6);
  // dx of the INS block (= the newest clone, correlated through the augmentation) recovers the error.
  const Eigen::Vector3d dth = s.dx().segment<3>(ins_idx::kAtt), dp = s.dx().segment<3>(ins_idx::kPos);
  EXPECT_LT((dp - dp_true).norm(), 0.01) << dp.transpose();
  EXPECT_LT((dth - dth_true).norm() * kRadToDeg, 0.02) << (dth * kRadToDeg).transpose();
  // Posterior: the relative pose is known to millimetres.
  EXPECT_LT(std::sqrt(s.P()(ins_idx::kPos, ins_idx::kPos)), 0.01);
  EXPECT_TRUE(s.healthy());
}

TEST(LidarUpdater, OpenGroundUpdatesOnlyTheDirectionsItConstrains) {
  const World w = street(false, 2);  // ground only: height, roll, pitch; no x, y, yaw
  const Extrinsic ext = lidar_on_roof();
  LidarUpdater up(options(), ext);
  EkfState s = ins_state();
  const Pose3d truth0 = world_pose({0, 0, 0}, 0.0), truth1 = world_pose({1.0, 0.0, 0.0}, 0.0);
  const GpsTime t0 = GpsTime::from_week_tow(2200, 1000.0);
  up.process(s, t0, truth0.R, truth0.p, ins_idx::kAtt, ins_idx::kPos, observe(w, truth0, ext));
  grow(s, 0.5 * kDegToRad, 0.2);
  const Eigen::Vector3d dp_local(0.1, 0.1, 0.05);  // along the street, across, up (local frame)
  const Eigen::Vector3d p_pred = truth1.p - kR_world * dp_local;
  const LidarFrameResult r = up.process(s, t0 + 0.1, truth1.R, p_pred, ins_idx::kAtt, ins_idx::kPos, observe(w, truth1, ext));
  ASSERT_EQ(r.outcome, LidarFrameResult::Outcome::Applied);
  EXPECT_EQ(r.degenerate_directions, 3);
  EXPECT_EQ(r.degenerate_pairs, 1);
  EXPECT_EQ(r.rows, 3);
  const Eigen::Vector3d dp = kR_world.transpose() * s.dx().segment<3>(ins_idx::kPos);
  EXPECT_NEAR(dp.z(), 0.05, 0.005);          // height: corrected
  EXPECT_LT(std::abs(dp.x()), 0.01);         // along and across the street: not touched
  EXPECT_LT(std::abs(dp.y()), 0.01);
  // and their uncertainty stays that of the prediction
  const Eigen::Matrix3d P = kR_world.transpose() * s.P().block<3, 3>(ins_idx::kPos, ins_idx::kPos) * kR_world;
  EXPECT_GT(std::sqrt(P(0, 0)), 0.15);
  EXPECT_LT(std::sqrt(P(2, 2)), 0.01);
}

TEST(LidarUpdater, WindowIsBoundedAndTheOldestCloneMarginalised) {
  const World w = street(true, 3);
  const Extrinsic ext = lidar_on_roof();
  LidarUpdateOptions o = options();
  o.window_size = 4;
  LidarUpdater up(o, ext);
  EkfState s = ins_state();
  const GpsTime t0 = GpsTime::from_week_tow(2200, 1000.0);
  for (int k = 0; k < 9; ++k) {
    const Pose3d p = world_pose({0.8 * k, 0.0, 0.0}, 0.002 * k);
    const LidarFrameResult r = up.process(s, t0 + 0.1 * k, p.R, p.p, ins_idx::kAtt, ins_idx::kPos, observe(w, p, ext));
    if (k > 0) {
      EXPECT_EQ(r.outcome, LidarFrameResult::Outcome::Applied) << k;
      EXPECT_EQ(r.pairs, std::min(k, 3));
    }
    up.fold(s);
    s.clear_dx();
    grow(s, 0.1 * kDegToRad, 0.05);
    EXPECT_LE(up.clones(), 4);
    EXPECT_EQ(s.dim(), 15 + 6 * up.clones());
  }
  EXPECT_EQ(up.clones(), 4);
  up.drop_all(s);
  EXPECT_EQ(up.clones(), 0);
  EXPECT_EQ(s.dim(), 15);
}

TEST(LidarUpdater, GrossPoseErrorIsRejectedNotApplied) {
  const World w = street(true, 4);
  const Extrinsic ext = lidar_on_roof();
  LidarUpdater up(options(), ext);
  EkfState s = ins_state();
  const Pose3d truth0 = world_pose({0, 0, 0}, 0.0), truth1 = world_pose({1.0, 0.0, 0.0}, 0.0);
  const GpsTime t0 = GpsTime::from_week_tow(2200, 1000.0);
  up.process(s, t0, truth0.R, truth0.p, ins_idx::kAtt, ins_idx::kPos, observe(w, truth0, ext));
  grow(s, 0.01 * kDegToRad, 0.002);  // the filter is (wrongly) sure of its prediction
  const Eigen::Vector3d p_pred = truth1.p - kR_world * Eigen::Vector3d(0.0, 0.0, 0.3);  // 30 cm off in height
  const LidarFrameResult r = up.process(s, t0 + 0.1, truth1.R, p_pred, ins_idx::kAtt, ins_idx::kPos, observe(w, truth1, ext));
  // The per-correspondence gate caught the ground rows (they see the height); the facade rows, blind
  // to it, agree and may pass: whatever was applied did not move the height.
  EXPECT_GT(r.gated + r.outliers, 1000);
  const Eigen::Vector3d dp = kR_world.transpose() * s.dx().segment<3>(ins_idx::kPos);
  EXPECT_LT(std::abs(dp.z()), 0.01);
}

}  // namespace
}  // namespace gilnav
