// GLIO's DD pseudorange and Doppler factors; see dd_factors.hpp.
#include "dd_factors.hpp"

#include <cmath>
#include <utility>

#include "gilnav/core/error.hpp"
#include "gilnav/core/rotation.hpp"

namespace gilnav::fgo {

DdPseudorangeFactor::DdPseudorangeFactor(DdGroup group, const Eigen::Vector3d& p_b_antenna) : group_(std::move(group)), l_b_(p_b_antenna) {
  if (group_.rows() < 1 || group_.sqrt_info.rows() != group_.rows() || group_.z_m.size() != group_.rows())
    throw Error("DdPseudorangeFactor: a DD group without rows or without its whitening");
  set_num_residuals(group_.rows());
  mutable_parameter_block_sizes()->push_back(kPoseAmbient);
}

void DdPseudorangeFactor::raw_residuals(const double* pose, Eigen::VectorXd* r) const {
  dd_residuals(group_, pose_position(pose) + pose_rotation(pose) * l_b_, r);
}

bool DdPseudorangeFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  const Eigen::Vector3d lever = pose_rotation(x[0]) * l_b_;
  const Eigen::Vector3d p_antenna = pose_position(x[0]) + lever;
  const bool want = jacobians && jacobians[0];
  Eigen::VectorXd r;
  Eigen::Matrix<double, Eigen::Dynamic, 3> J;
  dd_whitened_residuals(group_, p_antenna, &r, want ? &J : nullptr);
  if (!r.allFinite()) return false;
  Eigen::Map<Eigen::VectorXd>(residuals, r.size()) = r;
  if (want) {
    // d p_antenna = dp - [lever]x dtheta.
    Eigen::MatrixXd J_tan(r.size(), 6);
    J_tan.leftCols<3>() = -J * skew(lever);
    J_tan.rightCols<3>() = J;
    pose_ambient_jacobian_dynamic(x[0], J_tan, jacobians[0]);
  }
  return true;
}

DopplerFactor::DopplerFactor(const RangeRateRow& row, const Eigen::Vector3d& p_b_antenna, const Eigen::Vector3d& omega_eb_b)
    : row_(row), l_b_(p_b_antenna), lever_rate_b_(omega_eb_b.cross(p_b_antenna)) {
  if (!(row_.sigma_m_s > 0.0) || !std::isfinite(row_.sigma_m_s)) throw Error("DopplerFactor: the row's sigma must be > 0");
}

double DopplerFactor::raw_residual(double const* const* x) const {
  const Eigen::Matrix3d R = pose_rotation(x[0]);
  const Eigen::Vector3d v(x[1][0], x[1][1], x[1][2]);
  return doppler_residual(row_, pose_position(x[0]) + R * l_b_, v + R * lever_rate_b_, x[2][0]);
}

bool DopplerFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  const Eigen::Matrix3d R = pose_rotation(x[0]);
  const Eigen::Vector3d lever = R * l_b_, lever_rate = R * lever_rate_b_;
  const Eigen::Vector3d v(x[1][0], x[1][1], x[1][2]);
  Eigen::RowVector3d d_v, d_p;
  double d_drift = 0.0;
  const double inv_sigma = 1.0 / row_.sigma_m_s;
  residuals[0] = doppler_residual(row_, pose_position(x[0]) + lever, v + lever_rate, x[2][0], &d_v, &d_drift, &d_p) * inv_sigma;
  if (!std::isfinite(residuals[0])) return false;
  if (!jacobians) return true;
  if (jacobians[0]) {
    // d (R a) = -[R a]x dtheta for the lever (position) and its rate (velocity).
    Eigen::Matrix<double, 1, 6> J;
    J.leftCols<3>() = -(d_p * skew(lever) + d_v * skew(lever_rate)) * inv_sigma;
    J.rightCols<3>() = d_p * inv_sigma;
    pose_ambient_jacobian<1>(x[0], J, jacobians[0]);
  }
  if (jacobians[1]) {
    Eigen::Map<Eigen::Matrix<double, 1, 9>> J(jacobians[1]);
    J.setZero();
    J.leftCols<3>() = d_v * inv_sigma;
  }
  if (jacobians[2]) jacobians[2][0] = d_drift * inv_sigma;
  return true;
}

}  // namespace gilnav::fgo
