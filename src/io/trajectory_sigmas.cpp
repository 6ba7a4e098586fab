// TrajectoryEpoch sd from ECEF covariances (see trajectory.hpp).
#include <cmath>

#include "gilnav/io/trajectory.hpp"

namespace gilnav {

void set_sd_from_ecef(TrajectoryEpoch& e, const Eigen::Matrix3d& R_n_e, const Eigen::Matrix3d* P_pos, const Eigen::Matrix3d* P_vel,
                      const Eigen::Matrix3d* P_att) {
  Eigen::Matrix3d R_enu_e;
  R_enu_e << R_n_e.row(1), R_n_e.row(0), -R_n_e.row(2);
  auto sd = [](const Eigen::Matrix3d& T, const Eigen::Matrix3d& P) -> Eigen::Vector3d {
    return (T * P * T.transpose()).diagonal().cwiseMax(0.0).cwiseSqrt();
  };
  if (P_pos) e.sd_enu = sd(R_enu_e, *P_pos);
  if (P_vel) e.sd_v_enu = sd(R_enu_e, *P_vel);
  if (P_att && e.attitude) {
    const double ch = std::cos(e.attitude->heading), sh = std::sin(e.attitude->heading);
    Eigen::Matrix3d R_h_n;
    R_h_n << ch, sh, 0, -sh, ch, 0, 0, 0, 1;
    e.sd_att = sd(R_h_n * R_n_e, *P_att);
  }
  if ((e.sd_enu && !e.sd_enu->allFinite()) || (e.sd_v_enu && !e.sd_v_enu->allFinite()) || (e.sd_att && !e.sd_att->allFinite())) {
    e.sd_enu.reset();
    e.sd_v_enu.reset();
    e.sd_att.reset();
  }
}

}  // namespace gilnav
