// Carrier phase wind-up; see wind_up.hpp.
#include "gilnav/gnss/wind_up.hpp"

#include <algorithm>
#include <cmath>

#include "gilnav/core/frames.hpp"

namespace gilnav {

AntennaAxes receiver_axes_north_west(double lat_rad, double lon_rad) {
  const Eigen::Matrix3d R = R_enu_ecef(lat_rad, lon_rad);  // rows: east, north, up in ECEF
  AntennaAxes a;
  a.ex = R.row(1).transpose();
  a.ey = -R.row(0).transpose();
  return a;
}

double wind_up_fraction_cycles(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& p_rcv_ecef,
                               const SatelliteAxes& sat_axes, const AntennaAxes& rcv_axes) {
  const Eigen::Vector3d k = (p_rcv_ecef - p_sat_ecef).normalized();
  const Eigen::Vector3d d_sat = sat_axes.ex - k * k.dot(sat_axes.ex) - k.cross(sat_axes.ey);
  const Eigen::Vector3d d_rcv = rcv_axes.ex - k * k.dot(rcv_axes.ex) + k.cross(rcv_axes.ey);
  const double nn = d_sat.norm() * d_rcv.norm();
  if (nn <= 0.0) return 0.0;
  const double c = std::max(-1.0, std::min(1.0, d_sat.dot(d_rcv) / nn));
  double phi = std::acos(c);
  if (k.dot(d_sat.cross(d_rcv)) < 0.0) phi = -phi;
  return phi / (2.0 * kPi);
}

double unwrap_wind_up_cycles(double fraction_cycles, double prev_cycles) {
  return fraction_cycles + std::round(prev_cycles - fraction_cycles);
}

double phase_wind_up_cycles(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& p_rcv_ecef,
                            const SatelliteAxes& sat_axes, const AntennaAxes& rcv_axes, double prev_cycles) {
  return unwrap_wind_up_cycles(wind_up_fraction_cycles(p_sat_ecef, p_rcv_ecef, sat_axes, rcv_axes), prev_cycles);
}

}  // namespace gilnav
