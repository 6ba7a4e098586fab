// Solid Earth tide, IERS Conventions 2010 sec. 7.1.1; see solid_tide.hpp.
//
// The Step 1 out-of-phase and l^(1) terms are evaluated in the station's local frame (radial r,
// north n, east e, with geocentric latitude phi and longitude lambda) from the body's geocentric
// latitude Phi_j and longitude lambda_j, with F_j = GM_j R_e^4 / (GM_e R_j^3) and
// dl = lambda - lambda_j (IERS 2010 eqs. 7.10-7.13, written out):
//   diurnal out of phase:  dr = -3/4 h^I F sin2Phi sin2phi sin(dl)
//                          dn = -3/2 l^I F sin2Phi cos2phi sin(dl),  de = -3/2 l^I F sin2Phi sin(phi) cos(dl)
//   semidiurnal:           dr = -3/4 h^I F cos^2Phi cos^2phi sin(2dl)
//                          dn = +3/4 l^I F cos^2Phi sin2phi sin(2dl), de = -3/2 l^I F cos^2Phi cos(phi) cos(2dl)
//   l^(1) diurnal:         dn = -3/2 l1 F sin2Phi sin^2phi cos(dl),  de = +3/2 l1 F sin2Phi sin(phi) cos2phi sin(dl)
//   l^(1) semidiurnal:     dn = -3/2 l1 F cos^2Phi sin(phi) cos(phi) cos(2dl)
//                          de = -3/2 l1 F cos^2Phi sin^2(phi) cos(phi) sin(2dl)
#include "gilnav/gnss/solid_tide.hpp"

#include <cmath>

#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/sun_moon.hpp"

