// Relativistic corrections; see relativity.hpp.
#include "gilnav/gnss/relativity.hpp"

#include <cmath>

#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/signals.hpp"

namespace gilnav {

double relativistic_clock_correction_s(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& v_sat_ecef) {
  return -2.0 * p_sat_ecef.dot(v_sat_ecef) / (kSpeedOfLightMps * kSpeedOfLightMps);
}

double relativistic_clock_correction_kepler_s(double e, double sqrt_a_m, double E_rad, double gm) {
  const double F = -2.0 * std::sqrt(gm) / (kSpeedOfLightMps * kSpeedOfLightMps);  // [s / m^0.5]
  return F * e * sqrt_a_m * std::sin(E_rad);
}

double shapiro_delay_m(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& p_rcv_ecef) {
  const double rs = p_sat_ecef.norm();
  const double rr = p_rcv_ecef.norm();
  const double rho = (p_sat_ecef - p_rcv_ecef).norm();
  return 2.0 * wgs84::kGM / (kSpeedOfLightMps * kSpeedOfLightMps) * std::log((rs + rr + rho) / (rs + rr - rho));
}

}  // namespace gilnav
