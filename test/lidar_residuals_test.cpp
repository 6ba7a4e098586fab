// Point-to-line / point-to-plane residuals (lidar/feature_residuals.hpp): every Jacobian against central
// finite differences of the error convention R_true = so3_exp(dtheta) R, p_true = p + dp, with ECEF-size
// positions and a non-identity extrinsic.
#include <gtest/gtest.h>

#include <random>

#include "gilnav/core/rotation.hpp"
#include "gilnav/lidar/feature_residuals.hpp"

using namespace gilnav;

namespace {

struct Case {
  Pose3d pi, pj;
  Extrinsic ext;
  Eigen::Vector3d x;
};

Case make_case(std::mt19937& rng, bool ecef) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto vec = [&](double s) -> Eigen::Vector3d { return Eigen::Vector3d(u(rng), u(rng), u(rng)) * s; };
  Case c;
  const Eigen::Vector3d base = ecef ? Eigen::Vector3d(-2.4e6, 5.38e6, 2.42e6) : Eigen::Vector3d::Zero();  // ~6.4e6 m
  c.pi.R = so3_exp(vec(3.0));
  c.pi.p = base + vec(50.0);
  c.pj.R = so3_exp(vec(3.0));
  c.pj.p = c.pi.p + vec(2.0);
  Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();  // upright LiDAR on an FRD body
  flip(1, 1) = flip(2, 2) = -1.0;
  c.ext.R_b_l = so3_exp(Eigen::Vector3d(0.02, -0.03, 1.2)) * flip;
  c.ext.p_b_l = Eigen::Vector3d(0.3, -0.1, -1.5);
  c.x = vec(30.0);
  return c;
}

Pose3d perturb(const Pose3d& p, int k, double h) {
  Pose3d q = p;
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  d(k % 3) = h;
  if (k < 3)
    q.R = so3_exp(d) * p.R;
  else
    q.p = p.p + d;
  return q;
}

// Central differences of f (any fixed-size vector of pose i, pose j) over the 6 error columns of a pose.
template <int R, class F>
void check_jacobian(const Case& c, bool wrt_i, const Eigen::Matrix<double, R, 6>& J, F f, double tol) {
  for (int k = 0; k < 6; ++k) {
    const double h = k < 3 ? 1e-6 : 1e-4;
    const Pose3d ip = wrt_i ? perturb(c.pi, k, h) : c.pi, im = wrt_i ? perturb(c.pi, k, -h) : c.pi;
    const Pose3d jp = wrt_i ? c.pj : perturb(c.pj, k, h), jm = wrt_i ? c.pj : perturb(c.pj, k, -h);
    const Eigen::Matrix<double, R, 1> num = (f(ip, jp) - f(im, jm)) / (2 * h);
    for (int r = 0; r < R; ++r)
      EXPECT_NEAR(J(r, k), num(r), tol * std::max(1.0, std::abs(num(r)))) << (wrt_i ? "J_i" : "J_j") << " row " << r << " col " << k;
  }
}

}  // namespace

TEST(LidarResiduals, PointInFrameJacobiansMatchFiniteDifferences) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Case c = make_case(rng, trial % 2 == 1);
    Eigen::Matrix<double, 3, 6> Ji, Jj;
    const Eigen::Vector3d q = point_in_frame_jacobians(c.pi, c.pj, c.ext, c.x, &Ji, &Jj);
    EXPECT_LT((q - point_in_frame(c.pi, c.pj, c.ext, c.x)).norm(), 1e-12);
    auto f = [&](const Pose3d& a, const Pose3d& b) { return point_in_frame(a, b, c.ext, c.x); };
    check_jacobian<3>(c, true, Ji, f, 2e-6);
    check_jacobian<3>(c, false, Jj, f, 2e-6);
  }
}

