// The keyframe pose of the factor graph as one Ceres parameter block: ambient [q_x, q_y, q_z, q_w, p_x,
// p_y, p_z] (Eigen's quaternion storage for R_e_b, then p_ecef), tangent [dtheta, dp] in the INS's error
// convention (include/gilnav/ins/nav_state.hpp): R_true = so3_exp(dtheta) R, p_true = p + dp, dtheta in
// ECEF. The tangent order is the one of the LiDAR residuals' 6 pose columns (lidar/feature_residuals.hpp),
// so their Jacobians are used as they are.
//
// Cost functions compute Jacobians in the tangent space and write the ambient Jacobian
//   J_amb = [4 J_theta Q', J_p]       with Q = d(so3_exp(d) q)/dd at d = 0 (4x3, Q'Q = I/4 for a unit q)
// so that J_amb * PlusJacobian = [J_theta, J_p] exactly: what Ceres uses, and what its GradientChecker
// compares against numeric differentiation through Plus.
#pragma once

#include <ceres/manifold.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gilnav::fgo {

constexpr int kPoseAmbient = 7, kPoseTangent = 6;
constexpr int kSpeedBias = 9;  // [v_ecef (3), b_a (3), b_g (3)]

class PoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kPoseAmbient; }
  int TangentSize() const override { return kPoseTangent; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;  // 7x6 row-major
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;  // 6x7 row-major
};

// The 4x3 derivative of so3_exp(d) q (coefficients x, y, z, w) at d = 0.
Eigen::Matrix<double, 4, 3> quaternion_plus_jacobian(const Eigen::Quaterniond& q);

inline Eigen::Quaterniond pose_quaternion(const double* x) { return Eigen::Quaterniond(x[3], x[0], x[1], x[2]).normalized(); }
inline Eigen::Matrix3d pose_rotation(const double* x) { return pose_quaternion(x).toRotationMatrix(); }
inline Eigen::Vector3d pose_position(const double* x) { return Eigen::Vector3d(x[4], x[5], x[6]); }
void set_pose(const Eigen::Matrix3d& R_e_b, const Eigen::Vector3d& p_ecef, double* x);

// Writes the ambient Jacobian (rows x 7, row-major, at J_amb) of a tangent Jacobian (rows x 6) at pose x.
template <int Rows>
void pose_ambient_jacobian(const double* x, const Eigen::Matrix<double, Rows, 6>& J_tan, double* J_amb) {
  const Eigen::Matrix<double, 4, 3> Q = quaternion_plus_jacobian(pose_quaternion(x));
  Eigen::Map<Eigen::Matrix<double, Rows, 7, Eigen::RowMajor>> J(J_amb);
  J.template leftCols<4>() = 4.0 * J_tan.template leftCols<3>() * Q.transpose();
  J.template rightCols<3>() = J_tan.template rightCols<3>();
}
// Dynamic row count (rows given), row-major.
void pose_ambient_jacobian_dynamic(const double* x, const Eigen::Ref<const Eigen::MatrixXd>& J_tan, double* J_amb);

}  // namespace gilnav::fgo
