#include "gilnav/sim/imu_synth.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/ins/earth_model.hpp"
#include "gilnav/sim/trajectory_generator.hpp"
#include "reference_ins.hpp"

namespace gilnav {
namespace {

// Reference strapdown integration in the ECEF frame (independent of any project mechanization):
// RK4 on the continuous rates, one step over two IMU intervals (start, middle and end samples).
struct State {
  Eigen::Vector3d p, v;
  Eigen::Vector4d q;  // R_e_b as quaternion coefficients (x, y, z, w)
};
Eigen::Matrix3d R_of(const Eigen::Vector4d& q) { return Eigen::Quaterniond(q(3), q(0), q(1), q(2)).normalized().toRotationMatrix(); }
State deriv(const State& s, const Eigen::Vector3d& w_ib_b, const Eigen::Vector3d& f_b) {
  const Eigen::Matrix3d R = R_of(s.q);
  const Eigen::Vector3d w_ie = w_ie_ecef();
  State d;
  d.p = s.v;
  d.v = R * f_b - 2.0 * w_ie.cross(s.v) + gravity_ecef(s.p);
  const Eigen::Vector3d w_eb_b = w_ib_b - R.transpose() * w_ie;
  const Eigen::Quaterniond q(s.q(3), s.q(0), s.q(1), s.q(2));
  d.q = 0.5 * (q * Eigen::Quaterniond(0.0, w_eb_b.x(), w_eb_b.y(), w_eb_b.z())).coeffs();
  return d;
}
State add(const State& s, const State& d, double h) { return {s.p + h * d.p, s.v + h * d.v, s.q + h * d.q}; }

State integrate_rk4(const Truth& t0, const std::vector<ImuMeasurement>& m) {
  const Eigen::Quaterniond q0(t0.R_e_b);
  State s{t0.p_ecef, t0.v_ecef, q0.coeffs()};
  for (size_t k = 0; k + 2 < m.size(); k += 2) {
    const double h = m[k + 2].t - m[k].t;
    const State k1 = deriv(s, m[k].w_ib_b, m[k].f_b);
    const State k2 = deriv(add(s, k1, h / 2), m[k + 1].w_ib_b, m[k + 1].f_b);
    const State k3 = deriv(add(s, k2, h / 2), m[k + 1].w_ib_b, m[k + 1].f_b);
    const State k4 = deriv(add(s, k3, h), m[k + 2].w_ib_b, m[k + 2].f_b);
    s.p += h / 6 * (k1.p + 2 * k2.p + 2 * k3.p + k4.p);
    s.v += h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
    s.q += h / 6 * (k1.q + 2 * k2.q + 2 * k3.q + k4.q);
    s.q.normalize();
  }
  return s;
}

TEST(ImuSynth, NormalGravityKnownValues) {
  EXPECT_NEAR(normal_gravity(0.0, 0.0), 9.7803253359, 1e-9);
  EXPECT_NEAR(normal_gravity(kPi / 2, 0.0), 9.8321849378, 1e-9);
  // Closed formula against the series expansion (Hofmann-Wellenhof & Moritz, GRS80 coefficients).
  for (double lat_deg : {10.0, 45.0, 70.0}) {
    const double s2 = std::pow(std::sin(lat_deg * kDegToRad), 2);
    const double series = 9.7803253359 * (1 + 0.0052790414 * s2 + 0.0000232718 * s2 * s2 + 0.0000001262 * s2 * s2 * s2);
    EXPECT_NEAR(normal_gravity(lat_deg * kDegToRad, 0.0), series, 2e-7) << lat_deg;
  }
  // Free-air gradient about 3.086e-6 s^-2.
  EXPECT_NEAR(normal_gravity(45.0 * kDegToRad, 0.0) - normal_gravity(45.0 * kDegToRad, 1000.0), 3.086e-3, 1e-5);
  // Gravitation is gravity plus the centrifugal part, and near GM/r^2.
  const Eigen::Vector3d p = ecef_from_geodetic({30.0 * kDegToRad, 10.0 * kDegToRad, 100.0});
  const Eigen::Vector3d w = w_ie_ecef();
  EXPECT_LT((gravitation_ecef(p) - gravity_ecef(p) - w.cross(w.cross(p))).norm(), 1e-12);
  EXPECT_NEAR(gravitation_ecef(p).norm(), wgs84::kGM / p.squaredNorm(), 0.02);
}

TEST(ImuSynth, StaticVehicleSensesGravityAndEarthRate) {
  TrajectoryOptions o = demo_trajectory_options();
  o.start_hold_s = 100.0;
  const TrajectoryGenerator g(o);
  for (double t : {1.0, 50.0}) {
    const Truth tr = g.sample(t);
    ASSERT_EQ(tr.speed_m_s, 0.0);
    Eigen::Vector3d w, f;
    ideal_imu_rates(tr, w, f);
    const Geodetic geo = geodetic_from_ecef(tr.p_ecef);
    EXPECT_NEAR(f.norm(), normal_gravity(geo.lat, geo.h), 1e-6);
    EXPECT_NEAR(f.z(), -normal_gravity(geo.lat, geo.h), 1e-6);  // level: specific force up = -z body
    EXPECT_NEAR(w.norm(), wgs84::kOmegaE, 1e-15);
    // The Earth rate seen in the body has the vertical component omega sin(lat), downward -> -z... in NED
    // the rate is (omega cos lat, 0, -omega sin lat).
    const Eigen::Vector3d w_n = tr.R_n_b * w;
    EXPECT_NEAR(w_n.x(), wgs84::kOmegaE * std::cos(geo.lat), 1e-12);
    EXPECT_NEAR(w_n.y(), 0.0, 1e-12);
    EXPECT_NEAR(w_n.z(), -wgs84::kOmegaE * std::sin(geo.lat), 1e-12);
  }
}

TEST(ImuSynth, ZeroErrorIntegrationReproducesTruth) {
  const TrajectoryGenerator g(demo_trajectory_options());
  ImuSynthesizer synth(ImuErrorOptions::preset(ImuGrade::Ideal), 200.0);
  const std::vector<ImuMeasurement> m = synth.generate(g, 0.0, 60.0);
  ASSERT_EQ(m.size(), 12001u);
  // The 60 s include both turns' first, a lane change, the stop and the restart.
  double max_w = 0.0;
  bool stopped = false;
  for (double t = 0.0; t <= 60.0; t += 0.1) {
    const Truth tr = g.sample(t);
    max_w = std::max(max_w, std::abs(tr.w_eb_b.z()));
    if (t > 10.0 && tr.speed_m_s < 1e-9) stopped = true;
  }
  EXPECT_GT(max_w, 0.2);
  EXPECT_TRUE(stopped);
  const State s = integrate_rk4(g.sample(0.0), m);
  const Truth tr = g.sample(60.0);
  const double dp = (s.p - tr.p_ecef).norm(), dv = (s.v - tr.v_ecef).norm();
  const double datt = so3_log(tr.R_e_b.transpose() * R_of(s.q)).norm();
  std::printf("zero-error RK4 integration after 60 s: position %.3e m, velocity %.3e m/s, attitude %.3e rad\n", dp, dv, datt);
  EXPECT_LT(dp, 0.01);
  EXPECT_LT(datt, 1e-4);
  EXPECT_LT(dv, 1e-3);
  // Increments are the integrals of the rates over (t - dt, t] (trapezoid to 2nd order).
  for (size_t k = 1; k < m.size(); k += 97) {
    EXPECT_LT((m[k].dtheta_b - 0.5 * m[k].dt * (m[k].w_ib_b + m[k - 1].w_ib_b)).norm(), 1e-7);
    EXPECT_LT((m[k].dv_b - 0.5 * m[k].dt * (m[k].f_b + m[k - 1].f_b)).norm(), 1e-6);
  }
}

TEST(ImuSynth, ZeroErrorIncrementMechanizationReproducesTruth) {
  const TrajectoryGenerator g(demo_trajectory_options());
  ImuSynthesizer synth(ImuErrorOptions::preset(ImuGrade::Ideal), 200.0);
  const std::vector<ImuMeasurement> m = synth.generate(g, 0.0, 60.0);
  const Truth t0 = g.sample(0.0);
  std::vector<ImuRecord> rec = imu_records(m);
  rec[0].dt = m[0].dt;
  const test::RefInsState s = test::integrate_increments_ecef({t0.p_ecef, t0.v_ecef, t0.R_e_b}, rec);
  const Truth tr = g.sample(60.0);
  const double dp = (s.p_ecef - tr.p_ecef).norm(), dv = (s.v_ecef - tr.v_ecef).norm();
  const double datt = so3_log(tr.R_e_b.transpose() * s.R_e_b).norm();
  std::printf("zero-error increment mechanization after 60 s: position %.3e m, velocity %.3e m/s, attitude %.3e rad\n", dp, dv, datt);
  EXPECT_LT(dp, 0.01);
  EXPECT_LT(datt, 1e-4);
}

struct StaticSeries {
  Eigen::Vector3d mean_g = Eigen::Vector3d::Zero(), mean_a = Eigen::Vector3d::Zero();
  double allan_g = 0.0, allan_a = 0.0;  // std of 1 s averages, pooled over axes
};

StaticSeries run_static(ImuSynthesizer& synth, const ImuMeasurement& ideal, double seconds) {
  const int per_block = static_cast<int>(std::lround(1.0 / synth.dt()));
  const int blocks = static_cast<int>(seconds);
  StaticSeries r;
  double sg2 = 0.0, sa2 = 0.0;
  std::vector<Eigen::Vector3d> bg, ba;
  for (int b = 0; b < blocks; ++b) {
    Eigen::Vector3d sg = Eigen::Vector3d::Zero(), sa = Eigen::Vector3d::Zero();
    for (int i = 0; i < per_block; ++i) {
      const ImuMeasurement m = synth.corrupt(ideal);
      sg += m.w_ib_b - synth.gyro_error_matrix() * ideal.w_ib_b;
      sa += m.f_b - synth.accel_error_matrix() * ideal.f_b;
    }
    bg.push_back(sg / per_block);
    ba.push_back(sa / per_block);
    r.mean_g += bg.back() / blocks;
    r.mean_a += ba.back() / blocks;
  }
  for (int b = 0; b < blocks; ++b) {
    sg2 += (bg[b] - r.mean_g).squaredNorm();
    sa2 += (ba[b] - r.mean_a).squaredNorm();
  }
  r.allan_g = std::sqrt(sg2 / (3.0 * (blocks - 1)));
  r.allan_a = std::sqrt(sa2 / (3.0 * (blocks - 1)));
  return r;
}

TEST(ImuSynth, StaticSeriesMatchesBiasAndWhiteNoise) {
  TrajectoryOptions o = demo_trajectory_options();
  o.start_hold_s = 100.0;
  const TrajectoryGenerator g(o);
  const ImuMeasurement ideal = ideal_imu(g, 10.0, 0.01);
  ImuErrorOptions e;  // MEMS figures of GIL Table 3, constant bias and white noise only
  e.gyro_bias_deg_per_h = 8.0;
  e.accel_bias_mgal = 1500.0;
  e.arw_deg_per_sqrt_h = 0.34;
  e.vrw_m_per_s_per_sqrt_h = 0.18;
  e.random_constants = false;
  e.seed = 11;
  ImuSynthesizer synth(e, 100.0);
  EXPECT_NEAR(synth.gyro_bias().x(), 8.0 * kDegToRad / 3600.0, 1e-18);
  EXPECT_NEAR(synth.accel_bias().z(), 0.015, 1e-15);
  const double T = 3.0 * 3600.0;  // ARW/sqrt(T) = 2.4 % of the gyro bias
  const StaticSeries r = run_static(synth, ideal, T);
  const double arw = 0.34 * kDegToRad / 60.0, vrw = 0.18 / 60.0;  // per sqrt(s)
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.mean_g(i), synth.gyro_bias()(i), 0.1 * std::abs(synth.gyro_bias()(i)));
    EXPECT_NEAR(r.mean_g(i), synth.gyro_bias()(i), 4.0 * arw / std::sqrt(T));
    EXPECT_NEAR(r.mean_a(i), synth.accel_bias()(i), 0.1 * std::abs(synth.accel_bias()(i)));
    EXPECT_NEAR(r.mean_a(i), synth.accel_bias()(i), 4.0 * vrw / std::sqrt(T));
  }
  std::printf("1 s averages: gyro std %.4e rad/s (ARW %.4e), accel std %.4e m/s^2 (VRW %.4e)\n", r.allan_g, arw, r.allan_a, vrw);
  EXPECT_NEAR(r.allan_g / arw, 1.0, 0.1);
  EXPECT_NEAR(r.allan_a / vrw, 1.0, 0.1);
}

