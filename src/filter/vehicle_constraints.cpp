#include "gilnav/filter/vehicle_constraints.hpp"

#include "gilnav/core/config.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/ins/ins_measurements.hpp"

namespace gilnav {

void VehicleConstraintOptions::load(Config& cfg) {
  cfg.get("zupt.enabled", zupt);
  cfg.get_positive("zupt.interval_s", zupt_interval_s);
  cfg.get_positive("zupt.sigma_m_s", zupt_sigma_m_s);
  cfg.get_positive("zupt.max_speed_m_s", zupt_max_speed_m_s);
  cfg.get_positive("zupt.max_accel_m_s2", zupt_max_accel_m_s2);
  cfg.get_positive("zupt.accel_window_s", zupt_accel_window_s);
  cfg.get("zupt.zaru", zaru);
  cfg.get_positive("zupt.zaru_sigma_deg_s", zaru_sigma_deg_s);
  cfg.get("nhc.enabled", nhc);
  cfg.get_positive("nhc.interval_s", nhc_interval_s);
  cfg.get_positive("nhc.lateral_sigma_m_s", nhc_lateral_sigma_m_s);
  cfg.get_positive("nhc.vertical_sigma_m_s", nhc_vertical_sigma_m_s);
  cfg.get("nhc.min_speed_m_s", nhc_min_speed_m_s, 0.0);
  cfg.get("vehicle.gate_probability", gate_probability, 0.5, 0.9999999);
}

const std::vector<std::pair<BlockKey, int>>& VehicleConstraints::ins_block(int n_ins) {
  ins_block_.assign(1, {{kBlockIns, 0}, n_ins});
  return ins_block_;
}

UpdateOutcome VehicleConstraints::zupt(EkfState& state, const NavState& nav, int n_ins, double* nis) {
  m_.resize(3, ins_block(n_ins));
  m_.residual() = -nav.v_ecef;
  m_.H().block<3, 3>(0, ins_idx::kVel).setIdentity();
  m_.R().diagonal().setConstant(opt_.zupt_sigma_m_s * opt_.zupt_sigma_m_s);
  return state.update(m_, &gate_, nis);
}

UpdateOutcome VehicleConstraints::zaru(EkfState& state, const NavState& nav, int n_ins, const Eigen::Vector3d& mean_w_raw, double* nis) {
  m_.resize(3, ins_block(n_ins));
  InsJacobian H;
  const Eigen::Vector3d w = gyro_at_rest(nav, &H, n_ins);
  m_.residual() = mean_w_raw - w;
  // On the gyro biases only: the Earth rate's dependence on the attitude would make a MEMS heading
  // "observable" at rest (gyrocompassing), far beyond what the gyro can tell.
  m_.H().block<3, 3>(0, ins_idx::kBg) = H.block<3, 3>(0, ins_idx::kBg);
  const double s = opt_.zaru_sigma_deg_s * kDegToRad;
  m_.R().diagonal().setConstant(s * s);
  return state.update(m_, &gate_, nis);
}

UpdateOutcome VehicleConstraints::nhc(EkfState& state, const NavState& nav, int n_ins, double* nis) {
  m_.resize(2, ins_block(n_ins));
  InsJacobian H;
  const Eigen::Vector3d v_b = body_frame_velocity(nav, &H, n_ins);
  m_.residual() = -v_b.tail<2>();
  m_.H() = H.bottomRows(2);
  m_.R()(0, 0) = opt_.nhc_lateral_sigma_m_s * opt_.nhc_lateral_sigma_m_s;
  m_.R()(1, 1) = opt_.nhc_vertical_sigma_m_s * opt_.nhc_vertical_sigma_m_s;
  return state.update(m_, &gate_, nis);
}

}  // namespace gilnav