namespace gilnav {

namespace {

// Station geocentric angles and the local unit vectors (radial, north, east) in ECEF.
struct LocalFrame {
  double sin_phi, cos_phi, lambda;
  Eigen::Vector3d r, n, e;
};

LocalFrame local_frame(const Eigen::Vector3d& p) {
  LocalFrame f;
  const double rho = std::hypot(p.x(), p.y());
  const double rr = p.norm();
  f.sin_phi = p.z() / rr;
  f.cos_phi = rho / rr;
  f.lambda = std::atan2(p.y(), p.x());
  const double cl = std::cos(f.lambda);
  const double sl = std::sin(f.lambda);
  f.r = Eigen::Vector3d(f.cos_phi * cl, f.cos_phi * sl, f.sin_phi);
  f.n = Eigen::Vector3d(-f.sin_phi * cl, -f.sin_phi * sl, f.cos_phi);
  f.e = Eigen::Vector3d(-sl, cl, 0.0);
  return f;
}

double degree2_factor(const Eigen::Vector3d& p_body, double mass_ratio) {
  const double ratio = tide::kEarthRadiusM / p_body.norm();
  return mass_ratio * tide::kEarthRadiusM * ratio * ratio * ratio;
}

// Out-of-phase (h^I, l^I) and l^(1) Step 1 terms of one body.
Eigen::Vector3d step1_corrections(const LocalFrame& f, const Eigen::Vector3d& p_body, double mass_ratio) {
  const double F = degree2_factor(p_body, mass_ratio);
  const double sin_Phi = p_body.z() / p_body.norm();
  const double cos2_Phi = 1.0 - sin_Phi * sin_Phi;               // cos^2 Phi_j
  const double sin_2Phi = 2.0 * sin_Phi * std::sqrt(cos2_Phi);   // sin 2 Phi_j
  const double dl = f.lambda - std::atan2(p_body.y(), p_body.x());
  const double sp = f.sin_phi;
  const double cp = f.cos_phi;
  const double sin_2phi = 2.0 * sp * cp;
  const double cos_2phi = cp * cp - sp * sp;

  constexpr double kHiDiurnal = -0.0025, kLiDiurnal = -0.0007;
  constexpr double kHiSemi = -0.0022, kLiSemi = -0.0007;
  constexpr double kL1Diurnal = 0.0012, kL1Semi = 0.0024;

  double dr = -0.75 * kHiDiurnal * F * sin_2Phi * sin_2phi * std::sin(dl);
  double dn = -1.5 * kLiDiurnal * F * sin_2Phi * cos_2phi * std::sin(dl);
  double de = -1.5 * kLiDiurnal * F * sin_2Phi * sp * std::cos(dl);

  dr += -0.75 * kHiSemi * F * cos2_Phi * cp * cp * std::sin(2.0 * dl);
  dn += 0.75 * kLiSemi * F * cos2_Phi * sin_2phi * std::sin(2.0 * dl);
  de += -1.5 * kLiSemi * F * cos2_Phi * cp * std::cos(2.0 * dl);

  dn += -1.5 * kL1Diurnal * F * sin_2Phi * sp * sp * std::cos(dl);
  de += 1.5 * kL1Diurnal * F * sin_2Phi * sp * cos_2phi * std::sin(dl);

  dn += -1.5 * kL1Semi * F * cos2_Phi * sp * cp * std::cos(2.0 * dl);
  de += -1.5 * kL1Semi * F * cos2_Phi * sp * sp * cp * std::sin(2.0 * dl);
  return dr * f.r + dn * f.n + de * f.e;
}

// Fundamental arguments [deg] (Simon et al. 1994, as in IERS 2010 ch. 7 Step 2), T in TT centuries.
struct DoodsonArgs {
  double tau, s, h, p, n_prime, ps;
};

DoodsonArgs doodson_args(double T, double fhr_ut) {
  DoodsonArgs a;
  double s = 218.31664563 + (481267.88194 + (-0.0014663889 + 0.00000185139 * T) * T) * T;
  a.tau = fhr_ut * 15.0 + 280.4606184 + (36000.7700536 + (0.00038793 - 0.0000000258 * T) * T) * T - s;
  // Precession of the equinox added to s after forming tau (mean longitude of the Moon of date).
  s += (1.396971278 + (0.000308889 + (0.000000021 + 0.000000007 * T) * T) * T) * T;
  a.s = s;
  a.h = 280.46645 + (36000.7697489 + (0.00030322222 + (0.000000020 - 0.00000000654 * T) * T) * T) * T;
  a.p = 83.35324312 + (4069.01363525 + (-0.01032172222 + (-0.0000124991 + 0.00000005263 * T) * T) * T) * T;
  a.n_prime = 234.95544499 + (1934.13626197 + (-0.00207561111 + (-0.00000213944 + 0.00000001650 * T) * T) * T) * T;
  a.ps = 282.93734098 + (1.71945766667 + (0.00045688889 + (-0.00000001778 - 0.00000000334 * T) * T) * T) * T;
  return a;
}

struct TideRow {
  int mult[5];  // multipliers of s, h, p, N', p_s
  double r_ip, r_op, t_ip, t_op;  // [mm]
};

// IERS Conventions 2010 table 7.3a (diurnal band, degree 2 order 1): multipliers of (s, h, p, N', ps)
// added to tau, and dR_ip, dR_op, dT_ip, dT_op [mm]. All-zero rows omitted.
constexpr TideRow kDiurnal[] = {
    {{-3, 0, 2, 0, 0}, -0.01, 0.00, 0.00, 0.00},
    {{-3, 2, 0, 0, 0}, -0.01, 0.00, 0.00, 0.00},
    {{-2, 0, 1, -1, 0}, -0.02, 0.00, 0.00, 0.00},
    {{-2, 0, 1, 0, 0}, -0.08, 0.00, -0.01, 0.01},
    {{-2, 2, -1, 0, 0}, -0.02, 0.00, 0.00, 0.00},
    {{-1, 0, 0, -1, 0}, -0.10, 0.00, 0.00, 0.00},
    {{-1, 0, 0, 0, 0}, -0.51, 0.00, -0.02, 0.03},
    {{-1, 2, 0, 0, 0}, 0.01, 0.00, 0.00, 0.00},
    {{0, -2, 1, 0, 0}, 0.01, 0.00, 0.00, 0.00},
    {{0, 0, -1, 0, 0}, 0.02, 0.00, 0.00, 0.00},
    {{0, 0, 1, 0, 0}, 0.06, 0.00, 0.00, 0.00},
    {{0, 0, 1, 1, 0}, 0.01, 0.00, 0.00, 0.00},
    {{0, 2, -1, 0, 0}, 0.01, 0.00, 0.00, 0.00},
    {{1, -3, 0, 0, 1}, -0.06, 0.00, 0.00, 0.00},
    {{1, -2, 0, -1, 0}, 0.01, 0.00, 0.00, 0.00},
    {{1, -2, 0, 0, 0}, -1.23, -0.07, 0.06, 0.01},
    {{1, -1, 0, 0, -1}, 0.02, 0.00, 0.00, 0.00},
    {{1, -1, 0, 0, 1}, 0.04, 0.00, 0.00, 0.00},
    {{1, 0, 0, -1, 0}, -0.22, 0.01, 0.01, 0.00},
    {{1, 0, 0, 0, 0}, 12.00, -0.80, -0.67, -0.03},
    {{1, 0, 0, 1, 0}, 1.73, -0.12, -0.10, 0.00},
    {{1, 0, 0, 2, 0}, -0.04, 0.00, 0.00, 0.00},
    {{1, 1, 0, 0, -1}, -0.50, -0.01, 0.03, 0.00},
    {{1, 1, 0, 0, 1}, 0.01, 0.00, 0.00, 0.00},
    {{0, 1, 0, 1, -1}, -0.01, 0.00, 0.00, 0.00},
    {{1, 2, -2, 0, 0}, -0.01, 0.00, 0.00, 0.00},
    {{1, 2, 0, 0, 0}, -0.11, 0.01, 0.01, 0.00},
    {{2, -2, 1, 0, 0}, -0.01, 0.00, 0.00, 0.00},
    {{2, 0, -1, 0, 0}, -0.02, 0.00, 0.00, 0.00},
};

// IERS Conventions 2010 table 7.3b (long-period band, degree 2 order 0): multipliers, then
// dR_ip, dT_ip, dR_op, dT_op [mm] (note the column order differs from table 7.3a).
struct LongPeriodRow {
  int mult[5];
  double r_ip, t_ip, r_op, t_op;
};
constexpr LongPeriodRow kLongPeriod[] = {
    {{0, 0, 0, 1, 0}, 0.47, 0.23, 0.16, 0.07},
    {{0, 2, 0, 0, 0}, -0.20, -0.12, -0.11, -0.05},
    {{1, 0, -1, 0, 0}, -0.11, -0.08, -0.09, -0.04},
    {{2, 0, 0, 0, 0}, -0.13, -0.11, -0.15, -0.07},
    {{2, 0, 0, 1, 0}, -0.05, -0.05, -0.06, -0.03},
};

template <class Row>
double row_argument_deg(const Row& row, const DoodsonArgs& a) {
  return row.mult[0] * a.s + row.mult[1] * a.h + row.mult[2] * a.p + row.mult[3] * a.n_prime + row.mult[4] * a.ps;
}

}  // namespace

Eigen::Vector3d solid_tide_in_phase_ecef(const Eigen::Vector3d& p_sta_ecef, const Eigen::Vector3d& p_body_ecef,
                                         double mass_ratio) {
  using namespace tide;
  const double r_sta = p_sta_ecef.norm();
  const double r_body = p_body_ecef.norm();
  if (r_sta <= 0.0 || r_body <= 0.0) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d u_sta = p_sta_ecef / r_sta;
  const Eigen::Vector3d u_body = p_body_ecef / r_body;
  const double cpsi = u_body.dot(u_sta);  // cosine of the body's geocentric zenith angle

  // Latitude dependence of h2, l2 (eq. 7.2) with geocentric latitude: (3 sin^2 phi - 1)/2.
  const double sin_phi = u_sta.z();
  const double p2_lat = (3.0 * sin_phi * sin_phi - 1.0) / 2.0;
  const double h2 = kH20 - 0.0006 * p2_lat;
  const double l2 = kL20 + 0.0002 * p2_lat;

  const double fac2 = degree2_factor(p_body_ecef, mass_ratio);  // GM_j R^4 / (GM_e R_j^3)
  const double fac3 = fac2 * kEarthRadiusM / r_body;             // GM_j R^5 / (GM_e R_j^4)

  const Eigen::Vector3d horiz = u_body - cpsi * u_sta;  // transverse direction towards the body
  const Eigen::Vector3d d2 = h2 * (1.5 * cpsi * cpsi - 0.5) * u_sta + 3.0 * l2 * cpsi * horiz;
  const Eigen::Vector3d d3 =
      kH3 * (2.5 * cpsi * cpsi * cpsi - 1.5 * cpsi) * u_sta + kL3 * (7.5 * cpsi * cpsi - 1.5) * horiz;
  return fac2 * d2 + fac3 * d3;
}

Eigen::Vector3d solid_tide_step1_ecef(const Eigen::Vector3d& p_sta_ecef, const Eigen::Vector3d& p_sun_ecef,
                                      const Eigen::Vector3d& p_moon_ecef) {
  if (p_sta_ecef.norm() <= 0.0) return Eigen::Vector3d::Zero();
  const LocalFrame f = local_frame(p_sta_ecef);
  return solid_tide_in_phase_ecef(p_sta_ecef, p_sun_ecef, tide::kMassRatioSun) +
         solid_tide_in_phase_ecef(p_sta_ecef, p_moon_ecef, tide::kMassRatioMoon) +
         step1_corrections(f, p_sun_ecef, tide::kMassRatioSun) + step1_corrections(f, p_moon_ecef, tide::kMassRatioMoon);
}

Eigen::Vector3d solid_tide_step2_diurnal_ecef(const Eigen::Vector3d& p_sta_ecef, double T, double fhr_ut) {
  // Eq. 7.12: for each constituent f with argument theta_f = tau + sum(mult * args):
  //   dr = (dR_ip sin(theta_f + lambda) + dR_op cos(theta_f + lambda)) sin 2phi
  //   dn = (dT_ip sin(theta_f + lambda) + dT_op cos(theta_f + lambda)) cos 2phi
  //   de = (dT_ip cos(theta_f + lambda) - dT_op sin(theta_f + lambda)) sin phi
  if (p_sta_ecef.norm() <= 0.0) return Eigen::Vector3d::Zero();
  const LocalFrame f = local_frame(p_sta_ecef);
  const DoodsonArgs a = doodson_args(T, fhr_ut);
  const double sin_2phi = 2.0 * f.sin_phi * f.cos_phi;
  const double cos_2phi = f.cos_phi * f.cos_phi - f.sin_phi * f.sin_phi;
  double dr = 0.0, dn = 0.0, de = 0.0;
  for (const TideRow& row : kDiurnal) {
    const double arg = std::fmod(a.tau + row_argument_deg(row, a), 360.0) * kDegToRad + f.lambda;
    const double s = std::sin(arg);
    const double c = std::cos(arg);
    dr += (row.r_ip * s + row.r_op * c) * sin_2phi;
    dn += (row.t_ip * s + row.t_op * c) * cos_2phi;
    de += (row.t_ip * c - row.t_op * s) * f.sin_phi;
  }
  return 1e-3 * (dr * f.r + dn * f.n + de * f.e);
}

Eigen::Vector3d solid_tide_step2_long_period_ecef(const Eigen::Vector3d& p_sta_ecef, double T) {
  // Eq. 7.13: dr = (dR_ip cos theta_f + dR_op sin theta_f) (3 sin^2 phi - 1)/2,
  //           dn = (dT_ip cos theta_f + dT_op sin theta_f) sin 2phi.
  if (p_sta_ecef.norm() <= 0.0) return Eigen::Vector3d::Zero();
  const LocalFrame f = local_frame(p_sta_ecef);
  const DoodsonArgs a = doodson_args(T, 0.0);
  const double p2 = (3.0 * f.sin_phi * f.sin_phi - 1.0) / 2.0;
  const double sin_2phi = 2.0 * f.sin_phi * f.cos_phi;
  double dr = 0.0, dn = 0.0;
  for (const LongPeriodRow& row : kLongPeriod) {
    const double arg = std::fmod(row_argument_deg(row, a), 360.0) * kDegToRad;
    dr += (row.r_ip * std::cos(arg) + row.r_op * std::sin(arg)) * p2;
    dn += (row.t_ip * std::cos(arg) + row.t_op * std::sin(arg)) * sin_2phi;
  }
  return 1e-3 * (dr * f.r + dn * f.n);
}

Eigen::Vector3d solid_earth_tide_ecef(const Eigen::Vector3d& p_sta_ecef, const Eigen::Vector3d& p_sun_ecef,
                                      const Eigen::Vector3d& p_moon_ecef, const GpsTime& t, double ut1_minus_utc_s) {
  const double T = julian_centuries_tt(t);
  const double mjd = mjd_ut1(t, ut1_minus_utc_s);
  const double fhr_ut = (mjd - std::floor(mjd)) * 24.0;
  return solid_tide_step1_ecef(p_sta_ecef, p_sun_ecef, p_moon_ecef) +
         solid_tide_step2_diurnal_ecef(p_sta_ecef, T, fhr_ut) + solid_tide_step2_long_period_ecef(p_sta_ecef, T);
}

}  // namespace gilnav