TEST(ImuSynth, GaussMarkovBiasInstability) {
  ImuErrorOptions e;
  e.gyro_bias_instability_deg_per_h = 3.0;
  e.accel_bias_instability_mgal = 500.0;
  e.bias_correlation_time_s = 1.0;
  ImuSynthesizer synth(e, 100.0);
  ImuMeasurement ideal;
  ideal.dt = 0.01;
  const int n = 100 * 3000, lag = 100;
  std::vector<double> x(n);
  double s2 = 0.0, sa2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const ImuMeasurement m = synth.corrupt(ideal);
    x[k] = m.w_ib_b.x();
    if (k % 1000 == 0) {
      EXPECT_EQ(m.w_ib_b, synth.gyro_gm_bias());
    }
    s2 += m.w_ib_b.squaredNorm();
    sa2 += m.f_b.squaredNorm();
  }
  const double sg = std::sqrt(s2 / (3.0 * n)), sa = std::sqrt(sa2 / (3.0 * n));
  EXPECT_NEAR(sg / (3.0 * kDegToRad / 3600.0), 1.0, 0.1);
  EXPECT_NEAR(sa / (500.0e-5), 1.0, 0.1);
  double c0 = 0.0, c1 = 0.0;
  for (int k = 0; k + lag < n; ++k) c0 += x[k] * x[k], c1 += x[k] * x[k + lag];
  EXPECT_NEAR(c1 / c0, std::exp(-1.0), 0.06);
}

