// The factor graph's cost functions: analytic Jacobians against Ceres' numeric differentiation
// (ceres::GradientChecker, through the pose manifold), and residuals that vanish at the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <utility>

#include "../src/fgo/factors.hpp"
#include "../src/fgo/pose_manifold.hpp"
#include "gradient_check.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/ins/mechanization.hpp"

namespace gilnav::fgo {
namespace {

// A pose near an urban ECEF position with a generic attitude.
void make_pose(double* x, const Eigen::Vector3d& rpy, const Eigen::Vector3d& p) { set_pose(so3_exp(rpy), p, x); }

bool check(const ceres::CostFunction& f, const std::vector<const ceres::Manifold*>& manifolds, std::vector<double*> params,
           double tol, std::string* err) {
  return test::gradient_check(f, manifolds, std::move(params), tol, err);
}

TEST(FgoFactors, PoseManifoldPlusMinusRoundTrip) {
  PoseManifold m;
  double x[7], y[7], d[6] = {0.01, -0.02, 0.03, 1.5, -2.0, 0.5}, back[6];
  make_pose(x, Eigen::Vector3d(0.3, -0.2, 1.1), Eigen::Vector3d(-240.0, 530.0, 24.0));
  m.Plus(x, d, y);
  m.Minus(y, x, back);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(back[i], d[i], 1e-9) << i;
}

TEST(FgoFactors, LidarPairJacobiansMatchNumeric) {
  Extrinsic ext;
  ext.R_b_l = so3_exp(Eigen::Vector3d(0.01, 0.02, 1.5));
  ext.p_b_l = Eigen::Vector3d(0.3, 0.0, -1.2);
  std::vector<LidarCorrespondence> corr;
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 5.0);
  for (int k = 0; k < 6; ++k) {
    LidarCorrespondence c;
    c.x_l = Eigen::Vector3d(n(rng), n(rng), n(rng) * 0.3);
    c.is_line = k % 2 == 0;
    c.line.a = Eigen::Vector3d(n(rng), n(rng), n(rng));
    c.line.u = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    c.plane.a = Eigen::Vector3d(n(rng), n(rng), n(rng));
    c.plane.n = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    corr.push_back(c);
  }
  // Huber at 2 sigma: the residuals here are metres (sigma 0.1 / 0.2 m), most are beyond it: both branches.
  LidarPairFactor f(corr, ext, 0.1, 0.2, 1e9);     // no Huber: the plain residuals
  LidarPairFactor fh(corr, ext, 0.1, 0.2, 20.0);   // Huber active on most rows
  double pi[7], pj[7];
  make_pose(pi, Eigen::Vector3d(0.3, -0.2, 1.1), Eigen::Vector3d(-240.0, 530.0, 24.0));
  make_pose(pj, Eigen::Vector3d(0.31, -0.19, 1.15), Eigen::Vector3d(-239.0, 529.5, 24.2));
  PoseManifold m;
  std::string err;
  EXPECT_TRUE(check(f, {&m, &m}, {pi, pj}, 1e-6, &err)) << err;
  err.clear();
  // The square-root transform is strongly curved: central differences of step 1e-7 x |x| agree to ~1e-4.
  EXPECT_TRUE(check(fh, {&m, &m}, {pi, pj}, 1e-3, &err)) << err;
}

TEST(FgoFactors, PositionFactorJacobianMatchesNumeric) {
  PositionFactor f(Eigen::Vector3d(-239.0, 530.0, 22.0), Eigen::Vector3d(0.04, 0.09, 0.25).asDiagonal(), Eigen::Vector3d(0.5, -0.2, -1.5));
  double p[7];
  make_pose(p, Eigen::Vector3d(0.3, -0.2, 1.1), Eigen::Vector3d(-240.0, 530.0, 24.0));
  PoseManifold m;
  std::string err;
  EXPECT_TRUE(check(f, {&m}, {p}, 1e-6, &err)) << err;
}

TEST(FgoFactors, NavPriorJacobianMatchesNumericAndVanishesAtX0) {
  NavState x0;
  x0.R_e_b = so3_exp(Eigen::Vector3d(0.3, -0.2, 1.1));
  x0.p_ecef = Eigen::Vector3d(-240.0, 530.0, 24.0);
  x0.v_ecef = Eigen::Vector3d(3, -4, 0.5);
  x0.b_a = Eigen::Vector3d(0.01, -0.02, 0.03);
  x0.b_g = Eigen::Vector3d(1e-4, 2e-4, -1e-4);
  Eigen::Matrix<double, 15, 15> P = Eigen::Matrix<double, 15, 15>::Identity() * 0.01;
  P(0, 1) = P(1, 0) = 0.004;
  NavPriorFactor f(x0, P);
  double pose[7], sb[9];
  blocks_from_nav(x0, pose, sb);
  double r[15];
  const double* params[2] = {pose, sb};
  ASSERT_TRUE(f.Evaluate(params, r, nullptr));
  for (double v : r) EXPECT_NEAR(v, 0.0, 1e-9);
  NavState x = x0;
  x.R_e_b = so3_exp(Eigen::Vector3d(0.05, -0.03, 0.02)) * x0.R_e_b;
  x.p_ecef += Eigen::Vector3d(1, 2, 3);
  blocks_from_nav(x, pose, sb);
  PoseManifold m;
  std::string err;
  EXPECT_TRUE(check(f, {&m, nullptr}, {pose, sb}, 1e-6, &err)) << err;
}

}  // namespace
}  // namespace gilnav::fgo
