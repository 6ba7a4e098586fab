// Solid Earth tide (IERS Conventions 2010, 7.1.1 Steps 1 and 2).
#include <gtest/gtest.h>

#include <cmath>

#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/solid_tide.hpp"
#include "gilnav/gnss/sun_moon.hpp"

using namespace gilnav;

TEST(SolidTide, MoonAtZenithHandComputed) {
  // Station on the equator at lon 0, Moon at the zenith at 384400 km, no Sun (mass ratio 0):
  // radial = h2 * f2 + h3 * f3, with h2 = 0.6078 - 0.0006 * (-1/2) = 0.6081 (equator),
  // f2 = 0.0123000371 * R (R / r)^3, f3 = f2 * R / r, R = 6378136.6 m; no horizontal part.
  const double R = 6378136.6;
  const double r = 384400e3;
  const double f2 = 0.0123000371 * R * std::pow(R / r, 3);
  const double f3 = f2 * R / r;
  const Eigen::Vector3d sta(R, 0, 0);
  const Eigen::Vector3d d = solid_tide_in_phase_ecef(sta, Eigen::Vector3d(r, 0, 0), tide::kMassRatioMoon);
  EXPECT_NEAR(d.x(), 0.6081 * f2 + 0.292 * f3, 1e-12);
  EXPECT_NEAR(d.x(), 0.21966, 1e-5);  // 0.21793 (degree 2) + 0.00174 (degree 3)
  EXPECT_NEAR(d.y(), 0.0, 1e-15);
  EXPECT_NEAR(d.z(), 0.0, 1e-15);
  // Moon on the horizon (along +y): radial = -h2/2 f2 (P2(0) = -1/2, P3(0) = 0); horizontal only
  // from degree 3: l3 * (-3/2) * f3 towards the Moon.
  const Eigen::Vector3d h = solid_tide_in_phase_ecef(sta, Eigen::Vector3d(0, r, 0), tide::kMassRatioMoon);
  EXPECT_NEAR(h.x(), -0.5 * 0.6081 * f2, 1e-12);
  EXPECT_NEAR(h.y(), -1.5 * 0.015 * f3, 1e-12);
  // Moon at 45 deg zenith angle: maximum horizontal degree-2 term 3 l2 cos sin = 1.5 l2 f2.
  const Eigen::Vector3d m45 =
      solid_tide_in_phase_ecef(sta, Eigen::Vector3d(r / std::sqrt(2.0), r / std::sqrt(2.0), 0), tide::kMassRatioMoon);
  const double l2 = 0.0847 + 0.0002 * (-0.5);
  const double c = 1.0 / std::sqrt(2.0);
  EXPECT_NEAR(m45.y(), 3.0 * l2 * c * c * f2 + 0.015 * (7.5 * c * c - 1.5) * c * f3, 1e-12);
}

TEST(SolidTide, IersDehantTestCase) {
  // IERS Conventions 2010 software, DEHANTTIDEINEL test case (2009-04-13 0h UTC, station and
  // Sun/Moon ECEF positions given): expected (0.07700420357108125891, 0.06304056321824967613,
  // 0.05516568152597246810) m for Step 1 + Step 2.
  const Eigen::Vector3d sta(4075578.385, 931852.890, 4801570.154);
  const Eigen::Vector3d sun(137859926952.015, 54228127881.4350, 23509422341.6960);
  const Eigen::Vector3d moon(-179996231.920342, -312468450.131567, -169288918.592160);
  const Eigen::Vector3d expected(0.07700420357108125891, 0.06304056321824967613, 0.05516568152597246810);
  const GpsTime t = gpst_from_utc(CalendarTime{2009, 4, 13, 0, 0, 0.0});
  const Eigen::Vector3d d = solid_earth_tide_ecef(sta, sun, moon, t);
  EXPECT_NEAR(d.x(), expected.x(), 1e-8);
  EXPECT_NEAR(d.y(), expected.y(), 1e-8);
  EXPECT_NEAR(d.z(), expected.z(), 1e-8);
  // Without Step 2 the result is ~7 mm off (K1 dominates): the time-dependent part matters.
  const Eigen::Vector3d d1 = solid_tide_step1_ecef(sta, sun, moon);
  EXPECT_GT((d1 - expected).norm(), 0.004);
  EXPECT_LT((d1 - expected).norm(), 0.010);
}

TEST(SolidTide, IersStep2DiurnalTestCase) {
  // IERS 2010 software STEP2DIU test case: T = 0.1059411362080767 TT centuries, FHR = 0 h:
  // (0.4193085327321284701e-2, 0.1456681241014607395e-2, 0.5123366597450316508e-2) m.
  const Eigen::Vector3d sta(4075578.385, 931852.890, 4801570.154);
  const Eigen::Vector3d d = solid_tide_step2_diurnal_ecef(sta, 0.1059411362080767, 0.0);
  EXPECT_NEAR(d.x(), 0.4193085327321284701e-2, 1e-10);
  EXPECT_NEAR(d.y(), 0.1456681241014607395e-2, 1e-10);
  EXPECT_NEAR(d.z(), 0.5123366597450316508e-2, 1e-10);
}

TEST(SolidTide, MagnitudeOverTwoDays) {
  // Station at 45 N, 10 E over two days: |dr| stays below 0.45 m, the radial part swings over more
  // than 0.2 m (order 0.3 m peak-to-peak at mid latitudes), horizontal below 0.15 m.
  const Geodetic g{45.0 * kDegToRad, 10.0 * kDegToRad, 100.0};
  const Eigen::Vector3d sta = ecef_from_geodetic(g);
  const Eigen::Vector3d up = sta.normalized();
  const GpsTime t0 = gpst_from_utc(CalendarTime{2023, 3, 21, 0, 0, 0.0});
  double rmin = 1e9, rmax = -1e9, hmax = 0.0, nmax = 0.0;
  for (int m = 0; m < 2 * 1440; m += 10) {
    const SunMoonEcef sm = sun_moon_ecef(t0 + m * 60.0);
    const Eigen::Vector3d d = solid_earth_tide_ecef(sta, sm.p_sun_ecef, sm.p_moon_ecef, t0 + m * 60.0);
    const double radial = d.dot(up);
    rmin = std::min(rmin, radial);
    rmax = std::max(rmax, radial);
    hmax = std::max(hmax, (d - radial * up).norm());
    nmax = std::max(nmax, d.norm());
  }
  EXPECT_LT(nmax, 0.45);
  EXPECT_GT(rmax - rmin, 0.2);
  EXPECT_LT(rmax - rmin, 0.7);
  EXPECT_LT(hmax, 0.15);
  EXPECT_GT(hmax, 0.01);
}
