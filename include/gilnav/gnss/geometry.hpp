// Receiver-satellite geometry: line of sight, azimuth/elevation, and the geometric range with the
// Earth-rotation (Sagnac) correction.
//
// Sagnac: the satellite position is computed in ECEF at transmission time t_tx, but the signal is
// received at t_rx = t_tx + tau in the ECEF frame of t_rx, which has rotated by omega_e * tau about z.
// The satellite position in the reception frame is R3(omega_e tau) p_sat (R3 the frame rotation
//   [cos a, sin a, 0; -sin a, cos a, 0; 0, 0, 1]), and to first order in omega_e tau
//   rho = |p_sat - p_rcv| + omega_e / c * (x_sat y_rcv - y_sat x_rcv)
// (IS-GPS-200 20.3.3.4.3.4; RTCA DO-229 A.4.4.10.4; Ashby 2003, Living Rev. Rel. 6, eq. 20).
#pragma once

#include <Eigen/Core>

namespace gilnav {

struct AzEl {
  double az_rad = 0.0;  // clockwise from north, [0, 2 pi)
  double el_rad = 0.0;  // above the local ellipsoidal horizon, [-pi/2, pi/2]
};

// Unit vector from the receiver to the satellite (ECEF).
Eigen::Vector3d line_of_sight_ecef(const Eigen::Vector3d& p_rcv_ecef, const Eigen::Vector3d& p_sat_ecef);
// Azimuth/elevation of the satellite in the receiver's geodetic ENU frame (WGS84). A receiver at the
// geocentre has no horizon: el = pi/2, az = 0 is returned.
AzEl azimuth_elevation(const Eigen::Vector3d& p_rcv_ecef, const Eigen::Vector3d& p_sat_ecef);

// First-order Sagnac term omega_e / c * (x_sat y_rcv - y_sat x_rcv) [m], satellite at transmission in
// the ECEF frame of transmission time. Positive when the receiver moves (eastward with the Earth)
// away from the satellite during the flight time. |term| < ~40 m for GNSS orbits.
double sagnac_correction_m(const Eigen::Vector3d& p_sat_ecef_tx, const Eigen::Vector3d& p_rcv_ecef);

// Satellite position at transmission expressed in the ECEF frame of reception, tau_s [s] the signal
// flight time (exact rotation R3(omega_e tau)).
Eigen::Vector3d rotate_to_reception_frame(const Eigen::Vector3d& p_sat_ecef_tx, double tau_s);

// Geometric range [m] including Earth rotation: |p_sat - p_rcv| + Sagnac term. If los_ecef is given,
// receives the unit vector receiver -> satellite (the negative of the range partial w.r.t. p_rcv,
// i.e. d rho / d p_rcv = -los^T to the accuracy of the first-order Sagnac term).
double geometric_range_m(const Eigen::Vector3d& p_sat_ecef_tx, const Eigen::Vector3d& p_rcv_ecef,
                         Eigen::Vector3d* los_ecef = nullptr);

}  // namespace gilnav
