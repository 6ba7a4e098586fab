// GLIO's GNSS factors (GLIO sec. IV-B) as Ceres cost functions with analytic Jacobians, calling the models
// of gnss/double_difference.hpp: the double-differenced pseudorange of one system at one GNSS keyframe
// against a base station at a fixed position, and one satellite's Doppler. Blocks and tangents as
// pose_manifold.hpp: pose (7, tangent [dtheta, dp], R_true = so3_exp(dtheta) R), speed/biases (9:
// v_ecef, b_a, b_g), the receiver clock drift c ddt [m/s] (1, one per GNSS keyframe, shared by all
// systems). The antenna is at p + R_e_b l_b (l_b: IMU -> antenna, body frame).
#pragma once

#include <ceres/cost_function.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "gilnav/gnss/double_difference.hpp"
#include "pose_manifold.hpp"

namespace gilnav::fgo {

// The DD rows of one system at one keyframe, one residual block: L^-1 (z - h(p + R l_b)) (the full DD
// covariance of the group, rows correlated through the reference satellite). Block: pose (7).
// Rows: group.rows() (>= 1).
class DdPseudorangeFactor final : public ceres::CostFunction {
 public:
  DdPseudorangeFactor(DdGroup group, const Eigen::Vector3d& p_b_antenna);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  // Unwhitened residuals z - h [m] at the pose (for outlier tests: the diagonal of group().cov_m2 are their variances).
  void raw_residuals(const double* pose, Eigen::VectorXd* r) const;
  const DdGroup& group() const { return group_; }

 private:
  DdGroup group_;
  Eigen::Vector3d l_b_;
};

// One satellite's range rate: (rdot_obs - h(p_a, v_a, drift)) / sigma with the antenna at p_a = p + R l_b
// moving with v_a = v + R (omega_eb_b x l_b). The body rate w.r.t. ECEF omega_eb_b is not a state: it is
// taken as a constant of the factor (the gyro's rate at the epoch minus the bias estimate and the Earth
// rate, fixed when the factor is made; its dependence on b_g, ~1e-4 m/s for a metre of lever, is left
// out). omega_eb_b = 0 means v_a = v: the error is |omega x l_b| (0.06 m/s for 0.05 rad/s of roll rate and
// 1.2 m of lever; a yaw rate about a vertical lever arm gives none). Blocks: pose (7), speed/biases (9),
// clock drift (1).
class DopplerFactor final : public ceres::SizedCostFunction<1, 7, 9, 1> {
 public:
  DopplerFactor(const RangeRateRow& row, const Eigen::Vector3d& p_b_antenna, const Eigen::Vector3d& omega_eb_b = Eigen::Vector3d::Zero());
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  // Unwhitened residual [m/s] at the blocks.
  double raw_residual(double const* const* parameters) const;
  const RangeRateRow& row() const { return row_; }
  double sigma() const { return row_.sigma_m_s; }

 private:
  RangeRateRow row_;
  Eigen::Vector3d l_b_, lever_rate_b_;  // l_b, omega_eb_b x l_b
};

}  // namespace gilnav::fgo
