#include <gtest/gtest.h>

#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"

using namespace gilnav;

TEST(Rotation, ExpLogRoundTripNearZeroAndPi) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -2.0, 0.5).normalized();
  for (double angle : {0.0, 1e-12, 1e-9, 1e-6, 1e-3, 0.5, 2.0, kPi - 1e-3, kPi - 1e-6, kPi - 1e-9}) {
    const Eigen::Vector3d phi = axis * angle;
    const Eigen::Matrix3d R = so3_exp(phi);
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
    const Eigen::Vector3d back = so3_log(R);
    EXPECT_LT((back - phi).norm(), 1e-9 + 1e-6 * (angle > 3.0 ? 1.0 : 0.0)) << "angle " << angle;
    EXPECT_LT((so3_exp(back) - R).norm(), 1e-12) << "angle " << angle;
    const Eigen::Matrix3d Rq = quat_exp(phi).toRotationMatrix();
    EXPECT_LT((Rq - R).norm(), 1e-12);
  }
  // Exactly pi: the log returns an angle of pi about +-axis.
  const Eigen::Vector3d lp = so3_log(so3_exp(axis * kPi));
  EXPECT_NEAR(lp.norm(), kPi, 1e-9);
  EXPECT_NEAR(std::abs(lp.normalized().dot(axis)), 1.0, 1e-9);
}

TEST(Rotation, RightJacobianMatchesFiniteDifference) {
  const Eigen::Vector3d phi(0.3, -0.2, 0.9);
  const Eigen::Matrix3d Jr = so3_right_jacobian(phi);
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d[k] = 1e-7;
    // exp(phi + d) ~ exp(phi) exp(Jr d)
    const Eigen::Vector3d lhs = so3_log(so3_exp(phi).transpose() * so3_exp(phi + d)) / 1e-7;
    EXPECT_LT((lhs - Jr.col(k)).norm(), 1e-5);
  }
}

TEST(Rotation, EulerNavigationConventionHandWorked) {
  // Heading 90 deg (east), level: the body front axis points east, the right axis south, down down.
  Eigen::Matrix3d R = R_n_b_from_euler({0.0, 0.0, 90.0 * kDegToRad});
  EXPECT_LT((R * Eigen::Vector3d::UnitX() - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
  EXPECT_LT((R * Eigen::Vector3d::UnitY() - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-12);
  // Pitch 30 deg nose up, heading north: front = (cos30, 0, -sin30) in NED (up is -down).
  R = R_n_b_from_euler({0.0, 30.0 * kDegToRad, 0.0});
  EXPECT_LT((R * Eigen::Vector3d::UnitX() - Eigen::Vector3d(std::sqrt(3.0) / 2, 0, -0.5)).norm(), 1e-12);
  // Roll 90 deg right wing down: the right axis points down.
  R = R_n_b_from_euler({90.0 * kDegToRad, 0.0, 0.0});
  EXPECT_LT((R * Eigen::Vector3d::UnitY() - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);
  // Combined, worked by hand: heading 90, pitch 30: front = (0, cos30, -sin30).
  R = R_n_b_from_euler({0.0, 30.0 * kDegToRad, 90.0 * kDegToRad});
  EXPECT_LT((R * Eigen::Vector3d::UnitX() - Eigen::Vector3d(0, std::sqrt(3.0) / 2, -0.5)).norm(), 1e-12);
  // Round trip, heading in [0, 2 pi).
  const Euler e{-0.2, 0.4, 300.0 * kDegToRad};
  const Euler b = euler_from_R_n_b(R_n_b_from_euler(e));
  EXPECT_NEAR(b.roll, e.roll, 1e-12);
  EXPECT_NEAR(b.pitch, e.pitch, 1e-12);
  EXPECT_NEAR(b.heading, e.heading, 1e-12);
  EXPECT_GE(euler_from_R_n_b(R_n_b_from_euler({0, 0, -0.1})).heading, 0.0);
}

TEST(Rotation, WrapAndOrthonormalize) {
  EXPECT_NEAR(wrap_pi(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_pi(-kPi / 2 - 4 * kPi), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_pi(0.1), 0.1, 1e-15);
  Eigen::Matrix3d R = so3_exp(Eigen::Vector3d(0.1, 0.2, 0.3));
  R(0, 1) += 1e-4;
  const Eigen::Matrix3d O = orthonormalize(R);
  EXPECT_LT((O.transpose() * O - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(O.determinant(), 1.0, 1e-12);
}
