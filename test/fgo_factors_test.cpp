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
#include "gilnav/ins/ins_options.hpp"
#include "gilnav/ins/preintegration.hpp"
#include "gilnav/gnss/ppp_model.hpp"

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

TEST(FgoFactors, ImuFactorJacobiansMatchNumeric) {
  InsNoise n = InsNoise::mems();
  ImuPreintegration pre(PreintegrationNoise::from(n), 400);
  NavState s0;
  s0.R_e_b = so3_exp(Eigen::Vector3d(0.3, -0.2, 1.1));
  s0.p_ecef = Eigen::Vector3d(-240.0, 530.0, 24.0);  // (numerics of the check; the model does not care)
  s0.v_ecef = Eigen::Vector3d(5, -3, 0.2);
  s0.b_a = Eigen::Vector3d(0.01, -0.02, 0.015);
  s0.b_g = Eigen::Vector3d(1e-4, -2e-4, 5e-5);
  const GpsTime t0 = GpsTime::from_seconds(1.3e9);
  pre.reset(t0, s0.b_a, s0.b_g);
  for (int k = 1; k <= 40; ++k) {
    const double t = 0.005 * k;
    pre.integrate(from_rates(t0 + t, 0.005, Eigen::Vector3d(0.1 * std::sin(t), 0.05, 0.3), Eigen::Vector3d(0.5, 0.2 * std::cos(t), -9.8)));
  }
  NavState s1 = preintegration_predict(pre, s0);
  s1.p_ecef += Eigen::Vector3d(0.05, -0.02, 0.01);  // off the prediction: residual not zero
  s1.R_e_b = so3_exp(Eigen::Vector3d(0.002, 0.0, -0.001)) * s1.R_e_b;
  s1.b_g += Eigen::Vector3d(1e-5, 0, 0);
  double pi[7], sbi[9], pj[7], sbj[9];
  blocks_from_nav(s0, pi, sbi);
  blocks_from_nav(s1, pj, sbj);
  ImuFactor f(&pre);
  PoseManifold m;
  std::string err;
  // Whitened residuals of size 1e3-1e6 (the bias rows' information is huge): relative 1e-4.
  EXPECT_TRUE(check(f, {&m, nullptr, &m, nullptr}, {pi, sbi, pj, sbj}, 1e-4, &err)) << err;
}

TEST(FgoFactors, NhcAndZeroVelocityJacobiansMatchNumeric) {
  NhcFactor f(0.1, 0.2);
  double p[7], sb[9] = {5, -3, 0.2, 0, 0, 0, 0, 0, 0};
  make_pose(p, Eigen::Vector3d(0.3, -0.2, 1.1), Eigen::Vector3d(-240.0, 530.0, 24.0));
  PoseManifold m;
  std::string err;
  EXPECT_TRUE(check(f, {&m, nullptr}, {p, sb}, 1e-6, &err)) << err;
  ZeroVelocityFactor z(0.05);
  err.clear();
  EXPECT_TRUE(check(z, {nullptr}, {sb}, 1e-6, &err)) << err;
}

TEST(FgoFactors, PppFactorJacobiansMatchNumeric) {
  PppModelOptions mo;
  mo.satellite_antenna = false;
  mo.receiver_antenna = false;
  const Eigen::Vector3d p_rcv(-2268027.0, 5009130.0, 3221133.0);
  const GpsTime t = GpsTime::from_seconds(1.3e9);
  IfObservation o;
  o.sat = *SatId::parse("G05");
  o.st.p_ecef = p_rcv.normalized() * 2.6e7 + Eigen::Vector3d(3e6, -2e6, 1e6);
  o.st.dt_s = 1e-4;
  o.f1_hz = 1575.42e6;
  o.f2_hz = 1227.60e6;
  o.code_if_m = (o.st.p_ecef - p_rcv).norm() + 10.0;
  o.phase_if_m = o.code_if_m + 3.0;
  ZenithDelays z;
  z.zhd_m = 2.3;
  IfWeights w;
  w.var_code = 0.09;
  w.var_phase = 1e-4;
  double pose[7], clock[1] = {2.0}, zwd[1] = {0.1}, amb[1] = {3.5};
  set_pose(so3_exp(Eigen::Vector3d(0.3, -0.2, 1.1)), p_rcv, pose);
  PoseManifold m;
  std::string err;
  // The model's attitude dependence through the antenna offsets and the wind-up is left out of the
  // Jacobian (ppp_prediction.hpp): with both off here, the check is exact to the ECEF numerics.
  mo.wind_up = false;
  PppModel model_nw(mo, nullptr, "", Eigen::Vector3d::Zero());
  PppFactor g(&model_nw, model_nw.begin_epoch(t, p_rcv), o, 0.0, false, z, Eigen::Vector3d(0.2, -0.1, -1.0), w);
  EXPECT_TRUE(check(g, {&m, nullptr, nullptr, nullptr}, {pose, clock, zwd, amb}, 1e-4, &err)) << err;
}

}  // namespace
}  // namespace gilnav::fgo
