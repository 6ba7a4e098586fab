// GLIO's DD pseudorange and Doppler factors (src/fgo/dd_factors.hpp) on a noise-free handmade geometry:
// zero at the true pose (lever arm and its rate included), analytic Jacobians against Ceres' numeric
// differentiation through the pose manifold.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <string>

#include "../src/fgo/dd_factors.hpp"
#include "../src/fgo/pose_manifold.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/gnss/doppler_velocity.hpp"
#include "gilnav/gnss/geometry.hpp"
#include "gilnav/gnss/signals.hpp"
#include "gradient_check.hpp"

namespace gilnav::fgo {
namespace {

class FixedSource final : public SatelliteSource {
 public:
  std::map<int, SatelliteState> st;
  std::optional<SatelliteState> state(const SatId& sat, const GpsTime&) const override {
    const auto it = st.find(sat.index());
    if (it == st.end()) return std::nullopt;
    return it->second;
  }
};

// Eight GPS satellites around a receiver, a base 360 m away, exact codes and Dopplers (clocks, no noise).
struct Geometry {
  Eigen::Vector3d p_imu = ecef_from_geodetic(Geodetic{30.53 * kDegToRad, 114.36 * kDegToRad, 25.0});
  Eigen::Matrix3d R_e_b;
  Eigen::Vector3d l_b{0.3, -0.2, -1.2};
  Eigen::Vector3d v_imu{8.0, -5.0, 1.0};
  Eigen::Vector3d omega_eb_b{0.05, -0.03, 0.2};
  double drift_m_s = 0.35;
  Eigen::Vector3d p_base;
  FixedSource src;
  ObsEpoch rover, base;

