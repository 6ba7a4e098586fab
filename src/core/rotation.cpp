#include "gilnav/core/rotation.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "gilnav/core/frames.hpp"

namespace gilnav {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return S;
}

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d K = skew(phi);
  if (theta < 1e-6) {  // Taylor series to third order: error ~theta^4/24
    return Eigen::Matrix3d::Identity() + K * (1.0 - theta * theta / 6.0) + K * K * (0.5 - theta * theta / 24.0);
  }
  return Eigen::Matrix3d::Identity() + std::sin(theta) / theta * K + (1.0 - std::cos(theta)) / (theta * theta) * K * K;
}

Eigen::Quaterniond quat_exp(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  if (theta < 1e-6) {
    Eigen::Quaterniond q(1.0 - theta * theta / 8.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z());
    return q.normalized();
  }
  const Eigen::Vector3d v = std::sin(0.5 * theta) / theta * phi;
  return Eigen::Quaterniond(std::cos(0.5 * theta), v.x(), v.y(), v.z());
}

Eigen::Vector3d so3_log(const Eigen::Matrix3d& R) {
  // Through the quaternion (Eigen extracts it with the largest-diagonal method, stable near pi).
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() *= -1.0;  // angle in [0, pi]
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-8) return 2.0 * v / q.w() * (1.0 - s * s / (3.0 * q.w() * q.w()));
  const double angle = 2.0 * std::atan2(s, q.w());
  return v * (angle / s);
}

Eigen::Matrix3d so3_right_jacobian(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d K = skew(phi);
  if (theta < 1e-5) return Eigen::Matrix3d::Identity() - 0.5 * K + K * K / 6.0;
  const double t2 = theta * theta;
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(theta)) / t2 * K + (theta - std::sin(theta)) / (t2 * theta) * K * K;
}

Eigen::Matrix3d R_n_b_from_euler(const Euler& e) {
  return (Eigen::AngleAxisd(e.heading, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(e.pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(e.roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Euler euler_from_R_n_b(const Eigen::Matrix3d& R) {
  Euler e;
  e.roll = std::atan2(R(2, 1), R(2, 2));
  e.pitch = std::atan2(-R(2, 0), std::hypot(R(2, 1), R(2, 2)));
  e.heading = std::atan2(R(1, 0), R(0, 0));
  if (e.heading < 0.0) e.heading += 2.0 * kPi;
  return e;
}

Eigen::Matrix3d orthonormalize(const Eigen::Matrix3d& R) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d out = svd.matrixU() * svd.matrixV().transpose();
  if (out.determinant() < 0.0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1.0;
    out = U * svd.matrixV().transpose();
  }
  return out;
}

double wrap_pi(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

}  // namespace gilnav
