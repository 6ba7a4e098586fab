// Relativistic clock term, Shapiro delay, Sagnac correction and range geometry.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/geometry.hpp"
#include "gilnav/gnss/relativity.hpp"
#include "gilnav/gnss/signals.hpp"

using namespace gilnav;

TEST(Relativity, PeriodicClockEccentricOrbit) {
  // a = 26560 km, e = 0.02, E = 60 deg. Perifocal state of a Kepler orbit:
  //   r = a (cos E - e, sqrt(1-e^2) sin E), v = sqrt(GM/a) / (1 - e cos E) (-sin E, sqrt(1-e^2) cos E),
  //   r . v = sqrt(GM a) e sin E.  Hand: -2 sqrt(GM a) e sin E / c^2 = -3.96581e-8 s (-11.89 m).
  const double gm = wgs84::kGM;
  const double a = 26560e3;
  const double e = 0.02;
  const double E = 60.0 * kDegToRad;
  const double b = a * std::sqrt(1.0 - e * e);
  const double k = std::sqrt(gm / a) / (1.0 - e * std::cos(E));
  // Put the orbit in an inclined plane (55 deg about x); r . v is invariant.
  const double inc = 55.0 * kDegToRad;
  const Eigen::Vector3d r_pf(a * (std::cos(E) - e), b * std::sin(E), 0.0);
  const Eigen::Vector3d v_pf(-k * std::sin(E), k * std::sqrt(1.0 - e * e) * std::cos(E), 0.0);
  Eigen::Matrix3d Rx;
  Rx << 1, 0, 0, 0, std::cos(inc), -std::sin(inc), 0, std::sin(inc), std::cos(inc);
  const double dt = relativistic_clock_correction_s(Rx * r_pf, Rx * v_pf);
  EXPECT_NEAR(dt, -3.965812e-8, 1e-13);
  EXPECT_NEAR(relativistic_clock_correction_kepler_s(e, std::sqrt(a), E, gm), dt, 1e-15);
  // ECEF velocity differs by omega x r, which does not change r . v.
  const Eigen::Vector3d w(0, 0, wgs84::kOmegaE);
  EXPECT_NEAR(relativistic_clock_correction_s(Rx * r_pf, Rx * v_pf - w.cross(Rx * r_pf)), dt, 1e-18);
  // Circular orbit: zero.
  EXPECT_NEAR(relativistic_clock_correction_s(Eigen::Vector3d(a, 0, 0), Eigen::Vector3d(0, 3874.0, 0)), 0.0, 1e-20);
}

TEST(Relativity, ShapiroDelayZenithGps) {
  // Satellite at 26560 km straight above a receiver at 6378.137 km: rho = rs - rr,
  // 2 GM / c^2 ln((rs + rr + rho) / (rs + rr - rho)) = 8.870e-3 m * ln(4.1644) = 0.012653 m.
  const Eigen::Vector3d rcv(wgs84::kA, 0, 0);
  const Eigen::Vector3d sat(26560e3, 0, 0);
  EXPECT_NEAR(shapiro_delay_m(sat, rcv), 0.0126534, 1e-6);
  EXPECT_GT(shapiro_delay_m(Eigen::Vector3d(0, 26560e3, 0), Eigen::Vector3d(wgs84::kA * std::cos(0.5), wgs84::kA * std::sin(0.5), 0)),
            0.0126534);  // longer, lower path -> larger
}

TEST(Relativity, SagnacSignAndMagnitudeHandGeometry) {
  // Receiver on the equator at lon 0: (a, 0, 0); satellite at 30 deg east in the equatorial plane:
  // (26560 cos 30, 26560 sin 30, 0) km. Visible (up component 16623 km > 0). During the flight the
  // receiver moves east, towards the satellite, so the range shortens:
  //   omega/c (x_s y_r - y_s x_r) = -2.43238e-13 * 13280e3 * 6378137 = -20.6027 m.
  const Eigen::Vector3d rcv(wgs84::kA, 0, 0);
  const Eigen::Vector3d sat(26560e3 * std::cos(kPi / 6.0), 26560e3 * std::sin(kPi / 6.0), 0);
  EXPECT_NEAR(sagnac_correction_m(sat, rcv), -20.6027, 1e-4);
  // Exact rotation of the frame over the flight time agrees to < 1 mm.
  const double r0 = (sat - rcv).norm();
  const double tau = r0 / kSpeedOfLightMps;
  const double rho_exact = (rotate_to_reception_frame(sat, tau) - rcv).norm();
  Eigen::Vector3d los;
  const double rho = geometric_range_m(sat, rcv, &los);
  EXPECT_NEAR(rho, rho_exact, 1e-3);
  EXPECT_NEAR(rho - r0, -20.6027, 1e-4);
  EXPECT_NEAR(los.norm(), 1.0, 1e-15);
  // Satellite to the west: positive. Bounded by omega/c * |r_s| |r_r| (~41 m) for any geometry.
  const Eigen::Vector3d sat_w(sat.x(), -sat.y(), 0);
  EXPECT_NEAR(sagnac_correction_m(sat_w, rcv), 20.6027, 1e-4);
  EXPECT_LT(wgs84::kOmegaE / kSpeedOfLightMps * 26560e3 * wgs84::kA, 41.3);
}

TEST(Relativity, AzimuthElevation) {
  // Receiver on the equator at lon 0; satellite straight up -> el 90 deg.
  const Eigen::Vector3d rcv(wgs84::kA, 0, 0);
  EXPECT_NEAR(azimuth_elevation(rcv, Eigen::Vector3d(26560e3, 0, 0)).el_rad, kPi / 2.0, 1e-12);
  // Due north at 45 deg elevation: offset along +z and +x equally (local north = +z, up = +x here).
  const AzEl n = azimuth_elevation(rcv, rcv + Eigen::Vector3d(1e7, 0, 1e7));
  EXPECT_NEAR(n.el_rad, kPi / 4.0, 1e-12);
  EXPECT_NEAR(n.az_rad, 0.0, 1e-12);
  // Due east on the horizon (+y), due west (-y) -> 90 and 270 deg.
  const AzEl e = azimuth_elevation(rcv, rcv + Eigen::Vector3d(0, 1e7, 0));
  EXPECT_NEAR(e.az_rad, kPi / 2.0, 1e-12);
  EXPECT_NEAR(e.el_rad, 0.0, 1e-12);
  EXPECT_NEAR(azimuth_elevation(rcv, rcv + Eigen::Vector3d(1.0, -1e7, 0)).az_rad, 1.5 * kPi, 1e-6);
  // A satellite below the horizon has negative elevation.
  EXPECT_LT(azimuth_elevation(rcv, Eigen::Vector3d(-26560e3, 0, 0)).el_rad, 0.0);
}
