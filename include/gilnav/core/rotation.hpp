// Rotations: SO(3) exponential and logarithm, quaternions, navigation Euler angles.
//
// Euler convention (navigation): roll, pitch, heading of the body frame (x front, y right, z down)
// with respect to the local NED frame, applied as R_n_b = Rz(heading) * Ry(pitch) * Rx(roll).
// Heading is clockwise from north in [0, 2*pi); pitch positive nose up; roll positive right wing down.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gilnav {

Eigen::Matrix3d skew(const Eigen::Vector3d& v);

// Rotation vector (axis * angle) -> rotation matrix, and back (angle in [0, pi]). Both are accurate
// near 0 (series expansion) and the logarithm is stable near pi.
Eigen::Matrix3d so3_exp(const Eigen::Vector3d& phi);
Eigen::Vector3d so3_log(const Eigen::Matrix3d& R);
Eigen::Quaterniond quat_exp(const Eigen::Vector3d& phi);
// Right Jacobian of SO(3) (for propagating small rotation errors).
Eigen::Matrix3d so3_right_jacobian(const Eigen::Vector3d& phi);

// Euler angles [rad]: (roll, pitch, heading).
struct Euler {
  double roll = 0.0;
  double pitch = 0.0;
  double heading = 0.0;
};
Eigen::Matrix3d R_n_b_from_euler(const Euler& e);
Euler euler_from_R_n_b(const Eigen::Matrix3d& R_n_b);

// Project a nearly orthonormal matrix onto SO(3).
Eigen::Matrix3d orthonormalize(const Eigen::Matrix3d& R);

// Wrap an angle into (-pi, pi].
double wrap_pi(double a);

}  // namespace gilnav