  Geometry() {
    const Geodetic g = geodetic_from_ecef(p_imu);
    const Eigen::Matrix3d R_e_n = R_ned_ecef(g.lat, g.lon).transpose();
    R_e_b = R_e_n * so3_exp(Eigen::Vector3d(0.02, -0.03, 1.2));
    p_base = p_imu + R_enu_ecef(g.lat, g.lon).transpose() * Eigen::Vector3d(300, 200, 30);
    const Eigen::Vector3d p_ant = p_imu + R_e_b * l_b;
    const Eigen::Vector3d v_ant = v_imu + R_e_b * omega_eb_b.cross(l_b);
    const double ae[][2] = {{0, 75}, {45, 30}, {100, 50}, {160, 20}, {210, 60}, {260, 35}, {310, 25}, {350, 45}};
    rover.time = base.time = GpsTime::from_week_tow(2200, 349200.0);
    std::mt19937 rng(4);
    std::normal_distribution<double> n(0.0, 2000.0);
    const double f1 = *carrier_frequency_hz(GnssSystem::GPS, 1);
    for (int i = 0; i < 8; ++i) {
      const double az = ae[i][0] * kDegToRad, el = ae[i][1] * kDegToRad;
      const Eigen::Vector3d u(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
      SatelliteState s;
      s.p_ecef = p_ant + R_enu_ecef(g.lat, g.lon).transpose() * u * 2.1e7;
      s.v_ecef = Eigen::Vector3d(n(rng), n(rng), n(rng));
      s.ddt_s_s = 1e-11 * (i - 3);
      const SatId id{GnssSystem::GPS, i + 1};
      src.st[id.index()] = s;
      const double clock_r = 60.0, clock_b = -90.0;
      add(&rover, id, geometric_range_m(s.p_ecef, p_ant) + clock_r,
          -(predict_range_rate(s, p_ant, v_ant).rdot_m_s + drift_m_s) / wavelength_m(f1));
      add(&base, id, geometric_range_m(s.p_ecef, p_base) + clock_b, 0.0);
    }
  }
  static void add(ObsEpoch* ep, const SatId& id, double code_m, double doppler_hz) {
    SatObs so;
    so.sat = id;
    so.first = static_cast<uint32_t>(ep->signals.size());
    ep->signals.push_back({ObsCode("C1C"), 0, 0, code_m});
    ep->signals.push_back({ObsCode("D1C"), 0, 0, doppler_hz});
    so.count = 2;
    ep->sats.push_back(so);
  }
};

TEST(DdFactors, DdPseudorangeVanishesAtTruthAndJacobianMatchesNumeric) {
  const Geometry geo;
  const DdEpoch dd = build_double_differences(geo.rover, geo.base, geo.src, SignalPriorities{}, {GnssSystem::GPS}, geo.p_base,
                                              geo.p_imu + Eigen::Vector3d(5, 5, 5), DdOptions{});
  ASSERT_EQ(dd.groups.size(), 1u);
  ASSERT_EQ(dd.groups[0].rows(), 7);  // 8 satellites, one reference (G01, 75 deg)
  EXPECT_EQ(dd.groups[0].ref.sat.prn, 1);
  const DdPseudorangeFactor f(dd.groups[0], geo.l_b);
  EXPECT_EQ(f.num_residuals(), 7);
  double pose[7];
  set_pose(geo.R_e_b, geo.p_imu, pose);
  Eigen::VectorXd r(7);
  const double* params[1] = {pose};
  ASSERT_TRUE(f.Evaluate(params, r.data(), nullptr));
  EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-5);  // exact codes: ~1e-7 m of float rounding
  // The lever arm is in it: the IMU point as the antenna is off by the lever's projection.
  DdPseudorangeFactor no_lever(dd.groups[0], Eigen::Vector3d::Zero());
  ASSERT_TRUE(no_lever.Evaluate(params, r.data(), nullptr));
  EXPECT_GT(r.cwiseAbs().maxCoeff(), 0.5);
  // Off the truth (rotated, 3 m away): analytic against numeric.
  set_pose(so3_exp(Eigen::Vector3d(0.1, 0.05, -0.2)) * geo.R_e_b, geo.p_imu + Eigen::Vector3d(2, -1, 2), pose);
  PoseManifold m;
  std::string err;
  EXPECT_TRUE(test::gradient_check(f, {&m}, {pose}, 1e-6, &err)) << err;
}

TEST(DdFactors, DopplerVanishesAtTruthWithTheLeverRateAndJacobiansMatchNumeric) {
  const Geometry geo;
  DdOptions opt;
  opt.doppler_sigma_b_m_s = 0.03;
  const std::vector<RangeRateRow> rows = doppler_rows(geo.rover, geo.src, SignalPriorities{}, {GnssSystem::GPS}, geo.p_imu, opt);
  ASSERT_EQ(rows.size(), 8u);
  double pose[7], sb[9] = {geo.v_imu.x(), geo.v_imu.y(), geo.v_imu.z(), 0.01, -0.02, 0.03, 1e-4, 2e-4, -1e-4};
  double drift = geo.drift_m_s;
  set_pose(geo.R_e_b, geo.p_imu, pose);
  const double* params[3] = {pose, sb, &drift};
  double worst_with = 0.0, worst_without = 0.0;
  for (const RangeRateRow& row : rows) {
    const DopplerFactor f(row, geo.l_b, geo.omega_eb_b), f0(row, geo.l_b);
    double r = 0.0, r0 = 0.0;
    ASSERT_TRUE(f.Evaluate(params, &r, nullptr));
    ASSERT_TRUE(f0.Evaluate(params, &r0, nullptr));
    worst_with = std::max(worst_with, std::abs(r * f.sigma()));
    worst_without = std::max(worst_without, std::abs(r0 * f0.sigma()));
    EXPECT_NEAR(f.raw_residual(params), r * f.sigma(), 1e-12);
  }
  // |R (omega x l_b)| = 0.25 m/s here: left out (omega = 0), it shows; given, the residual is rounding.
  EXPECT_LT(worst_with, 1e-6);
  EXPECT_GT(worst_without, 0.05);
  // Off the truth: analytic against numeric for every block.
  set_pose(so3_exp(Eigen::Vector3d(0.1, 0.05, -0.2)) * geo.R_e_b, geo.p_imu + Eigen::Vector3d(20, -10, 20), pose);
  sb[0] += 0.5;
  sb[2] -= 0.3;
  drift = 0.1;
  // Ridders' first step of 1e-2 x |x| (0.005 rad on the quaternion, 60 km on the position) ends ~5e-5
  // off here (checked by hand: central differences through PoseManifold::Plus agree to 1e-7); from 1e-4 x |x|.
  PoseManifold m;
  for (const RangeRateRow& row : rows) {
    const DopplerFactor f(row, geo.l_b, geo.omega_eb_b);
    std::string err;
    EXPECT_TRUE(test::gradient_check(f, {&m, nullptr, nullptr}, {pose, sb, &drift}, 1e-6, &err, 1e-4)) << row.sat.str() << "\n" << err;
  }
}

TEST(DdFactors, BadInputIsAnError) {
  EXPECT_THROW(DdPseudorangeFactor(DdGroup{}, Eigen::Vector3d::Zero()), Error);
  RangeRateRow row;
  row.sigma_m_s = 0.0;
  EXPECT_THROW(DopplerFactor(row, Eigen::Vector3d::Zero()), Error);
}

}  // namespace
}  // namespace gilnav::fgo
