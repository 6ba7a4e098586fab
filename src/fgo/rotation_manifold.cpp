#include "rotation_manifold.hpp"

#include <Eigen/Geometry>

#include "gilnav/core/rotation.hpp"

namespace gilnav::fgo {

namespace {
using RowMajor43 = Eigen::Matrix<double, 4, 3, Eigen::RowMajor>;
using RowMajor34 = Eigen::Matrix<double, 3, 4, Eigen::RowMajor>;
}  // namespace

Eigen::Matrix<double, 4, 3> left_quaternion_plus_jacobian(const double* q) {
  const Eigen::Map<const Eigen::Vector3d> v(q);
  const double w = q[3];
  Eigen::Matrix<double, 4, 3> P;
  P.topRows<3>() = 0.5 * (w * Eigen::Matrix3d::Identity() - skew(v));
  P.bottomRows<1>() = -0.5 * v.transpose();
  return P;
}

bool LeftQuaternionManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Eigen::Map<const Eigen::Quaterniond> q(x);
  const Eigen::Map<const Eigen::Vector3d> d(delta);
  Eigen::Map<Eigen::Quaterniond> out(x_plus_delta);
  out = quat_exp(d) * q;
  return true;
}

bool LeftQuaternionManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<RowMajor43> J(jacobian);
  J = left_quaternion_plus_jacobian(x);
  return true;
}

bool LeftQuaternionManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Eigen::Map<const Eigen::Quaterniond> qy(y);
  const Eigen::Map<const Eigen::Quaterniond> qx(x);
  const double ny = qy.norm();
  const double nx = qx.norm();
  if (!(ny > 0.0) || !(nx > 0.0)) return false;
  const Eigen::Matrix3d R_y = qy.normalized().toRotationMatrix();
  const Eigen::Matrix3d R_x = qx.normalized().toRotationMatrix();
  Eigen::Map<Eigen::Vector3d> out(y_minus_x);
  out = so3_log(R_y * R_x.transpose());
  return true;
}

bool LeftQuaternionManifold::MinusJacobian(const double* x, double* jacobian) const {
  // d/dy log(y x^-1) at y = x: 2 vec(dy x^-1) for a unit x. Written with pinv(PlusJacobian) so that
  // MinusJacobian * PlusJacobian = I for any |x| (for a unit x it is the 2 [w I + [v]x, -v] of the header).
  const double n2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
  if (!(n2 > 0.0)) return false;
  Eigen::Map<RowMajor34> J(jacobian);
  J = (4.0 / n2) * left_quaternion_plus_jacobian(x).transpose();
  return true;
}

}  // namespace gilnav::fgo
