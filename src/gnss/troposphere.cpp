// Zenith tropospheric delays, gradient partials and slant delay; see troposphere.hpp.
#include "gilnav/gnss/troposphere.hpp"

#include <algorithm>
#include <cmath>

#include "gilnav/core/frames.hpp"

namespace gilnav {

Meteo standard_atmosphere(double h_m, double rel_humidity) {
  const double h = std::min(std::max(h_m, -500.0), 11000.0);
  const double rh = std::min(std::max(rel_humidity, 0.0), 1.0);
  Meteo m;
  // Barometric formula of the standard troposphere layer: p = p0 (1 - L h / T0)^(g M / (R L)),
  // L/T0 = 0.0065 / 288.15 = 2.2557e-5 1/m, exponent 5.2568 (Berg 1948 as used by Saastamoinen).
  m.p_hpa = 1013.25 * std::pow(1.0 - 2.2557e-5 * h, 5.2568);
  m.t_k = 288.15 - 6.5e-3 * h;
  // Saturation vapour pressure over water [hPa] (Magnus-type form, T in K, as in Saastamoinen 1972).
  m.e_hpa = 6.108 * rh * std::exp((17.15 * m.t_k - 4684.0) / (m.t_k - 38.45));
  return m;
}

double saastamoinen_zhd_m(double p_hpa, double lat_rad, double h_m) {
  // Davis et al. (1985) eq. A11: gravity at the centroid of the column varies with latitude and height.
  return 0.0022768 * p_hpa / (1.0 - 0.00266 * std::cos(2.0 * lat_rad) - 0.00028 * h_m * 1e-3);
}

double saastamoinen_zwd_m(double t_k, double e_hpa) { return 0.002277 * (1255.0 / t_k + 0.05) * e_hpa; }

ZenithDelays a_priori_zenith_delays(double lat_rad, double h_m, double rel_humidity) {
  const Meteo m = standard_atmosphere(h_m, rel_humidity);
  return {saastamoinen_zhd_m(m.p_hpa, lat_rad, h_m), saastamoinen_zwd_m(m.t_k, m.e_hpa)};
}

ZenithDelays mops_zenith_delays(double lat_rad, double h_m, double day_of_year) {
  // RTCA DO-229 A.4.2.4 table A-2: nodes at |lat| = 15, 30, 45, 60, 75 deg.
  static constexpr double kP0[5] = {1013.25, 1017.25, 1015.75, 1011.75, 1013.00};  // hPa
  static constexpr double kT0[5] = {299.65, 294.15, 283.15, 272.15, 263.65};       // K
  static constexpr double kE0[5] = {26.31, 21.79, 11.66, 6.78, 4.11};              // hPa
  static constexpr double kB0[5] = {6.30e-3, 6.05e-3, 5.58e-3, 5.39e-3, 4.53e-3};  // K/m
  static constexpr double kL0[5] = {2.77, 3.15, 2.57, 1.81, 1.55};
  static constexpr double kDP[5] = {0.00, -3.75, -2.25, -1.75, -0.50};
  static constexpr double kDT[5] = {0.00, 7.00, 11.00, 15.00, 14.50};
  static constexpr double kDE[5] = {0.00, 8.85, 7.24, 5.36, 3.39};
  static constexpr double kDB[5] = {0.00e-3, 0.25e-3, 0.32e-3, 0.81e-3, 0.62e-3};
  static constexpr double kDL[5] = {0.00, 0.33, 0.46, 0.74, 0.30};
  constexpr double kK1 = 77.604, kK2 = 382000.0, kRd = 287.054, kGm = 9.784, kG = 9.80665;

  const double abs_lat_deg = std::fabs(lat_rad) * kRadToDeg;
  auto interp = [abs_lat_deg](const double v[5]) {
    if (abs_lat_deg <= 15.0) return v[0];
    if (abs_lat_deg >= 75.0) return v[4];
    const int i = std::min(3, static_cast<int>((abs_lat_deg - 15.0) / 15.0));
    const double f = (abs_lat_deg - 15.0 - 15.0 * i) / 15.0;
    return v[i] * (1.0 - f) + v[i + 1] * f;
  };
  const double d_min = lat_rad < 0.0 ? 211.0 : 28.0;
  const double season = std::cos(2.0 * kPi * (day_of_year - d_min) / 365.25);
  const double p = interp(kP0) - interp(kDP) * season;
  const double t = interp(kT0) - interp(kDT) * season;
  const double e = interp(kE0) - interp(kDE) * season;
  const double beta = interp(kB0) - interp(kDB) * season;
  const double lambda = interp(kL0) - interp(kDL) * season;

  const double zhd0 = 1e-6 * kK1 * kRd * p / kGm;
  const double zwd0 = 1e-6 * kK2 * kRd / (kGm * (lambda + 1.0) - beta * kRd) * e / t;
  const double h = std::max(0.0, h_m);
  const double x = std::max(1e-6, 1.0 - beta * h / t);
  ZenithDelays z;
  z.zhd_m = std::pow(x, kG / (kRd * beta)) * zhd0;
  z.zwd_m = std::pow(x, (lambda + 1.0) * kG / (kRd * beta) - 1.0) * zwd0;
  return z;
}

GradientPartials chen_herring_gradient_partials(double el_rad, double az_rad) {
  // Chen & Herring (1997) eq. 10 with C = 0.0032 (hydrostatic); also used for the total gradient.
  const double el = std::max(el_rad, 1.0 * kDegToRad);
  const double mg = 1.0 / (std::sin(el) * std::tan(el) + 0.0032);
  return {mg * std::cos(az_rad), mg * std::sin(az_rad)};
}

SlantTropo slant_tropo_delay(const ZenithDelays& zenith, const MappingFunctions& mf, double el_rad,
                             double az_rad, double g_north_m, double g_east_m) {
  SlantTropo s;
  s.mf = mf;
  s.d_zwd = mf.wet;
  s.d_gradient = chen_herring_gradient_partials(el_rad, az_rad);
  s.delay_m = mf.hydrostatic * zenith.zhd_m + mf.wet * zenith.zwd_m + s.d_gradient.d_gn * g_north_m +
              s.d_gradient.d_ge * g_east_m;
  return s;
}

}  // namespace gilnav
