// Earth frames: WGS84 ECEF <-> geodetic, local ENU / NED rotations, ENU error of one point w.r.t. another.
// Naming: R_a_b rotates vectors from frame b into frame a (v_a = R_a_b * v_b).
#pragma once

#include <Eigen/Core>

namespace gilnav {

namespace wgs84 {
constexpr double kA = 6378137.0;                    // semi-major axis [m]
constexpr double kF = 1.0 / 298.257223563;          // flattening
constexpr double kB = kA * (1.0 - kF);              // semi-minor axis [m]
constexpr double kE2 = kF * (2.0 - kF);             // first eccentricity squared
constexpr double kOmegaE = 7.2921151467e-5;         // Earth rotation rate [rad/s]
constexpr double kGM = 3.986004418e14;              // gravitational constant [m^3/s^2]
}  // namespace wgs84

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kRadToDeg = 180.0 / kPi;

// Geodetic latitude [rad], longitude [rad], ellipsoidal height [m].
struct Geodetic {
  double lat = 0.0;
  double lon = 0.0;
  double h = 0.0;
};

Eigen::Vector3d ecef_from_geodetic(const Geodetic& g);
// Exact to well below 0.1 mm everywhere from the Earth's centre region outward, poles included.
Geodetic geodetic_from_ecef(const Eigen::Vector3d& p_ecef);

// Rotation from ECEF into the local east-north-up / north-east-down frame at (lat, lon).
Eigen::Matrix3d R_enu_ecef(double lat, double lon);
Eigen::Matrix3d R_ned_ecef(double lat, double lon);

// Error of p_est_ecef relative to p_ref_ecef, expressed in the ENU frame at p_ref_ecef.
Eigen::Vector3d enu_error(const Eigen::Vector3d& p_est_ecef, const Eigen::Vector3d& p_ref_ecef);

}  // namespace gilnav