TEST(LidarResiduals, PointInFrameIsExactAtEcefPositions) {
  // The same relative geometry at the origin and at ECEF size gives the same q to well under a micrometre.
  std::mt19937 rng(3);
  Case c = make_case(rng, false);
  const Eigen::Vector3d q0 = point_in_frame(c.pi, c.pj, c.ext, c.x);
  const Eigen::Vector3d shift(-2.4e6, 5.38e6, 2.42e6);
  c.pi.p += shift;
  c.pj.p += shift;
  EXPECT_LT((point_in_frame(c.pi, c.pj, c.ext, c.x) - q0).norm(), 1e-6);
  // The identity poses and extrinsic give back x.
  EXPECT_LT((point_in_frame(Pose3d(), Pose3d(), Extrinsic(), c.x) - c.x).norm(), 1e-12);
}

TEST(LidarResiduals, LineAndPlaneJacobiansMatchFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Case c = make_case(rng, trial % 2 == 0);
    const Eigen::Vector3d q = point_in_frame(c.pi, c.pj, c.ext, c.x);
    LineFeature line;
    line.u = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    line.a = q + Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.3;
    PlaneFeature plane;
    plane.n = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    plane.a = q + Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.3;
    Eigen::Matrix<double, 2, 6> Hli, Hlj;
    Eigen::Matrix<double, 1, 6> Hpi, Hpj;
    const Eigen::Vector2d rl = point_to_line_residual(c.pi, c.pj, c.ext, c.x, line, &Hli, &Hlj);
    const double rp = point_to_plane_residual(c.pi, c.pj, c.ext, c.x, plane, &Hpi, &Hpj);
    const Eigen::Matrix<double, 3, 2> N = line_normals(line.u);
    EXPECT_LT((rl - N.transpose() * (q - line.a)).norm(), 1e-9);
    EXPECT_NEAR(rp, plane.n.dot(q - plane.a), 1e-9);
    // The line residual's norm is the distance from the line.
    const Eigen::Vector3d d = q - line.a;
    EXPECT_NEAR(rl.norm(), (d - d.dot(line.u) * line.u).norm(), 1e-9);
    auto fl = [&](const Pose3d& a, const Pose3d& b) { return point_to_line_residual(a, b, c.ext, c.x, line, nullptr, nullptr); };
    auto fp = [&](const Pose3d& a, const Pose3d& b) {
      return Eigen::Matrix<double, 1, 1>(point_to_plane_residual(a, b, c.ext, c.x, plane, nullptr, nullptr));
    };
    check_jacobian<2>(c, true, Hli, fl, 2e-6);
    check_jacobian<2>(c, false, Hlj, fl, 2e-6);
    check_jacobian<1>(c, true, Hpi, fp, 2e-6);
    check_jacobian<1>(c, false, Hpj, fp, 2e-6);
  }
}

TEST(LidarResiduals, LineNormalsAreOrthonormalAndDeterministic) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d dir = k < 3 ? Eigen::Vector3d::Unit(k) : Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Matrix<double, 3, 2> N = line_normals(dir);
    EXPECT_LT((N.transpose() * N - Eigen::Matrix2d::Identity()).norm(), 1e-12);
    EXPECT_LT((N.transpose() * dir).norm(), 1e-12);
    EXPECT_EQ(N, line_normals(dir));
  }
}

TEST(LidarResiduals, NullJacobianPointersAreAllowed) {
  std::mt19937 rng(9);
  const Case c = make_case(rng, true);
  Eigen::Matrix<double, 3, 6> J;
  EXPECT_NO_THROW(point_in_frame_jacobians(c.pi, c.pj, c.ext, c.x, nullptr, &J));
  EXPECT_NO_THROW(point_in_frame_jacobians(c.pi, c.pj, c.ext, c.x, &J, nullptr));
  const PlaneFeature pl;
  const LineFeature ln;
  EXPECT_TRUE(std::isfinite(point_to_plane_residual(c.pi, c.pj, c.ext, c.x, pl, nullptr, nullptr)));
  EXPECT_TRUE(point_to_line_residual(c.pi, c.pj, c.ext, c.x, ln, nullptr, nullptr).allFinite());
}
