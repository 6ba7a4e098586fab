// Carrier phase wind-up (Wu, Wu, Hajj, Bertiger, Lichten 1993, Manuscripta Geodaetica 18:91-98;
// Kouba & Heroux 2001, GPS Solut. 5(2) eq. 7-8).
//
// With k the unit vector from the satellite to the receiver, and the dipole axes (x, y) of the
// satellite (body frame, ECEF components) and of the receiver antenna:
//   D_sat = x_s - k (k . x_s) - k x y_s
//   D_rcv = x_r - k (k . x_r) + k x y_r
//   dphi  = sign(k . (D_sat x D_rcv)) * acos(D_sat . D_rcv / (|D_sat| |D_rcv|))       [rad]
// and the wind-up in cycles is dphi / (2 pi) + N, N the integer keeping it continuous in time.
// Sign convention (as in Wu et al. and the IGS): the correction is in cycles of carrier phase with
// the sign of a phase observable, i.e. L_model [cycles] = rho / lambda + ... + windup. Concretely,
// rotating the receiver antenna counter-clockwise seen from above (positive rotation about its
// boresight +z = up) by an angle a decreases the wind-up by a / (2 pi) cycles; a full turn changes it
// by exactly -1 cycle. With the satellite at the zenith and x_s parallel to x_r the wind-up is 0.
// The constant (half-)cycle part is absorbed by the ambiguity; the time-varying part is not.
//
// Receiver antenna axes: for a static antenna oriented north, receiver_axes_north_west() gives
// x = north, y = west (z = up), the convention of Kouba & Heroux; a vehicle antenna uses its body
// axes rotated into ECEF.
#pragma once

#include <Eigen/Core>

#include "gilnav/gnss/satellite_attitude.hpp"

namespace gilnav {

struct AntennaAxes {
  Eigen::Vector3d ex = Eigen::Vector3d::UnitX();  // ECEF unit vectors
  Eigen::Vector3d ey = Eigen::Vector3d::UnitY();
};

// Static, north-oriented antenna at geodetic latitude/longitude [rad]: x = north, y = west.
AntennaAxes receiver_axes_north_west(double lat_rad, double lon_rad);

// Fractional wind-up in cycles, in (-0.5, 0.5], from the geometry of one epoch.
double wind_up_fraction_cycles(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& p_rcv_ecef,
                               const SatelliteAxes& sat_axes, const AntennaAxes& rcv_axes);

// Continuous wind-up [cycles]: adds the integer n that brings fraction + n closest to prev_cycles.
double unwrap_wind_up_cycles(double fraction_cycles, double prev_cycles);

// One-call form: geometry of this epoch + previous value (0 for the first epoch of an arc).
double phase_wind_up_cycles(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& p_rcv_ecef,
                            const SatelliteAxes& sat_axes, const AntennaAxes& rcv_axes, double prev_cycles);

}  // namespace gilnav