TEST(ImuSynth, ScaleFactorAndMisalignment) {
  ImuErrorOptions e;
  e.gyro_scale_factor_ppm = 1000.0;
  e.accel_scale_factor_ppm = 500.0;
  e.gyro_misalignment_mrad = 1.0;
  e.accel_misalignment_mrad = 2.0;
  e.gyro_bias_deg_per_h = 36.0;
  e.random_constants = false;
  ImuSynthesizer synth(e, 200.0);
  Eigen::Matrix3d Mg = Eigen::Matrix3d::Constant(1e-3);
  Mg.diagonal().setZero();
  const Eigen::Matrix3d Kg = 1.001 * (Eigen::Matrix3d::Identity() + Mg);
  EXPECT_LT((synth.gyro_error_matrix() - Kg).norm(), 1e-15);
  ImuMeasurement ideal;
  ideal.dt = 0.005;
  ideal.w_ib_b = Eigen::Vector3d(0.1, -0.2, 0.3);
  ideal.f_b = Eigen::Vector3d(1.0, 0.5, -9.8);
  ideal.dtheta_b = ideal.w_ib_b * ideal.dt;
  ideal.dv_b = ideal.f_b * ideal.dt;
  const ImuMeasurement m = synth.corrupt(ideal);
  const Eigen::Vector3d bg = Eigen::Vector3d::Constant(36.0 * kDegToRad / 3600.0);
  EXPECT_LT((m.w_ib_b - (Kg * ideal.w_ib_b + bg)).norm(), 1e-15);
  EXPECT_LT((m.dtheta_b - (Kg * ideal.dtheta_b + bg * ideal.dt)).norm(), 1e-17);
  EXPECT_NEAR(m.f_b.z(), 1.0005 * (-9.8 + 2e-3 * 1.5), 1e-12);
  // Random constants are reproducible from the seed and differ between seeds.
  ImuErrorOptions r = ImuErrorOptions::preset(ImuGrade::Mems);
  ImuSynthesizer a(r, 200.0), b(r, 200.0);
  r.seed = 2;
  ImuSynthesizer c(r, 200.0);
  EXPECT_EQ(a.gyro_bias(), b.gyro_bias());
  EXPECT_EQ(a.corrupt(ideal).f_b, b.corrupt(ideal).f_b);
  EXPECT_NE(a.gyro_bias(), c.gyro_bias());
}

