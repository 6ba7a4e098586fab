// Nominal yaw attitude, Sun-orbit angles, yaw-turn flag and Earth shadow.
#include <gtest/gtest.h>

#include <cmath>

#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/satellite_attitude.hpp"
#include "gilnav/gnss/sun_moon.hpp"

using namespace gilnav;

namespace {
constexpr double kR = 26560e3;
constexpr double kAu = 1.495978707e11;
// Circular orbit in the equatorial plane (inertial = ECEF at this instant), argument u [rad];
// returns position and ECEF velocity.
void circular(double u, Eigen::Vector3d* p, Eigen::Vector3d* v_ecef) {
  const double vs = std::sqrt(wgs84::kGM / kR);
  *p = Eigen::Vector3d(kR * std::cos(u), kR * std::sin(u), 0.0);
  const Eigen::Vector3d v_i(-vs * std::sin(u), vs * std::cos(u), 0.0);
  *v_ecef = v_i - Eigen::Vector3d(0, 0, wgs84::kOmegaE).cross(*p);
}
Eigen::Vector3d sun_at(double lon, double lat) {
  return kAu * Eigen::Vector3d(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
}
}  // namespace

TEST(SatelliteAttitude, NominalAxesOrthonormalAndSunward) {
  Eigen::Vector3d p, v;
  circular(1.0, &p, &v);
  const Eigen::Vector3d sun = sun_at(0.3, 0.2);
  const SatelliteAxes a = nominal_yaw_attitude(p, v, sun);
  EXPECT_NEAR(a.ex.norm(), 1.0, 1e-14);
  EXPECT_NEAR(a.ey.norm(), 1.0, 1e-14);
  EXPECT_NEAR(a.ez.norm(), 1.0, 1e-14);
  EXPECT_NEAR(a.ex.dot(a.ey), 0.0, 1e-14);
  EXPECT_NEAR((a.ex.cross(a.ey) - a.ez).norm(), 0.0, 1e-14);  // right-handed
  EXPECT_NEAR((a.ez + p.normalized()).norm(), 0.0, 1e-14);    // boresight to the geocentre
  const Eigen::Vector3d e_sun = (sun - p).normalized();
  EXPECT_NEAR(a.ey.dot(e_sun), 0.0, 1e-14);  // Sun in the x-z plane (panels can face it)
  EXPECT_GT(a.ex.dot(e_sun), 0.0);           // +x toward the Sun
}

TEST(SatelliteAttitude, BetaMuAndYawAngle) {
  // Equatorial orbit (normal +z), Sun at declination 20 deg, longitude 0: beta = +20 deg.
  // Satellite at u = 90 deg: midnight is at u = 180 deg, so mu = 270 deg (moving toward midnight).
  Eigen::Vector3d p, v;
  circular(kPi / 2.0, &p, &v);
  const Eigen::Vector3d sun = sun_at(0.0, 20.0 * kDegToRad);
  const SunOrbitGeometry g = sun_orbit_geometry(p, v, sun);
  EXPECT_NEAR(g.beta_rad * kRadToDeg, 20.0, 1e-6);  // Sun at AU distance: geocentric = topocentric to 1e-6
  EXPECT_NEAR(g.mu_rad * kRadToDeg, 270.0, 1e-9);
  // Kouba: psi = atan2(-tan beta, sin mu) = atan2(-0.36397, -1) = -160.0 deg (|psi| = 180 - 20).
  EXPECT_NEAR(g.yaw_rad * kRadToDeg, -160.0, 1e-6);
  // The yaw angle is the angle between the along-track direction and +x of the nominal attitude.
  const SatelliteAxes a = nominal_yaw_attitude(p, v, sun);
  const Eigen::Vector3d along = (v + Eigen::Vector3d(0, 0, wgs84::kOmegaE).cross(p)).normalized();
  EXPECT_NEAR(std::acos(a.ex.dot(along)) * kRadToDeg, std::fabs(g.yaw_rad) * kRadToDeg, 1e-4);
  // Check over a whole orbit and another beta.
  const Eigen::Vector3d sun2 = sun_at(1.0, -35.0 * kDegToRad);
  for (double u = 0.05; u < 2.0 * kPi; u += 0.3) {
    circular(u, &p, &v);
    const SunOrbitGeometry gg = sun_orbit_geometry(p, v, sun2);
    const SatelliteAxes aa = nominal_yaw_attitude(p, v, sun2);
    const Eigen::Vector3d al = (v + Eigen::Vector3d(0, 0, wgs84::kOmegaE).cross(p)).normalized();
    // Signed: rotation about +ez from along-track to +x.
    EXPECT_NEAR(std::atan2(al.cross(aa.ex).dot(aa.ez), al.dot(aa.ex)), gg.yaw_rad, 2e-4) << u;
  }
}

TEST(SatelliteAttitude, YawTurnFlagNearNoonForSmallBeta) {
  // beta = 0.5 deg: near noon (u = 0, Sun at lon 0) the nominal yaw rate is
  // mu_dot tan(b) cos(mu) / (sin^2 mu + tan^2 b) ~ 1.46e-4 / 0.00873 rad/s ~ 0.96 deg/s -> flagged.
  Eigen::Vector3d p, v;
  circular(0.0, &p, &v);
  const AttitudeStatus s = satellite_attitude_status(p, v, sun_at(0.0, 0.5 * kDegToRad));
  EXPECT_TRUE(s.in_yaw_turn);
  EXPECT_FALSE(s.attitude_nominal());
  EXPECT_NEAR(std::fabs(s.geometry.yaw_rate_rad_s) * kRadToDeg, 0.96, 0.02);
  // Same place, beta = 30 deg: slow yaw, sunlit -> nominal.
  const AttitudeStatus s30 = satellite_attitude_status(p, v, sun_at(0.0, 30.0 * kDegToRad));
  EXPECT_FALSE(s30.in_yaw_turn);
  EXPECT_TRUE(s30.attitude_nominal());
  // Small beta but far from noon/midnight (u = 90 deg): no turn.
  circular(kPi / 2.0, &p, &v);
  EXPECT_FALSE(satellite_attitude_status(p, v, sun_at(0.0, 0.5 * kDegToRad)).in_yaw_turn);
}

TEST(SatelliteAttitude, EarthShadow) {
  const Eigen::Vector3d sun = sun_at(0.0, 0.0);
  // Directly behind the Earth: umbra (a GNSS satellite's apparent Earth radius 13.9 deg >> Sun 0.27).
  const ShadowResult behind = earth_shadow_conical(Eigen::Vector3d(-kR, 0, 0), sun);
  EXPECT_EQ(behind.state, ShadowState::Umbra);
  EXPECT_DOUBLE_EQ(behind.sun_fraction, 0.0);
  EXPECT_TRUE(in_cylindrical_shadow(Eigen::Vector3d(-kR, 0, 0), sun));
  // On the Sun side or far off the shadow axis: sunlit.
  EXPECT_EQ(earth_shadow_conical(Eigen::Vector3d(kR, 0, 0), sun).state, ShadowState::Sunlit);
  EXPECT_EQ(earth_shadow_conical(Eigen::Vector3d(0, kR, 0), sun).state, ShadowState::Sunlit);
  EXPECT_FALSE(in_cylindrical_shadow(Eigen::Vector3d(0, kR, 0), sun));
  EXPECT_FALSE(in_cylindrical_shadow(Eigen::Vector3d(kR, 0, 0), sun));
  // Crossing the shadow edge: the sunlit fraction rises monotonically from 0 to 1 through a
  // penumbra of the expected width (~ 2 * 0.267 deg * 20182 km / cos ~ 190 km around the cone edge).
  double prev = -1.0;
  int penumbra = 0;
  for (double y = 6.0e6; y <= 6.8e6; y += 5e3) {
    const double x = -std::sqrt(kR * kR - y * y);
    const ShadowResult s = earth_shadow_conical(Eigen::Vector3d(x, y, 0), sun);
    EXPECT_GE(s.sun_fraction, prev - 1e-12);
    prev = s.sun_fraction;
    if (s.state == ShadowState::Penumbra) {
      ++penumbra;
      EXPECT_GT(s.sun_fraction, 0.0);
      EXPECT_LT(s.sun_fraction, 1.0);
    }
  }
  EXPECT_DOUBLE_EQ(prev, 1.0);
  EXPECT_GT(penumbra * 5.0, 100.0);  // km
  EXPECT_LT(penumbra * 5.0, 300.0);
}
