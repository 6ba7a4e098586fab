// Point-to-line and point-to-plane residuals between two LiDAR frames, with their Jacobians with respect
// to both frames' poses (GIL eq. 14-19), as plain functions: the EKF's LiDAR updater and the factor graph
// call the same code, and so does `gilnav register` (scan-to-scan, one pose fixed at the identity).
//
// Poses are body (IMU) poses in a world frame W (ECEF in the filter, the target scan's frame in the
// registration): a point x_b of the body frame is R_w_b x_b + p_w_b in W. The LiDAR frame hangs off the
// body by the extrinsic T_b_l (R_b_l, p_b_l: x_b = R_b_l x_l + p_b_l); registration uses the identity.
// Error convention (the INS's, include/gilnav/ins/nav_state.hpp): R_true = so3_exp(dtheta) R, p_true =
// p + dp, dtheta and dp in W; the 6 error columns of a pose are [dtheta (3), dp (3)].
//
// A feature x_l of frame j (de-skewed to j's reference time, in j's LiDAR frame) is carried into frame
// i's LiDAR frame (GIL eq. 18):
//   y_w = R_j (R_b_l x_l + p_b_l) + p_j,   q_i = R_b_l' (R_i' (y_w - p_i) - p_b_l)
// and compared with a line or a plane fitted to frame i's own features (in i's LiDAR frame):
//   line  (point a, unit direction u): r = N' (q_i - a), N = two unit normals of u (2 rows);
//   plane (point a, unit normal n):    r = n' (q_i - a) (1 row).
// The 2-row line residual is the perpendicular offset from the line in the line's normal plane (smooth
// everywhere, unlike the distance |offset| whose gradient is undefined on the line).
// Differences p_j - p_i are formed before anything is added to a coordinate, so ECEF poses lose no
// precision.
#pragma once

#include <Eigen/Core>

namespace gilnav {

struct Pose3d {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // R_w_b
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      // p_w_b [m]
};

struct Extrinsic {
  Eigen::Matrix3d R_b_l = Eigen::Matrix3d::Identity();  // LiDAR -> body
  Eigen::Vector3d p_b_l = Eigen::Vector3d::Zero();      // LiDAR origin in the body frame [m]
};

// A line or a plane of frame i (in i's LiDAR frame), from its features.
struct LineFeature {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // a point of the line [m]
  Eigen::Vector3d u = Eigen::Vector3d::UnitX(); // unit direction
};
struct PlaneFeature {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // a point of the plane [m]
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ(); // unit normal
};

// q_i of the header comment: x_l of frame j carried into frame i's LiDAR frame.
Eigen::Vector3d point_in_frame(const Pose3d& pose_i, const Pose3d& pose_j, const Extrinsic& ext,
                               const Eigen::Vector3d& x_l);

// Jacobian of q_i with respect to [dtheta_i, dp_i] (J_i, 3x6) and [dtheta_j, dp_j] (J_j, 3x6); either
// pointer may be null. Returns q_i.
Eigen::Vector3d point_in_frame_jacobians(const Pose3d& pose_i, const Pose3d& pose_j, const Extrinsic& ext,
                                         const Eigen::Vector3d& x_l, Eigen::Matrix<double, 3, 6>* J_i,
                                         Eigen::Matrix<double, 3, 6>* J_j);

// Point-to-line: residual (2) and Jacobians (2x6 each, either may be null).
Eigen::Vector2d point_to_line_residual(const Pose3d& pose_i, const Pose3d& pose_j, const Extrinsic& ext,
                                       const Eigen::Vector3d& x_l, const LineFeature& line,
                                       Eigen::Matrix<double, 2, 6>* H_i, Eigen::Matrix<double, 2, 6>* H_j);

// Point-to-plane: residual (1) and Jacobians (1x6 each, either may be null).
double point_to_plane_residual(const Pose3d& pose_i, const Pose3d& pose_j, const Extrinsic& ext,
                               const Eigen::Vector3d& x_l, const PlaneFeature& plane,
                               Eigen::Matrix<double, 1, 6>* H_i, Eigen::Matrix<double, 1, 6>* H_j);

// The two unit normals N (3x2) of a unit direction u used by the line residual (deterministic).
Eigen::Matrix<double, 3, 2> line_normals(const Eigen::Vector3d& u);

}  // namespace gilnav
