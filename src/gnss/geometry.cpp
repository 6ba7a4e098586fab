// Receiver-satellite geometry; see geometry.hpp.
#include "gilnav/gnss/geometry.hpp"

#include <algorithm>
#include <cmath>

#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/signals.hpp"

namespace gilnav {

Eigen::Vector3d line_of_sight_ecef(const Eigen::Vector3d& p_rcv_ecef, const Eigen::Vector3d& p_sat_ecef) {
  return (p_sat_ecef - p_rcv_ecef).normalized();
}

AzEl azimuth_elevation(const Eigen::Vector3d& p_rcv_ecef, const Eigen::Vector3d& p_sat_ecef) {
  AzEl out;
  if (p_rcv_ecef.norm() < 1.0) {  // no horizon at the geocentre
    out.el_rad = kPi / 2.0;
    return out;
  }
  const Geodetic g = geodetic_from_ecef(p_rcv_ecef);
  const Eigen::Vector3d los_enu = R_enu_ecef(g.lat, g.lon) * line_of_sight_ecef(p_rcv_ecef, p_sat_ecef);
  out.el_rad = std::asin(std::max(-1.0, std::min(1.0, los_enu.z())));
  double az = std::atan2(los_enu.x(), los_enu.y());
  if (az < 0.0) az += 2.0 * kPi;
  out.az_rad = az;
  return out;
}

double sagnac_correction_m(const Eigen::Vector3d& p_sat_ecef_tx, const Eigen::Vector3d& p_rcv_ecef) {
  return wgs84::kOmegaE / kSpeedOfLightMps *
         (p_sat_ecef_tx.x() * p_rcv_ecef.y() - p_sat_ecef_tx.y() * p_rcv_ecef.x());
}

Eigen::Vector3d rotate_to_reception_frame(const Eigen::Vector3d& p_sat_ecef_tx, double tau_s) {
  const double a = wgs84::kOmegaE * tau_s;
  const double c = std::cos(a);
  const double s = std::sin(a);
  return {c * p_sat_ecef_tx.x() + s * p_sat_ecef_tx.y(), -s * p_sat_ecef_tx.x() + c * p_sat_ecef_tx.y(),
          p_sat_ecef_tx.z()};
}

double geometric_range_m(const Eigen::Vector3d& p_sat_ecef_tx, const Eigen::Vector3d& p_rcv_ecef,
                         Eigen::Vector3d* los_ecef) {
  const Eigen::Vector3d d = p_sat_ecef_tx - p_rcv_ecef;
  const double r = d.norm();
  if (los_ecef) *los_ecef = d / r;
  return r + sagnac_correction_m(p_sat_ecef_tx, p_rcv_ecef);
}

}  // namespace gilnav
