// Solid Earth tide station displacement, IERS Conventions 2010 (Petit & Luzum, TN 36), sec. 7.1.1.
//
// Step 1 (frequency independent, computed from the Sun/Moon positions):
//  - in phase, degree 2 and 3 (eqs. 7.5, 7.6):
//      dr = sum_{j = Moon, Sun} GM_j R_e^4 / (GM_e R_j^3) * [ h2 r (3/2 (Rj.r)^2 - 1/2)
//                                                      + 3 l2 (Rj.r) (Rj - (Rj.r) r) ]
//         + sum_j GM_j R_e^5 / (GM_e R_j^4) * [ h3 r (5/2 (Rj.r)^3 - 3/2 (Rj.r))
//                                             + l3 (15/2 (Rj.r)^2 - 3/2) (Rj - (Rj.r) r) ]
//    r, Rj unit vectors of station and body; h2 = 0.6078 - 0.0006 (3 sin^2 phi - 1)/2,
//    l2 = 0.0847 + 0.0002 (3 sin^2 phi - 1)/2 (eq. 7.2, phi geocentric latitude), h3 = 0.292, l3 = 0.015;
//  - out of phase (mantle anelasticity), diurnal and semidiurnal (eqs. 7.10, 7.11: h^I = -0.0025,
//    l^I = -0.0007 diurnal; h^I = -0.0022, l^I = -0.0007 semidiurnal);
//  - latitude dependence l^(1) of the transverse displacement (eqs. 7.12, 7.13: 0.0012 diurnal,
//    0.0024 semidiurnal).
// Step 2 (frequency dependent corrections, need the time):
//  - diurnal band, eq. 7.12 with table 7.3a (K1 dominates, ~12 mm x sin 2phi radial);
//  - long-period band, eq. 7.13 with table 7.3b (< 1 mm).
//  Arguments: Doodson tau = 15 deg * UT hours + mean longitude of the Sun (GMST-like) - s, and the
//  fundamental arguments s, h, p, N' = -Omega, p_s of Simon et al. (1994) in TT centuries.
//
// Permanent tide: the displacement returned INCLUDES the permanent (zero-frequency) part ("Step 3"
// of the IERS text, restoring it, is not applied), i.e. it is the correction to "conventional tide
// free" coordinates such as ITRF2014/2020 and IGS products: p_instantaneous(t) = p_itrf + dr.
// Validated against the IERS DEHANTTIDEINEL test case (test/solid_tide_test.cpp).
#pragma once

#include <Eigen/Core>

#include "gilnav/core/time.hpp"

namespace gilnav {

namespace tide {
constexpr double kMassRatioSun = 332946.0482;     // GM_sun / GM_earth (IERS 2010 / IAU CBE)
constexpr double kMassRatioMoon = 0.0123000371;   // GM_moon / GM_earth
constexpr double kEarthRadiusM = 6378136.6;       // IERS 2010 R_e for tides
constexpr double kH20 = 0.6078;
constexpr double kL20 = 0.0847;
constexpr double kH3 = 0.292;
constexpr double kL3 = 0.015;
}  // namespace tide

// Full model (Step 1 + Step 2) [m, ECEF] for a station at p_sta_ecef [m], geocentric ECEF Sun and
// Moon positions [m] (e.g. sun_moon_ecef(t)) and the epoch t (GPST; UT1 = UTC + ut1_minus_utc_s).
// Typical size: radial up to ~0.4 m, horizontal up to ~0.1 m.
Eigen::Vector3d solid_earth_tide_ecef(const Eigen::Vector3d& p_sta_ecef, const Eigen::Vector3d& p_sun_ecef,
                                      const Eigen::Vector3d& p_moon_ecef, const GpsTime& t,
                                      double ut1_minus_utc_s = 0.0);

// Step 1 only (in phase degree 2/3 + out-of-phase + l^(1)); needs no time.
Eigen::Vector3d solid_tide_step1_ecef(const Eigen::Vector3d& p_sta_ecef, const Eigen::Vector3d& p_sun_ecef,
                                      const Eigen::Vector3d& p_moon_ecef);
// In-phase degree 2 and 3 part of Step 1 for one body of mass ratio GM_j / GM_e.
Eigen::Vector3d solid_tide_in_phase_ecef(const Eigen::Vector3d& p_sta_ecef, const Eigen::Vector3d& p_body_ecef,
                                         double mass_ratio);
// Step 2 corrections [m, ECEF]: T_tt in Julian centuries of TT since J2000, fhr_ut the UT hours of
// the day [0, 24).
Eigen::Vector3d solid_tide_step2_diurnal_ecef(const Eigen::Vector3d& p_sta_ecef, double t_tt_centuries,
                                              double fhr_ut);
Eigen::Vector3d solid_tide_step2_long_period_ecef(const Eigen::Vector3d& p_sta_ecef, double t_tt_centuries);

}  // namespace gilnav
