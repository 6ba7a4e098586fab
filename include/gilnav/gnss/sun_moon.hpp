// Low-precision analytic Sun and Moon positions and Greenwich mean sidereal time, for solid tides,
// satellite attitude and wind-up.
//  - Sun: Astronomical Almanac low-precision formulas (mean longitude/anomaly of date, equation of
//    centre to 2g), 0.01 deg in direction 1950-2050, ~1e-4 relative in distance.
//  - Moon: Montenbruck & Gill, "Satellite Orbits" (2000), sec. 3.3.2, eqs. 3.46-3.48: several arcmin
//    and ~500 km. M&G give J2000 longitudes by subtracting the general precession 1.3972 deg * T
//    from the mean longitude; here it is not subtracted, so the series refer to the equinox of date.
// The ecliptic positions (mean ecliptic and equinox of date) are rotated by
// the mean obliquity of date into the mean equator and equinox of date, then into ECEF by GMST
// (IAU 1982, M&G eq. 2.85). Nutation (<20 arcsec), the equation of the equinoxes (~1 s) and polar
// motion are ignored: all far below the series' own error, and negligible for tides (<0.1 mm).
//
// Time scales: the series use TT = GPST + 51.184 s; GMST uses UT1 = UTC + (UT1-UTC), UTC from the
// leap-second table of core/time. UT1-UTC (|.| < 0.9 s) may be passed in; 0 is good to ~7 arcsec.
#pragma once

#include <Eigen/Core>

#include "gilnav/core/time.hpp"

namespace gilnav {

constexpr double kAstronomicalUnitM = 149597870700.0;  // IAU 2012 [m]

// Julian centuries of TT since J2000.0 (JD 2451545.0 TT) at a GPST instant.
double julian_centuries_tt(const GpsTime& t);
// Modified Julian date on the UT1 scale at a GPST instant.
double mjd_ut1(const GpsTime& t, double ut1_minus_utc_s = 0.0);
// Greenwich mean sidereal time [rad] in [0, 2 pi) (IAU 1982) from MJD(UT1); t_tt_centuries only
// enters the tiny quadratic/cubic terms (UT1 centuries may be used instead).
double gmst_rad(double mjd_ut1_days, double t_tt_centuries);

// Geocentric positions [m] in the mean equator and equinox of date (quasi-inertial), from TT
// centuries since J2000.
Eigen::Vector3d sun_position_mod(double t_tt_centuries);
Eigen::Vector3d moon_position_mod(double t_tt_centuries);
// Moon ecliptic longitude/latitude of date [rad] and distance [m] (the series itself, for checks).
struct EclipticPosition {
  double lon_rad = 0.0;
  double lat_rad = 0.0;
  double dist_m = 0.0;
};
EclipticPosition sun_ecliptic(double t_tt_centuries);
EclipticPosition moon_ecliptic(double t_tt_centuries);

// Geocentric ECEF positions [m] at a GPST instant.
struct SunMoonEcef {
  Eigen::Vector3d p_sun_ecef = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_moon_ecef = Eigen::Vector3d::Zero();
  double gmst_rad = 0.0;
};
SunMoonEcef sun_moon_ecef(const GpsTime& t, double ut1_minus_utc_s = 0.0);
Eigen::Vector3d sun_position_ecef(const GpsTime& t, double ut1_minus_utc_s = 0.0);
Eigen::Vector3d moon_position_ecef(const GpsTime& t, double ut1_minus_utc_s = 0.0);

}  // namespace gilnav
