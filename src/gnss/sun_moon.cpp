// Low-precision Sun/Moon ephemerides and GMST; see sun_moon.hpp.
//
// Sun: Astronomical Almanac low-precision formulas. Moon: Montenbruck & Gill 2000, eqs. 3.46-3.48
// (abridged Brown lunar theory). Angles in degrees / arcseconds, T in Julian centuries of TT.
#include "gilnav/gnss/sun_moon.hpp"

#include <cmath>

#include "gilnav/core/frames.hpp"

namespace gilnav {

namespace {

constexpr double kArcsecToRad = kDegToRad / 3600.0;
constexpr double kMjdGpsEpoch = 44244.0;   // 1980-01-06 00:00 GPST
constexpr double kMjdJ2000 = 51544.5;      // 2000-01-01 12:00 (JD 2451545.0)
constexpr double kTtMinusGpstS = 51.184;   // TT = TAI + 32.184 s, TAI = GPST + 19 s

// Mean obliquity of the ecliptic of date (IAU 1980), rad.
double mean_obliquity_rad(double T) {
  return (23.43929111 - (46.8150 + (0.00059 - 0.001813 * T) * T) * T / 3600.0) * kDegToRad;
}

// Ecliptic (of date) spherical -> equatorial (of date) Cartesian: rotation about x by -eps.
Eigen::Vector3d equatorial_from_ecliptic(const EclipticPosition& e, double eps) {
  const double x = e.dist_m * std::cos(e.lat_rad) * std::cos(e.lon_rad);
  const double y = e.dist_m * std::cos(e.lat_rad) * std::sin(e.lon_rad);
  const double z = e.dist_m * std::sin(e.lat_rad);
  const double ce = std::cos(eps);
  const double se = std::sin(eps);
  return {x, ce * y - se * z, se * y + ce * z};
}

// Inertial of date -> ECEF: rotation about z by GMST.
Eigen::Vector3d ecef_from_mod(const Eigen::Vector3d& p, double gmst) {
  const double c = std::cos(gmst);
  const double s = std::sin(gmst);
  return {c * p.x() + s * p.y(), -s * p.x() + c * p.y(), p.z()};
}

double wrap_2pi(double a) {
  a = std::fmod(a, 2.0 * kPi);
  return a < 0.0 ? a + 2.0 * kPi : a;
}

}  // namespace

double julian_centuries_tt(const GpsTime& t) {
  const double mjd_tt = kMjdGpsEpoch + (t.to_double() + kTtMinusGpstS) / kSecondsPerDay;
  return (mjd_tt - kMjdJ2000) / 36525.0;
}

double mjd_ut1(const GpsTime& t, double ut1_minus_utc_s) {
  const double utc_s = t.to_double() - gps_minus_utc(t) + ut1_minus_utc_s;
  return kMjdGpsEpoch + utc_s / kSecondsPerDay;
}

double gmst_rad(double mjd_ut1_days, double T) {
  // M&G eq. 2.85 (IAU 1982 GMST in degrees, d = days of UT1 since J2000).
  const double d = mjd_ut1_days - kMjdJ2000;
  const double deg = 280.46061837 + 360.98564736629 * d + (0.000387933 - T / 38710000.0) * T * T;
  return wrap_2pi(std::fmod(deg, 360.0) * kDegToRad);
}

EclipticPosition sun_ecliptic(double T) {
  // Astronomical Almanac low-precision Sun (sec. C, "Low precision formulas for the Sun"; 0.01 deg
  // 1950-2050): n days from J2000, mean longitude L and mean anomaly g of date [deg],
  //   lambda = L + 1.915 sin g + 0.020 sin 2g,  R = 1.00014 - 0.01671 cos g - 0.00014 cos 2g [AU].
  // (Preferred over M&G eq. 3.43, whose fixed perigee drifts by 0.32 deg/century: ~0.08 deg in 2025.)
  const double n = T * 36525.0;
  const double L = (280.460 + 0.9856474 * n) * kDegToRad;
  const double g = (357.528 + 0.9856003 * n) * kDegToRad;
  EclipticPosition e;
  e.lon_rad = wrap_2pi(L + (1.915 * std::sin(g) + 0.020 * std::sin(2.0 * g)) * kDegToRad);
  e.lat_rad = 0.0;
  e.dist_m = (1.00014 - 0.01671 * std::cos(g) - 0.00014 * std::cos(2.0 * g)) * kAstronomicalUnitM;
  return e;
}

EclipticPosition moon_ecliptic(double T) {
  // M&G eq. 3.46-3.48. Fundamental arguments [rad]: mean longitude L0 (of date), Moon mean anomaly l,
  // Sun mean anomaly lp, argument of latitude F, mean elongation D.
  const double L0 = (218.31617 + 481267.88088 * T) * kDegToRad;
  const double l = (134.96292 + 477198.86753 * T) * kDegToRad;
  const double lp = (357.52543 + 35999.04944 * T) * kDegToRad;
  const double F = (93.27283 + 483202.01873 * T) * kDegToRad;
  const double D = (297.85027 + 445267.11135 * T) * kDegToRad;

  const double dlon_arcsec = 22640.0 * std::sin(l) + 769.0 * std::sin(2.0 * l) - 4586.0 * std::sin(l - 2.0 * D) +
                             2370.0 * std::sin(2.0 * D) - 668.0 * std::sin(lp) - 412.0 * std::sin(2.0 * F) -
                             212.0 * std::sin(2.0 * l - 2.0 * D) - 206.0 * std::sin(l + lp - 2.0 * D) +
                             192.0 * std::sin(l + 2.0 * D) - 165.0 * std::sin(lp - 2.0 * D) +
                             148.0 * std::sin(l - lp) - 125.0 * std::sin(D) - 110.0 * std::sin(l + lp) -
                             55.0 * std::sin(2.0 * F - 2.0 * D);
  EclipticPosition e;
  e.lon_rad = wrap_2pi(L0 + dlon_arcsec * kArcsecToRad);
  const double lat_arcsec =
      18520.0 * std::sin(F + e.lon_rad - L0 + (412.0 * std::sin(2.0 * F) + 541.0 * std::sin(lp)) * kArcsecToRad) -
      526.0 * std::sin(F - 2.0 * D) + 44.0 * std::sin(l + F - 2.0 * D) - 31.0 * std::sin(-l + F - 2.0 * D) -
      25.0 * std::sin(-2.0 * l + F) - 23.0 * std::sin(lp + F - 2.0 * D) + 21.0 * std::sin(-l + F) +
      11.0 * std::sin(-lp + F - 2.0 * D);
  e.lat_rad = lat_arcsec * kArcsecToRad;
  e.dist_m = (385000.0 - 20905.0 * std::cos(l) - 3699.0 * std::cos(2.0 * D - l) - 2956.0 * std::cos(2.0 * D) -
              570.0 * std::cos(2.0 * l) + 246.0 * std::cos(2.0 * l - 2.0 * D) - 205.0 * std::cos(lp - 2.0 * D) -
              171.0 * std::cos(l + 2.0 * D) - 152.0 * std::cos(l + lp - 2.0 * D)) *
             1e3;
  return e;
}

Eigen::Vector3d sun_position_mod(double T) { return equatorial_from_ecliptic(sun_ecliptic(T), mean_obliquity_rad(T)); }
Eigen::Vector3d moon_position_mod(double T) { return equatorial_from_ecliptic(moon_ecliptic(T), mean_obliquity_rad(T)); }

SunMoonEcef sun_moon_ecef(const GpsTime& t, double ut1_minus_utc_s) {
  const double T = julian_centuries_tt(t);
  SunMoonEcef out;
  out.gmst_rad = gmst_rad(mjd_ut1(t, ut1_minus_utc_s), T);
  out.p_sun_ecef = ecef_from_mod(sun_position_mod(T), out.gmst_rad);
  out.p_moon_ecef = ecef_from_mod(moon_position_mod(T), out.gmst_rad);
  return out;
}

Eigen::Vector3d sun_position_ecef(const GpsTime& t, double ut1_minus_utc_s) {
  const double T = julian_centuries_tt(t);
  return ecef_from_mod(sun_position_mod(T), gmst_rad(mjd_ut1(t, ut1_minus_utc_s), T));
}

Eigen::Vector3d moon_position_ecef(const GpsTime& t, double ut1_minus_utc_s) {
  const double T = julian_centuries_tt(t);
  return ecef_from_mod(moon_position_mod(T), gmst_rad(mjd_ut1(t, ut1_minus_utc_s), T));
}

}  // namespace gilnav
