// Relativistic corrections for GNSS ranging (IERS Conventions 2010, ch. 10-11; IS-GPS-200 20.3.3.3.3.1).
//
// Periodic satellite clock term: a satellite clock on an eccentric orbit runs at a rate that varies
// with its distance and speed; after removing the constant part (the factory frequency offset), the
// remaining periodic part is dt_rel = -2 (r . v) / c^2 [s]. It is to be ADDED to the broadcast or
// precise clock offset when that product excludes it (broadcast GPS/Galileo/BeiDou and IGS precise
// clocks do exclude it; GLONASS broadcast clocks include it). r . v is the same in ECEF and in an
// inertial frame (v_eci = v_ecef + omega x r and r . (omega x r) = 0), so ECEF inputs are fine.
// For a Kepler orbit the same term is F e sqrt(a) sin(E), F = -2 sqrt(GM) / c^2.
//
// Shapiro (gravitational path) delay, IERS 2010 eq. 11.17 with gamma = 1, Earth only:
//   dS = 2 GM / c^2 * ln((r_sat + r_rcv + rho) / (r_sat + r_rcv - rho))    (~ 2 cm for GNSS)
#pragma once

#include <Eigen/Core>

#include "gilnav/core/frames.hpp"

namespace gilnav {

// -2 (p . v) / c^2 [s]; positions [m], velocities [m/s], any Earth-centred frame (see above).
double relativistic_clock_correction_s(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& v_sat_ecef);

// Kepler form F e sqrt(a) sin(E) [s]: eccentricity e, sqrt of semi-major axis [m^0.5], eccentric
// anomaly E [rad]; gm [m^3/s^2] defaults to WGS84 (GPS); Galileo/BeiDou use their own GM.
double relativistic_clock_correction_kepler_s(double e, double sqrt_a_m, double E_rad, double gm = wgs84::kGM);

// Shapiro delay [m] of the signal path from the satellite to the receiver (ECEF, metres).
double shapiro_delay_m(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& p_rcv_ecef);

}  // namespace gilnav