TEST(ImuSynth, PresetsAndConfig) {
  const ImuErrorOptions t = ImuErrorOptions::preset(ImuGrade::Tactical);
  EXPECT_EQ(t.gyro_bias_deg_per_h, 0.3);
  EXPECT_EQ(t.accel_bias_mgal, 100.0);
  EXPECT_EQ(t.arw_deg_per_sqrt_h, 0.01);
  const ImuErrorOptions m = ImuErrorOptions::preset(ImuGrade::Mems);
  EXPECT_EQ(m.gyro_bias_deg_per_h, 8.0);
  EXPECT_EQ(m.accel_bias_mgal, 1500.0);
  EXPECT_EQ(m.arw_deg_per_sqrt_h, 0.34);
  EXPECT_EQ(m.vrw_m_per_s_per_sqrt_h, 0.18);
  EXPECT_THROW(parse_imu_grade("navigation"), Error);
  Config cfg = Config::from_string("imu:\n  grade: mems\n  seed: 7\n  arw_deg_per_sqrt_h: 0.5\n");
  ImuErrorOptions o;
  o.load(cfg);
  EXPECT_EQ(o.gyro_bias_deg_per_h, 8.0);
  EXPECT_EQ(o.arw_deg_per_sqrt_h, 0.5);
  EXPECT_EQ(o.seed, 7);
  EXPECT_NO_THROW(cfg.require_all_used());
  Config bad = Config::from_string("imu:\n  bias_correlation_time_s: 0\n");
  EXPECT_THROW(o.load(bad), ConfigError);
}

}  // namespace
}  // namespace gilnav
