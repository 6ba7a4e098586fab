// Sun/Moon analytic ephemerides and GMST against almanac values (Meeus, "Astronomical Algorithms",
// 2nd ed. 1998, examples 12.a, 25.a, 47.a).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/sun_moon.hpp"

using namespace gilnav;

namespace {
// Julian centuries TT from a Julian ephemeris day.
double T_from_jde(double jde) { return (jde - 2451545.0) / 36525.0; }
double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToDeg;
}
}  // namespace

TEST(SunMoon, GmstMeeusExample12a) {
  // 1987 April 10, 0h UT (MJD 46895.0): GMST = 13h 10m 46.3668s = 197.693195 deg.
  const double T = (46895.0 - 51544.5) / 36525.0;
  EXPECT_NEAR(gmst_rad(46895.0, T) * kRadToDeg, 197.693195, 1e-5);
}

TEST(SunMoon, SunMeeusExample25a) {
  // 1992 October 13.0 TD (JDE 2448908.5): geometric longitude of date 199.90988 deg (Meeus low
  // accuracy) / 199.907372 deg (VSOP87, ex. 26.a), R = 0.99760775 AU (VSOP87); apparent
  // RA 198.38083 deg, Dec -7.78507 deg (includes nutation and aberration, ~25 arcsec).
  const double T = T_from_jde(2448908.5);
  const EclipticPosition e = sun_ecliptic(T);
  EXPECT_NEAR(e.lon_rad * kRadToDeg, 199.9074, 0.01);
  EXPECT_NEAR(e.dist_m / kAstronomicalUnitM, 0.997608, 1e-4);  // series: 0.997661 (Meeus low-accuracy 0.99766)
  const Eigen::Vector3d p = sun_position_mod(T);
  const double ra = 198.38083 * kDegToRad;
  const double dec = -7.78507 * kDegToRad;
  const Eigen::Vector3d u_almanac(std::cos(dec) * std::cos(ra), std::cos(dec) * std::sin(ra), std::sin(dec));
  EXPECT_LT(angle_deg(p, u_almanac), 0.1);
  EXPECT_NEAR(p.norm() / kAstronomicalUnitM, 1.0, 0.02);
}

TEST(SunMoon, MoonMeeusExample47a) {
  // 1992 April 12.0 TD (JDE 2448724.5): lambda = 133.162655 deg, beta = -3.229126 deg,
  // distance 368409.7 km (geocentric, mean equinox of date, without nutation).
  const EclipticPosition e = moon_ecliptic(T_from_jde(2448724.5));
  EXPECT_NEAR(e.lon_rad * kRadToDeg, 133.162655, 0.1);
  EXPECT_NEAR(e.lat_rad * kRadToDeg, -3.229126, 0.05);
  EXPECT_NEAR(e.dist_m / 1e3, 368409.7, 600.0);
}

TEST(SunMoon, AgainstIersTideTestVectors) {
  // The IERS 2010 DEHANTTIDEINEL test case (2009-04-13 0h UTC) gives geocentric Sun/Moon vectors
  // from a numerical ephemeris; they are celestial (equator/equinox of date), not Earth-fixed (the
  // Sun's RA 21.5 deg in April, while at 0h UTC its Greenwich longitude is ~180 deg).
  const GpsTime t = gpst_from_utc(CalendarTime{2009, 4, 13, 0, 0, 0.0});
  const double T = julian_centuries_tt(t);
  const Eigen::Vector3d sun(137859926952.015, 54228127881.4350, 23509422341.6960);
  const Eigen::Vector3d moon(-179996231.920342, -312468450.131567, -169288918.592160);
  EXPECT_LT(angle_deg(sun_position_mod(T), sun), 0.01);
  EXPECT_NEAR(sun_position_mod(T).norm() / sun.norm(), 1.0, 1e-4);
  EXPECT_LT(angle_deg(moon_position_mod(T), moon), 0.1);
  EXPECT_NEAR(moon_position_mod(T).norm() - moon.norm(), 0.0, 600e3);
}

TEST(SunMoon, MoonDistanceRangeAndSunDistanceOverAYear) {
  const GpsTime t0 = gpst_from_utc(CalendarTime{2024, 1, 1, 0, 0, 0.0});
  double moon_min = 1e20, moon_max = 0.0, sun_min = 1e20, sun_max = 0.0;
  for (int h = 0; h < 366 * 24; h += 3) {
    const SunMoonEcef sm = sun_moon_ecef(t0 + h * 3600.0);
    moon_min = std::min(moon_min, sm.p_moon_ecef.norm());
    moon_max = std::max(moon_max, sm.p_moon_ecef.norm());
    sun_min = std::min(sun_min, sm.p_sun_ecef.norm());
    sun_max = std::max(sun_max, sm.p_sun_ecef.norm());
  }
  // Moon: perigee >= ~356,400 km, apogee <= ~406,700 km. Sun: 0.9833 .. 1.0167 AU.
  EXPECT_GT(moon_min, 355.0e6);
  EXPECT_LT(moon_min, 362.0e6);
  EXPECT_GT(moon_max, 403.0e6);
  EXPECT_LT(moon_max, 408.0e6);
  EXPECT_NEAR(sun_min / kAstronomicalUnitM, 0.98329, 3e-4);
  EXPECT_NEAR(sun_max / kAstronomicalUnitM, 1.01671, 3e-4);
}

TEST(SunMoon, SunEcefNearJuneSolsticeNoon) {
  // 2020-06-20 21:44 UTC was the solstice: declination +23.436 deg. At 12:00 UTC that day the Sun
  // is near the Greenwich meridian (equation of time -1.6 min -> subsolar longitude ~ +0.4 deg).
  const GpsTime t = gpst_from_utc(CalendarTime{2020, 6, 20, 12, 0, 0.0});
  const Eigen::Vector3d s = sun_position_ecef(t);
  const double dec = std::asin(s.z() / s.norm()) * kRadToDeg;
  const double lon = std::atan2(s.y(), s.x()) * kRadToDeg;
  EXPECT_NEAR(dec, 23.43, 0.05);
  EXPECT_NEAR(lon, 0.4, 0.3);
  // ECEF conversion preserves the distance.
  EXPECT_NEAR(s.norm(), sun_position_mod(julian_centuries_tt(t)).norm(), 1e-3);
}
