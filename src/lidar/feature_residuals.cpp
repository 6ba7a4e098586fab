// Point-to-line / point-to-plane residuals and their Jacobians (see feature_residuals.hpp).
//
// Derivation (left perturbation in W): with x_b = R_b_l x_l + p_b_l and v = R_j x_b + (p_j - p_i),
//   q_i = R_b_l' (R_i' v - p_b_l).
// R_j -> so3_exp(dth_j) R_j changes v by -skew(R_j x_b) dth_j; p_j -> p_j + dp_j by dp_j;
// R_i' -> R_i' so3_exp(-dth_i) changes R_i' v by R_i' skew(v) dth_i; p_i -> p_i + dp_i changes v by -dp_i.
#include "gilnav/lidar/feature_residuals.hpp"

#include <cmath>

#include "gilnav/core/rotation.hpp"

namespace gilnav {

Eigen::Vector3d point_in_frame(const Pose3d& pose_i, const Pose3d& pose_j, const Extrinsic& ext,
                               const Eigen::Vector3d& x_l) {
  const Eigen::Vector3d x_b = ext.R_b_l * x_l + ext.p_b_l;
  const Eigen::Vector3d v = pose_j.R * x_b + (pose_j.p - pose_i.p);
  return ext.R_b_l.transpose() * (pose_i.R.transpose() * v - ext.p_b_l);
}

Eigen::Vector3d point_in_frame_jacobians(const Pose3d& pose_i, const Pose3d& pose_j, const Extrinsic& ext,
                                         const Eigen::Vector3d& x_l, Eigen::Matrix<double, 3, 6>* J_i,
                                         Eigen::Matrix<double, 3, 6>* J_j) {
  const Eigen::Vector3d x_b = ext.R_b_l * x_l + ext.p_b_l;
  const Eigen::Vector3d Rx = pose_j.R * x_b;
  const Eigen::Vector3d v = Rx + (pose_j.p - pose_i.p);
  const Eigen::Matrix3d A = ext.R_b_l.transpose() * pose_i.R.transpose();  // R_l_b R_i'
  if (J_i) {
    J_i->leftCols<3>() = A * skew(v);
    J_i->rightCols<3>() = -A;
  }
  if (J_j) {
    J_j->leftCols<3>() = -A * skew(Rx);
    J_j->rightCols<3>() = A;
  }
  return ext.R_b_l.transpose() * (pose_i.R.transpose() * v - ext.p_b_l);
}

Eigen::Matrix<double, 3, 2> line_normals(const Eigen::Vector3d& u) {
  // The coordinate axis least aligned with u gives the first normal (ties: the lower axis).
  const Eigen::Vector3d a = u.cwiseAbs();
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  if (a.x() <= a.y() && a.x() <= a.z())
    e.x() = 1.0;
  else if (a.y() <= a.z())
    e.y() = 1.0;
  else
    e.z() = 1.0;
  Eigen::Matrix<double, 3, 2> N;
  N.col(0) = u.cross(e).normalized();
  N.col(1) = u.cross(N.col(0)).normalized();
  return N;
}

Eigen::Vector2d point_to_line_residual(const Pose3d& pose_i, const Pose3d& pose_j, const Extrinsic& ext,
                                       const Eigen::Vector3d& x_l, const LineFeature& line,
                                       Eigen::Matrix<double, 2, 6>* H_i, Eigen::Matrix<double, 2, 6>* H_j) {
  const Eigen::Matrix<double, 3, 2> N = line_normals(line.u);
  Eigen::Matrix<double, 3, 6> J_i, J_j;
  const Eigen::Vector3d q = point_in_frame_jacobians(pose_i, pose_j, ext, x_l, H_i ? &J_i : nullptr, H_j ? &J_j : nullptr);
  if (H_i) *H_i = N.transpose() * J_i;
  if (H_j) *H_j = N.transpose() * J_j;
  return N.transpose() * (q - line.a);
}

// n' J_i and n' J_j without the 3x6 Jacobians: with a = A' n (A = R_l_b R_i'), n' A skew(w) = (a x w)'.
double point_to_plane_residual(const Pose3d& pose_i, const Pose3d& pose_j, const Extrinsic& ext,
                               const Eigen::Vector3d& x_l, const PlaneFeature& plane,
                               Eigen::Matrix<double, 1, 6>* H_i, Eigen::Matrix<double, 1, 6>* H_j) {
  const Eigen::Vector3d x_b = ext.R_b_l * x_l + ext.p_b_l;
  const Eigen::Vector3d Rx = pose_j.R * x_b;
  const Eigen::Vector3d v = Rx + (pose_j.p - pose_i.p);
  const Eigen::Vector3d q = ext.R_b_l.transpose() * (pose_i.R.transpose() * v - ext.p_b_l);
  if (H_i || H_j) {
    const Eigen::Vector3d a = pose_i.R * (ext.R_b_l * plane.n);
    if (H_i) {
      H_i->leftCols<3>() = a.cross(v).transpose();
      H_i->rightCols<3>() = -a.transpose();
    }
    if (H_j) {
      H_j->leftCols<3>() = -a.cross(Rx).transpose();
      H_j->rightCols<3>() = a.transpose();
    }
  }
  return plane.n.dot(q - plane.a);
}

}  // namespace gilnav
