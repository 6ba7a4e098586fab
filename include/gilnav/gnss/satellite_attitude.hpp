// GNSS satellite nominal (yaw-steering) attitude and Earth-shadow state.
//
// Nominal yaw steering (IGS convention as in Kouba 2009, GPS Solut. 13:1-12; Montenbruck et al. 2015,
// Adv. Space Res. 56, "GNSS satellite geometry and attitude models"):
//   ez = -p_sat / |p_sat|                   (antenna boresight, toward the Earth centre)
//   ey = ez x e_sun / |ez x e_sun|           (solar panel axis, e_sun = unit vector satellite -> Sun)
//   ex = ey x ez                             (completes the right-handed triad; ex . e_sun > 0,
//                                             i.e. +x points into the hemisphere that contains the Sun)
// This is the IGS "+x toward the Sun" convention (GPS IIA/IIF/III, Galileo, GLONASS-M per the IGS
// frame definitions); GPS Block IIR's manufacturer frame has x, y flipped, which the caller must
// apply (a constant 180 deg yaw: only a half-cycle wind-up offset and the PCO sign).
//
// Geometry angles: beta = Sun elevation above the orbital plane (positive on the side of the orbit
// normal h = r x v_inertial), mu = orbit angle of the satellite measured from orbit midnight (the
// point farthest from the Sun) in the direction of motion. Nominal yaw angle (Kouba 2009 eq. 1):
// psi = atan2(-tan beta, sin mu), the right-handed rotation about +ez (nadir) that takes the
// along-track (inertial velocity) direction into +x (checked in the tests); its rate
//   psi_dot = mu_dot tan(beta) cos(mu) / (sin^2 mu + tan^2 beta).
// Noon/midnight turns (documented simplification): no yaw-manoeuvre model; the satellite is FLAGGED
// as "in a turn" where the nominal yaw rate exceeds its hardware maximum, which happens near
// noon/midnight for small |beta| (|beta| below ~1-4 deg depending on the rate). Default 0.10 deg/s
// (conservative, about the GPS IIA/IIF limits; GPS IIR ~0.20, GLONASS-M ~0.25 deg/s, Kouba 2009,
// Dilssner et al. 2011). Not modelled: eclipse-season yaw behaviour (IIA shadow crossing and
// post-shadow recovery, IIF/GLONASS midnight turns at constant rate), BeiDou orbit-normal mode,
// Galileo smoothed-yaw law. Callers should down-weight or exclude phase from flagged and eclipsing
// satellites (and, for GPS IIA, for ~30 min after shadow exit).
//
// Earth shadow (Montenbruck & Gill 2000, sec. 3.4.2): conical model with the apparent radii of the
// Sun and the Earth (spherical, R = 6378.137 km) seen from the satellite, giving the fraction of the
// solar disc visible (1 sunlit, 0 umbra, in between penumbra); plus the simple cylindrical test.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gilnav/core/frames.hpp"

namespace gilnav {

constexpr double kSunRadiusM = 696000.0e3;  // M&G sec. 3.4.2

// Satellite body axes as ECEF unit vectors.
struct SatelliteAxes {
  Eigen::Vector3d ex = Eigen::Vector3d::UnitX();
  Eigen::Vector3d ey = Eigen::Vector3d::UnitY();
  Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
};

// Nominal yaw-steering axes. Degenerate when the Sun, satellite and Earth centre are collinear
// (exactly at noon/midnight with beta = 0): the axes from v (along-track for ex) are returned then.
SatelliteAxes nominal_yaw_attitude(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& v_sat_ecef,
                                   const Eigen::Vector3d& p_sun_ecef);

// Orbit geometry w.r.t. the Sun. v_sat_ecef is the ECEF velocity (converted internally to the
// inertial velocity v + omega_e x p, which defines the orbital plane).
struct SunOrbitGeometry {
  double beta_rad = 0.0;          // Sun elevation above the orbital plane, [-pi/2, pi/2]
  double mu_rad = 0.0;            // orbit angle from midnight, [0, 2 pi); noon at pi
  double yaw_rad = 0.0;           // nominal yaw angle psi, (-pi, pi]
  double yaw_rate_rad_s = 0.0;    // nominal yaw rate
};
SunOrbitGeometry sun_orbit_geometry(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& v_sat_ecef,
                                    const Eigen::Vector3d& p_sun_ecef);

enum class ShadowState { Sunlit, Penumbra, Umbra };
struct ShadowResult {
  ShadowState state = ShadowState::Sunlit;
  double sun_fraction = 1.0;  // visible fraction of the solar disc, [0, 1]
};
// Conical Earth shadow.
ShadowResult earth_shadow_conical(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& p_sun_ecef);
// Cylindrical Earth shadow: behind the Earth w.r.t. the Sun and within one Earth radius of the
// Earth-Sun line.
bool in_cylindrical_shadow(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& p_sun_ecef);

// Everything a PPP caller needs per satellite and epoch.
struct AttitudeStatus {
  SatelliteAxes axes;
  SunOrbitGeometry geometry;
  ShadowResult shadow;
  bool eclipsing = false;      // penumbra or umbra
  bool in_yaw_turn = false;    // nominal yaw rate above max_yaw_rate_rad_s (noon/midnight turn)
  bool attitude_nominal() const { return !eclipsing && !in_yaw_turn; }
};
AttitudeStatus satellite_attitude_status(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& v_sat_ecef,
                                         const Eigen::Vector3d& p_sun_ecef,
                                         double max_yaw_rate_rad_s = 0.10 * kDegToRad);

}  // namespace gilnav
