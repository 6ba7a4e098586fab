// A conventional increment mechanization in the ECEF frame, for tests only (independent of the
// project's INS): two-sample coning and sculling, rotation of the velocity increment, midpoint gravity
// and Coriolis, trapezoidal position. Integrates records 1..n-1 from the state at records[0].t, as the
// project's INS will consume the IMU text file.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "gilnav/core/rotation.hpp"
#include "gilnav/ins/earth_model.hpp"
#include "gilnav/io/imu_file.hpp"

namespace gilnav::test {

struct RefInsState {
  Eigen::Vector3d p_ecef, v_ecef;
  Eigen::Matrix3d R_e_b;
};

inline RefInsState integrate_increments_ecef(RefInsState s, const std::vector<ImuRecord>& m) {
  const Eigen::Vector3d w_ie = w_ie_ecef();
  for (size_t k = 1; k < m.size(); ++k) {
    const double dt = m[k].dt;
    const Eigen::Vector3d &th = m[k].dtheta_b, &dv = m[k].dv_b, &th0 = m[k - 1].dtheta_b, &dv0 = m[k - 1].dv_b;
    const Eigen::Vector3d dv_f = dv + 0.5 * th.cross(dv) + (th0.cross(dv) + dv0.cross(th)) / 12.0;
    const Eigen::Vector3d dv_e = (Eigen::Matrix3d::Identity() - 0.5 * dt * skew(w_ie)) * s.R_e_b * dv_f;
    Eigen::Vector3d v_new = s.v_ecef + dv_e;
    for (int it = 0; it < 2; ++it) {
      const Eigen::Vector3d v_mid = 0.5 * (s.v_ecef + v_new), p_mid = s.p_ecef + 0.5 * dt * v_mid;
      v_new = s.v_ecef + dv_e + (gravity_ecef(p_mid) - 2.0 * w_ie.cross(v_mid)) * dt;
    }
    s.p_ecef += 0.5 * dt * (s.v_ecef + v_new);
    s.v_ecef = v_new;
    s.R_e_b = so3_exp(-w_ie * dt) * s.R_e_b * so3_exp(th + th0.cross(th) / 12.0);
  }
  return s;
}

}  // namespace gilnav::test
