// Nominal yaw-steering attitude, Sun-orbit angles and Earth shadow; see satellite_attitude.hpp.
#include "gilnav/gnss/satellite_attitude.hpp"

#include <algorithm>
#include <cmath>

#include "gilnav/core/frames.hpp"

namespace gilnav {

namespace {

Eigen::Vector3d inertial_velocity(const Eigen::Vector3d& p_ecef, const Eigen::Vector3d& v_ecef) {
  return v_ecef + Eigen::Vector3d(0.0, 0.0, wgs84::kOmegaE).cross(p_ecef);
}

double clamp1(double x) { return std::max(-1.0, std::min(1.0, x)); }

}  // namespace

SatelliteAxes nominal_yaw_attitude(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& v_sat_ecef,
                                   const Eigen::Vector3d& p_sun_ecef) {
  SatelliteAxes a;
  a.ez = -p_sat_ecef.normalized();
  const Eigen::Vector3d e_sun = (p_sun_ecef - p_sat_ecef).normalized();
  Eigen::Vector3d ey = a.ez.cross(e_sun);
  if (ey.norm() < 1e-12) {
    // Sun on the boresight line: yaw undefined; fall back to ex along the inertial velocity.
    const Eigen::Vector3d v = inertial_velocity(p_sat_ecef, v_sat_ecef);
    ey = a.ez.cross(v);
  }
  a.ey = ey.normalized();
  a.ex = a.ey.cross(a.ez);
  return a;
}

SunOrbitGeometry sun_orbit_geometry(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& v_sat_ecef,
                                    const Eigen::Vector3d& p_sun_ecef) {
  SunOrbitGeometry g;
  const Eigen::Vector3d v_i = inertial_velocity(p_sat_ecef, v_sat_ecef);
  const Eigen::Vector3d h = p_sat_ecef.cross(v_i);
  const Eigen::Vector3d n = h.normalized();  // orbit normal
  const Eigen::Vector3d s = p_sun_ecef.normalized();  // geocentric Sun direction
  g.beta_rad = std::asin(clamp1(n.dot(s)));

  // Midnight direction: minus the Sun's projection onto the orbital plane.
  Eigen::Vector3d s_plane = s - n.dot(s) * n;
  if (s_plane.norm() < 1e-12) s_plane = n.unitOrthogonal();  // Sun on the orbit normal: mu undefined
  const Eigen::Vector3d m = -s_plane.normalized();
  const Eigen::Vector3d u = p_sat_ecef.normalized();
  double mu = std::atan2(u.dot(n.cross(m)), u.dot(m));
  if (mu < 0.0) mu += 2.0 * kPi;
  g.mu_rad = mu;

  const double tb = std::tan(g.beta_rad);
  g.yaw_rad = std::atan2(-tb, std::sin(mu));
  const double mu_dot = h.norm() / p_sat_ecef.squaredNorm();  // angular rate of the orbit [rad/s]
  const double den = std::sin(mu) * std::sin(mu) + tb * tb;
  g.yaw_rate_rad_s = den > 0.0 ? mu_dot * tb * std::cos(mu) / den : 0.0;
  return g;
}

ShadowResult earth_shadow_conical(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& p_sun_ecef) {
  ShadowResult out;
  const Eigen::Vector3d d_sun = p_sun_ecef - p_sat_ecef;
  const double r_sat = p_sat_ecef.norm();
  const double r_ds = d_sun.norm();
  if (r_sat <= wgs84::kA) {  // at or below the surface: treat as no shadow model applicable
    return out;
  }
  const double a = std::asin(std::min(1.0, kSunRadiusM / r_ds));  // apparent Sun radius
  const double b = std::asin(std::min(1.0, wgs84::kA / r_sat));   // apparent Earth radius
  const double c = std::acos(clamp1(-p_sat_ecef.dot(d_sun) / (r_sat * r_ds)));  // Earth-Sun separation
  if (c >= a + b) return out;  // sunlit
  if (c <= b - a) {            // Sun disc fully behind the Earth
    out.state = ShadowState::Umbra;
    out.sun_fraction = 0.0;
    return out;
  }
  // Partial overlap of two discs of radii a (Sun) and b (Earth) at distance c (M&G eq. 3.92-3.94).
  const double x = (c * c + a * a - b * b) / (2.0 * c);
  const double y = std::sqrt(std::max(0.0, a * a - x * x));
  const double area = a * a * std::acos(clamp1(x / a)) + b * b * std::acos(clamp1((c - x) / b)) - c * y;
  out.state = ShadowState::Penumbra;
  out.sun_fraction = std::max(0.0, std::min(1.0, 1.0 - area / (kPi * a * a)));
  return out;
}

bool in_cylindrical_shadow(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& p_sun_ecef) {
  const Eigen::Vector3d s = p_sun_ecef.normalized();
  const double along = p_sat_ecef.dot(s);
  if (along >= 0.0) return false;  // on the day side
  return (p_sat_ecef - along * s).norm() < wgs84::kA;
}

AttitudeStatus satellite_attitude_status(const Eigen::Vector3d& p_sat_ecef, const Eigen::Vector3d& v_sat_ecef,
                                         const Eigen::Vector3d& p_sun_ecef, double max_yaw_rate_rad_s) {
  AttitudeStatus st;
  st.axes = nominal_yaw_attitude(p_sat_ecef, v_sat_ecef, p_sun_ecef);
  st.geometry = sun_orbit_geometry(p_sat_ecef, v_sat_ecef, p_sun_ecef);
  st.shadow = earth_shadow_conical(p_sat_ecef, p_sun_ecef);
  st.eclipsing = st.shadow.state != ShadowState::Sunlit;
  st.in_yaw_turn = std::fabs(st.geometry.yaw_rate_rad_s) > max_yaw_rate_rad_s;
  return st;
}

}  // namespace gilnav
