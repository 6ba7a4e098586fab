#include "pose_manifold.hpp"

#include "gilnav/core/rotation.hpp"

namespace gilnav::fgo {

Eigen::Matrix<double, 4, 3> quaternion_plus_jacobian(const Eigen::Quaterniond& q) {
  // d/dd (exp(d) q) = 1/2 [d, 0] (x) q at d = 0 (quaternion product, pure quaternion d / 2).
  Eigen::Matrix<double, 4, 3> Q;
  for (int k = 0; k < 3; ++k) {
    Eigen::Quaterniond e(0.0, 0.0, 0.0, 0.0);
    e.vec()[k] = 0.5;
    Q.col(k) = (e * q).coeffs();
  }
  return Q;
}

void set_pose(const Eigen::Matrix3d& R_e_b, const Eigen::Vector3d& p_ecef, double* x) {
  Eigen::Quaterniond q(R_e_b);
  q.normalize();
  x[0] = q.x();
  x[1] = q.y();
  x[2] = q.z();
  x[3] = q.w();
  x[4] = p_ecef.x();
  x[5] = p_ecef.y();
  x[6] = p_ecef.z();
}

bool PoseManifold::Plus(const double* x, const double* delta, double* out) const {
  const Eigen::Vector3d dth(delta[0], delta[1], delta[2]);
  const Eigen::Matrix3d R = so3_exp(dth) * pose_rotation(x);
  set_pose(R, pose_position(x) + Eigen::Vector3d(delta[3], delta[4], delta[5]), out);
  // Keep the hemisphere of x (the same rotation; smooth for Ceres' numeric checks).
  const double dot = out[0] * x[0] + out[1] * x[1] + out[2] * x[2] + out[3] * x[3];
  if (dot < 0.0)
    for (int i = 0; i < 4; ++i) out[i] = -out[i];
  return true;
}

bool PoseManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.block<4, 3>(0, 0) = quaternion_plus_jacobian(pose_quaternion(x));
  J.block<3, 3>(4, 3).setIdentity();
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* out) const {
  const Eigen::Vector3d dth = so3_log(pose_rotation(y) * pose_rotation(x).transpose());
  const Eigen::Vector3d dp = pose_position(y) - pose_position(x);
  for (int i = 0; i < 3; ++i) {
    out[i] = dth[i];
    out[3 + i] = dp[i];
  }
  return true;
}

bool PoseManifold::MinusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.block<3, 4>(0, 0) = 4.0 * quaternion_plus_jacobian(pose_quaternion(x)).transpose();
  J.block<3, 3>(3, 4).setIdentity();
  return true;
}

void pose_ambient_jacobian_dynamic(const double* x, const Eigen::Ref<const Eigen::MatrixXd>& J_tan, double* J_amb) {
  const Eigen::Matrix<double, 4, 3> Q = quaternion_plus_jacobian(pose_quaternion(x));
  const Eigen::Index rows = J_tan.rows();
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>> J(J_amb, rows, 7);
  J.leftCols<4>() = 4.0 * J_tan.leftCols<3>() * Q.transpose();
  J.rightCols<3>() = J_tan.rightCols<3>();
}

}  // namespace gilnav::fgo
