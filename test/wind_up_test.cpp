// Carrier phase wind-up (Wu et al. 1993).
#include <gtest/gtest.h>

#include <cmath>

#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/gnss/wind_up.hpp"

using namespace gilnav;

namespace {
// Receiver on the equator at lon 0 (up = +x, east = +y, north = +z); satellite at its zenith with its
// body frame: ez = -x (to the Earth), ex = north (+z), ey = ez x ex = +y.
const Eigen::Vector3d kRcv(wgs84::kA, 0, 0);
const Eigen::Vector3d kSat(26560e3, 0, 0);
SatelliteAxes zenith_sat_axes() {
  SatelliteAxes s;
  s.ez = -Eigen::Vector3d::UnitX();
  s.ex = Eigen::Vector3d::UnitZ();
  s.ey = s.ez.cross(s.ex);
  return s;
}
AntennaAxes rotate_about_up(const AntennaAxes& a, const Eigen::Vector3d& up, double angle) {
  const Eigen::Matrix3d R = so3_exp(up * angle);
  return {R * a.ex, R * a.ey};
}
}  // namespace

TEST(WindUp, ZeroForAlignedDipoles) {
  const AntennaAxes rcv = receiver_axes_north_west(0.0, 0.0);
  EXPECT_NEAR((rcv.ex - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);   // north
  EXPECT_NEAR((rcv.ey + Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-15);   // west
  EXPECT_NEAR(wind_up_fraction_cycles(kSat, kRcv, zenith_sat_axes(), rcv), 0.0, 1e-15);
  // Satellite x flipped (e.g. 180 deg yaw, GPS IIR frame): half a cycle.
  SatelliteAxes flipped = zenith_sat_axes();
  flipped.ex = -flipped.ex;
  flipped.ey = -flipped.ey;
  EXPECT_NEAR(std::fabs(wind_up_fraction_cycles(kSat, kRcv, flipped, rcv)), 0.5, 1e-12);
}

TEST(WindUp, ReceiverQuarterTurnSign) {
  // +90 deg about the boresight (counter-clockwise seen from above): D_rcv turns by +90 deg about up,
  // k = -up, so sign(k . (D_sat x D_rcv)) < 0: wind-up = -0.25 cycle (documented convention).
  const Eigen::Vector3d up = kRcv.normalized();
  const AntennaAxes rcv = rotate_about_up(receiver_axes_north_west(0.0, 0.0), up, kPi / 2.0);
  EXPECT_NEAR(wind_up_fraction_cycles(kSat, kRcv, zenith_sat_axes(), rcv), -0.25, 1e-12);
}

TEST(WindUp, FullReceiverRotationIsOneCycle) {
  const Eigen::Vector3d up = kRcv.normalized();
  const AntennaAxes rcv0 = receiver_axes_north_west(0.0, 0.0);
  double w = phase_wind_up_cycles(kSat, kRcv, zenith_sat_axes(), rcv0, 0.0);
  const double w0 = w;
  const int steps = 36;
  for (int i = 1; i <= steps; ++i) {
    const AntennaAxes rcv = rotate_about_up(rcv0, up, 2.0 * kPi * i / steps);
    const double next = phase_wind_up_cycles(kSat, kRcv, zenith_sat_axes(), rcv, w);
    EXPECT_NEAR(next - w, -1.0 / steps, 1e-12);  // continuous, no wrap jump
    w = next;
  }
  EXPECT_NEAR(w - w0, -1.0, 1e-12);
  // Opposite direction, two turns: +2 cycles.
  w = w0;
  for (int i = 1; i <= 2 * steps; ++i) {
    w = phase_wind_up_cycles(kSat, kRcv, zenith_sat_axes(), rotate_about_up(rcv0, up, -2.0 * kPi * i / steps), w);
  }
  EXPECT_NEAR(w - w0, 2.0, 1e-12);
}

TEST(WindUp, UnwrapHelper) {
  EXPECT_DOUBLE_EQ(unwrap_wind_up_cycles(-0.45, 0.48), 0.55);
  EXPECT_DOUBLE_EQ(unwrap_wind_up_cycles(0.45, -0.48), -0.55);
  EXPECT_DOUBLE_EQ(unwrap_wind_up_cycles(0.1, 7.05), 7.1);
  EXPECT_DOUBLE_EQ(unwrap_wind_up_cycles(0.1, 0.0), 0.1);
}

TEST(WindUp, ContinuousAlongAPassWithNominalAttitude) {
  // Static north-oriented receiver at 40 N; satellite on a circular 55 deg inclined orbit; nominal
  // yaw attitude from a fixed Sun direction. Wind-up changes smoothly (< 0.05 cycle per 30 s).
  const Geodetic g{40.0 * kDegToRad, 10.0 * kDegToRad, 0.0};
  const Eigen::Vector3d rcv = ecef_from_geodetic(g);
  const AntennaAxes ant = receiver_axes_north_west(g.lat, g.lon);
  const Eigen::Vector3d sun = 1.5e11 * Eigen::Vector3d(0.3, 0.9, 0.3).normalized();
  const double r = 26560e3;
  const double n = std::sqrt(wgs84::kGM / (r * r * r));
  const double inc = 55.0 * kDegToRad;
  double w = 0.0;
  bool first = true;
  int visible = 0;
  for (double t = 0.0; t < 43200.0; t += 30.0) {
    const double u = n * t;
    const Eigen::Vector3d p(r * std::cos(u), r * std::sin(u) * std::cos(inc), r * std::sin(u) * std::sin(inc));
    const Eigen::Vector3d v = n * r * Eigen::Vector3d(-std::sin(u), std::cos(u) * std::cos(inc), std::cos(u) * std::sin(inc));
    if ((p - rcv).dot(rcv.normalized()) <= 0.0) {
      first = true;
      continue;
    }
    ++visible;
    const double next = phase_wind_up_cycles(p, rcv, nominal_yaw_attitude(p, v, sun), ant, w);
    if (!first) {
      EXPECT_LT(std::fabs(next - w), 0.05) << t;
    }
    w = next;
    first = false;
  }
  EXPECT_GT(visible, 100);
}
