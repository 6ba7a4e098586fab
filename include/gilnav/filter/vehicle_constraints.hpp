// Vehicle motion constraints as EKF updates on the INS block (models in ins_measurements.hpp):
//   ZUPT  zero velocity while the IMU says the vehicle is at rest (3 rows);
//   ZARU  zero angular rate at rest: the gyro reads its bias plus the Earth rate (3 rows, on the gyro
//         biases only), which makes the gyro biases observable during stops;
//   NHC   non-holonomic constraint of a car: no lateral and no vertical velocity in the body frame
//         (2 rows), while moving.
// Each with its own noise and chi-square gate (joint over its rows).
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "gilnav/core/chi_square.hpp"
#include "gilnav/filter/ekf_state.hpp"
#include "gilnav/ins/nav_state.hpp"

namespace gilnav {

class Config;

struct VehicleConstraintOptions {
  bool zupt = true;
  double zupt_interval_s = 0.5;      // update interval while at rest [s] (the errors of successive updates are not independent)
  double zupt_sigma_m_s = 0.05;      // velocity noise at rest [m/s] (covers creeping at the start of a smooth pull-away)
  double zupt_max_speed_m_s = 0.3;   // no ZUPT while the filter's own speed is above (guards the detector)
  double zupt_max_accel_m_s2 = 0.05;  // nor while the mean horizontal acceleration (specific force + gravity) is above
  double zupt_accel_window_s = 0.2;   // over this last span of the IMU [s]
  bool zaru = true;
  double zaru_sigma_deg_s = 0.05;    // angular-rate noise of the window mean [deg/s] (vibration, ARW)
  bool nhc = true;
  double nhc_interval_s = 0.1;
  double nhc_lateral_sigma_m_s = 0.1;   // body y velocity [m/s] (sideslip in turns)
  double nhc_vertical_sigma_m_s = 0.1;  // body z velocity [m/s] (suspension, bumps)
  double nhc_min_speed_m_s = 1.0;       // below: not applied (manoeuvres at walking pace)
  double gate_probability = 0.9999;
  // Keys zupt.enabled, zupt.interval_s, zupt.sigma_m_s, zupt.max_speed_m_s, zupt.max_accel_m_s2,
  // zupt.accel_window_s, zupt.zaru, zupt.zaru_sigma_deg_s,
  // nhc.enabled, nhc.interval_s, nhc.lateral_sigma_m_s, nhc.vertical_sigma_m_s, nhc.min_speed_m_s,
  // vehicle.gate_probability.
  void load(Config& cfg);
};

class VehicleConstraints {
 public:
  explicit VehicleConstraints(const VehicleConstraintOptions& opt) : opt_(opt), gate_(opt.gate_probability) {}
  UpdateOutcome zupt(EkfState& state, const NavState& nav, int n_ins, double* nis);
  // mean_w_raw: the window's mean raw gyro rate [rad/s] (bias included).
  UpdateOutcome zaru(EkfState& state, const NavState& nav, int n_ins, const Eigen::Vector3d& mean_w_raw, double* nis);
  UpdateOutcome nhc(EkfState& state, const NavState& nav, int n_ins, double* nis);
  const VehicleConstraintOptions& options() const { return opt_; }

 private:
  VehicleConstraintOptions opt_;
  ChiSquareGate gate_;
  Measurement m_;
  std::vector<std::pair<BlockKey, int>> ins_block_;  // {INS block, n_ins}: kept, not built per update
  const std::vector<std::pair<BlockKey, int>>& ins_block(int n_ins);
};

}  // namespace gilnav
