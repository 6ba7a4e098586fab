// Klobuchar model, IS-GPS-200 20.3.3.5.2.5 (figure 20-4). Angles inside are in semicircles.
#include "gilnav/gnss/klobuchar.hpp"

#include "gilnav/gnss/signals.hpp"

#include <algorithm>
#include <cmath>

#include "gilnav/core/frames.hpp"

namespace gilnav {

double klobuchar_delay_l1_m(const std::array<double, 4>& alpha, const std::array<double, 4>& beta,
                            double lat_rad, double lon_rad, double az_rad, double el_rad, const GpsTime& t) {
  const double el = std::max(el_rad, 0.0) / kPi;  // semicircles
  const double phi_u = lat_rad / kPi;
  const double lam_u = lon_rad / kPi;
  // Earth-centred angle between user and ionospheric pierce point (semicircles).
  const double psi = 0.0137 / (el + 0.11) - 0.022;
  const double phi_i = std::clamp(phi_u + psi * std::cos(az_rad), -0.416, 0.416);
  const double lam_i = lam_u + psi * std::sin(az_rad) / std::cos(phi_i * kPi);
  const double phi_m = phi_i + 0.064 * std::cos((lam_i - 1.617) * kPi);  // geomagnetic latitude
  double t_local = 4.32e4 * lam_i + t.tow();
  t_local = std::fmod(t_local, 86400.0);
  if (t_local < 0.0) t_local += 86400.0;
  const double f = 1.0 + 16.0 * std::pow(0.53 - el, 3);  // obliquity factor
  double amp = alpha[0] + phi_m * (alpha[1] + phi_m * (alpha[2] + phi_m * alpha[3]));
  double per = beta[0] + phi_m * (beta[1] + phi_m * (beta[2] + phi_m * beta[3]));
  amp = std::max(amp, 0.0);
  per = std::max(per, 72000.0);
  const double x = 2.0 * kPi * (t_local - 50400.0) / per;  // phase [rad]
  double delay_s = 5e-9;
  if (std::fabs(x) < 1.57) delay_s += amp * (1.0 - x * x / 2.0 + x * x * x * x / 24.0);
  return kSpeedOfLightMps * f * delay_s;
}

}  // namespace gilnav
