#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <nlohmann/json.hpp>
#include <random>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/eval/evaluation.hpp"

using namespace gilnav;

namespace {

const Geodetic kOrigin{48.0 * kDegToRad, 11.0 * kDegToRad, 500.0};

// Truth: 1 Hz straight drive east; every point and its ENU frame known.
Trajectory truth_drive(int n) {
  Trajectory t;
  t.source = "truth";
  const Eigen::Vector3d o = ecef_from_geodetic(kOrigin);
  const Eigen::Matrix3d R_ecef_enu = R_enu_ecef(kOrigin.lat, kOrigin.lon).transpose();
  for (int i = 0; i < n; ++i) {
    TrajectoryEpoch e;
    e.t = GpsTime::from_week_tow(2111, 1000.0 + i);
    e.p_ecef = o + R_ecef_enu * Eigen::Vector3d(10.0 * i, 0.0, 0.0);
    e.v_ecef = R_ecef_enu * Eigen::Vector3d(10.0, 0.0, 0.0);
    e.attitude = Euler{0.0, 0.0, 90.0 * kDegToRad};
    e.status = SolutionStatus::Fix;
    t.epochs.push_back(e);
  }
  return t;
}

// Estimate = truth shifted by a constant ENU offset in each epoch's local frame.
Trajectory offset(const Trajectory& truth, const Eigen::Vector3d& d_enu, double dt = 0.0) {
  Trajectory est = truth;
  est.source = "est";
  for (auto& e : est.epochs) {
    const Geodetic g = geodetic_from_ecef(e.p_ecef);
    e.p_ecef += R_enu_ecef(g.lat, g.lon).transpose() * d_enu;
    e.t += dt;
    e.status = SolutionStatus::Ppp;
  }
  return est;
}

}  // namespace

TEST(Eval, ConstantOffsetIsReproducedToTheMillimetre) {
  Truth truth;
  truth.trajectory = truth_drive(600);
  const Eigen::Vector3d d(0.10, -0.25, 0.40);
  const EvalResult r = evaluate(truth, offset(*truth.trajectory, d), EvalOptions{});
  EXPECT_EQ(r.epochs, 600);
  EXPECT_DOUBLE_EQ(r.availability, 1.0);
  EXPECT_NEAR(r.rmse_enu.x(), 0.10, 1e-3);
  EXPECT_NEAR(r.rmse_enu.y(), 0.25, 1e-3);
  EXPECT_NEAR(r.rmse_enu.z(), 0.40, 1e-3);
  EXPECT_NEAR(r.mean_enu.y(), -0.25, 1e-3);
  EXPECT_NEAR(r.std_enu.norm(), 0.0, 1e-3);
  EXPECT_NEAR(r.h.mean, std::hypot(0.10, 0.25), 1e-3);
  EXPECT_NEAR(r.d3.max, d.norm(), 1e-3);
  EXPECT_NEAR(r.vel_rms_3d, 0.0, 1e-9);
  EXPECT_NEAR(r.att_rmse_deg.norm(), 0.0, 1e-9);
  // Converged from the start (the error is below 0.5 m at every epoch), never below 0.1 m.
  EvalOptions o;
  o.convergence_thresholds_m = {0.5, 0.1};
  const EvalResult c = evaluate(truth, offset(*truth.trajectory, d), o);
  ASSERT_TRUE(c.convergence[0].time_s.has_value());
  EXPECT_DOUBLE_EQ(*c.convergence[0].time_s, 0.0);
  EXPECT_FALSE(c.convergence[1].time_s.has_value());
}

TEST(Eval, DriftInPercentOfTheDistanceTravelled) {
  // 1000 m east in 100 s; the estimate drifts north linearly to 5 m at the end (0.5 % of the path) and
  // peaks at 8 m half way.
  Truth truth;
  truth.trajectory = truth_drive(101);
  Trajectory est = offset(*truth.trajectory, Eigen::Vector3d::Zero());
  for (size_t i = 0; i < est.epochs.size(); ++i) {
    TrajectoryEpoch& e = est.epochs[i];
    const Geodetic g = geodetic_from_ecef(e.p_ecef);
    const double north = i == 50 ? 8.0 : 0.05 * static_cast<double>(i);
    e.p_ecef += R_enu_ecef(g.lat, g.lon).transpose() * Eigen::Vector3d(0.0, north, 0.0);
  }
  const EvalResult r = evaluate(truth, est, EvalOptions{});
  EXPECT_NEAR(r.path_length_m, 1000.0, 1e-6);
  EXPECT_NEAR(r.end_error_h_m, 5.0, 1e-6);
  EXPECT_NEAR(r.drift_end_percent(), 0.5, 1e-6);
  EXPECT_NEAR(r.drift_max_percent(), 0.8, 1e-6);
  // Scored from 50 s on: 500 m.
  EvalOptions o;
  o.skip_s = 50.0;
  EXPECT_NEAR(evaluate(truth, est, o).path_length_m, 500.0, 1e-6);
  // A static truth has no path: no drift.
  Truth fixed;
  fixed.static_p_ecef = truth.trajectory->epochs.front().p_ecef;
  EXPECT_EQ(evaluate(fixed, est, EvalOptions{}).path_length_m, 0.0);
}

TEST(Eval, AlternatingErrorsGiveKnownStatistics) {
  Truth truth;
  truth.trajectory = truth_drive(100);
  Trajectory est = offset(*truth.trajectory, Eigen::Vector3d::Zero());
  // East error +0.3 / -0.1 alternating: mean 0.1, RMS sqrt(0.05), std 0.2.
  for (size_t i = 0; i < est.epochs.size(); ++i) {
    const Geodetic g = geodetic_from_ecef(est.epochs[i].p_ecef);
    est.epochs[i].p_ecef += R_enu_ecef(g.lat, g.lon).transpose() * Eigen::Vector3d(i % 2 ? -0.1 : 0.3, 0, 0);
  }
  const EvalResult r = evaluate(truth, est, EvalOptions{});
  EXPECT_NEAR(r.mean_enu.x(), 0.1, 1e-6);
  EXPECT_NEAR(r.rmse_enu.x(), std::sqrt(0.05), 1e-6);
  EXPECT_NEAR(r.std_enu.x(), 0.2, 1e-6);
  EXPECT_NEAR(r.max_enu.x(), 0.3, 1e-6);
  EXPECT_NEAR(r.h.p95, 0.3, 1e-6);
}

TEST(Eval, AssociationToleranceAndAvailability) {
  Truth truth;
  truth.trajectory = truth_drive(100);
  // 2 ms late: matched with the default 5 ms tolerance; 20 ms late: not matched.
  EXPECT_EQ(evaluate(truth, offset(*truth.trajectory, Eigen::Vector3d::Zero(), 0.002), EvalOptions{}).epochs, 100);
  EXPECT_THROW(evaluate(truth, offset(*truth.trajectory, Eigen::Vector3d::Zero(), 0.02), EvalOptions{}), Error);
  EvalOptions wide;
  wide.time_tolerance_s = 0.05;
  EXPECT_EQ(evaluate(truth, offset(*truth.trajectory, Eigen::Vector3d::Zero(), 0.02), wide).epochs, 100);
  // Remove 25 estimate epochs and mark 5 as "no solution": availability 70 %; no interpolation.
  Trajectory est = offset(*truth.trajectory, Eigen::Vector3d::Zero());
  est.epochs.erase(est.epochs.begin() + 10, est.epochs.begin() + 35);
  for (int i = 50; i < 55; ++i) est.epochs[static_cast<size_t>(i)].status = SolutionStatus::None;
  const EvalResult r = evaluate(truth, est, EvalOptions{});
  EXPECT_EQ(r.truth_epochs, 100);
  EXPECT_EQ(r.epochs, 70);
  EXPECT_NEAR(r.availability, 0.70, 1e-12);
}

// A dense truth (a simulator's 200 Hz IMU-point truth) against a 1 Hz estimate: availability counts the
// truth epochs on the estimate's grid, not all 200 per second.
TEST(Eval, DenseTruthAvailabilityOnTheEstimateGrid) {
  Truth truth;
  Trajectory dense;
  const Eigen::Vector3d o = ecef_from_geodetic(kOrigin);
  for (int i = 0; i <= 2000; ++i) {  // 10 s at 200 Hz
    TrajectoryEpoch e;
    e.t = GpsTime::from_week_tow(2111, 1000.0 + i * 0.005);
    e.p_ecef = o;
    e.status = SolutionStatus::Fix;
    dense.epochs.push_back(e);
  }
  truth.trajectory = dense;
  Trajectory est;
  est.source = "est";
  for (int i = 0; i <= 10; ++i) {
    if (i == 4) continue;  // one second without a solution
    TrajectoryEpoch e = dense.epochs[static_cast<size_t>(200 * i)];
    est.epochs.push_back(e);
  }
  const EvalResult r = evaluate(truth, est, EvalOptions{});
  EXPECT_EQ(r.truth_epochs, 2001);
  EXPECT_EQ(r.expected_epochs, 11);
  EXPECT_EQ(r.epochs, 10);
  EXPECT_NEAR(r.estimate_interval_s, 1.0, 1e-9);
  EXPECT_NEAR(r.availability, 10.0 / 11.0, 1e-12);
}

TEST(Eval, WindowSkipAndConvergence) {
  Truth truth;
  truth.trajectory = truth_drive(1000);
  Trajectory est = offset(*truth.trajectory, Eigen::Vector3d::Zero());
  // Horizontal error 1 m decaying as exp(-t/100 s); one late spike of 0.15 m at t = 400 s.
  for (size_t i = 0; i < est.epochs.size(); ++i) {
    const Geodetic g = geodetic_from_ecef(est.epochs[i].p_ecef);
    double e = std::exp(-static_cast<double>(i) / 100.0);
    if (i == 400) e = 0.15;
    est.epochs[i].p_ecef += R_enu_ecef(g.lat, g.lon).transpose() * Eigen::Vector3d(0, e, 0);
  }
  EvalOptions o;
  o.skip_s = 300.0;
  o.to = GpsTime::from_week_tow(2111, 1000.0 + 899.0);
  const EvalResult r = evaluate(truth, est, o);
  EXPECT_EQ(r.truth_epochs, 600);  // t = 300 .. 899 s
  EXPECT_EQ(r.epochs, 600);
  // H < 0.2 m: exp(-t/100) < 0.2 from t > 160.9 s -> first good epoch t = 161 s; the 0.15 spike is fine.
  ASSERT_TRUE(r.convergence[0].time_s.has_value());
  EXPECT_DOUBLE_EQ(*r.convergence[0].time_s, 161.0);
  // H < 0.1 m: exp(-t/100) < 0.1 from t = 231 s, but the spike at 400 s resets it to 401 s.
  ASSERT_TRUE(r.convergence[1].time_s.has_value());
  EXPECT_DOUBLE_EQ(*r.convergence[1].time_s, 401.0);
  EXPECT_NEAR(r.max_enu.y(), 0.15, 1e-6);
  // A skip beyond GpsTime's range names the option instead of overflowing.
  o.skip_s = 1e300;
  try {
    evaluate(truth, est, o);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("eval.skip_s (--skip)"), std::string::npos) << e.what();
  }
}

TEST(Eval, StaticTruthPoint) {
  Trajectory est;
  est.source = "static_est";
  const Eigen::Vector3d p = ecef_from_geodetic(kOrigin);
  const Eigen::Matrix3d R_ecef_enu = R_enu_ecef(kOrigin.lat, kOrigin.lon).transpose();
  for (int i = 0; i < 50; ++i) {
    TrajectoryEpoch e;
    e.t = GpsTime::from_week_tow(2111, 30.0 * i);
    e.p_ecef = p + R_ecef_enu * Eigen::Vector3d(0.01, 0.02, -0.03);
    e.status = i < 40 ? SolutionStatus::Ppp : SolutionStatus::None;
    est.epochs.push_back(e);
  }
  Truth truth;
  truth.static_p_ecef = p;
  truth.name = "point";
  const EvalResult r = evaluate(truth, est, EvalOptions{});
  EXPECT_EQ(r.truth_epochs, 50);
  EXPECT_EQ(r.epochs, 40);
  EXPECT_NEAR(r.mean_enu.z(), -0.03, 1e-9);
  EXPECT_NEAR(r.rmse_enu.y(), 0.02, 1e-9);
}

TEST(Eval, VelocityAttitudeErrorsAndJsonKeys) {
  Truth truth;
  truth.trajectory = truth_drive(60);
  Trajectory est = offset(*truth.trajectory, Eigen::Vector3d(0.0, 0.0, 0.0));
  for (auto& e : est.epochs) {
    const Geodetic g = geodetic_from_ecef(e.p_ecef);
    *e.v_ecef += R_enu_ecef(g.lat, g.lon).transpose() * Eigen::Vector3d(0.0, 0.05, 0.0);
    e.attitude->heading = 89.0 * kDegToRad;
    e.attitude->roll = 0.5 * kDegToRad;
  }
  const EvalResult r = evaluate(truth, est, EvalOptions{});
  EXPECT_EQ(r.vel_epochs, 60);
  EXPECT_NEAR(r.vel_rmse_enu.y(), 0.05, 1e-9);
  EXPECT_NEAR(r.att_rmse_deg.z(), 1.0, 1e-9);
  EXPECT_NEAR(r.att_mean_deg.z(), -1.0, 1e-9);
  EXPECT_NEAR(r.att_rmse_deg.x(), 0.5, 1e-9);
  // One error angle: heading -1 deg and roll +0.5 deg about perpendicular axes compose to the rotation
  // with cos(angle / 2) = cos(0.5 deg) cos(0.25 deg) (quaternion product), in every epoch.
  const double angle_deg = 2.0 * std::acos(std::cos(0.5 * kDegToRad) * std::cos(0.25 * kDegToRad)) * kRadToDeg;
  EXPECT_NEAR(r.att_rms_angle_deg, angle_deg, 1e-9);
  EXPECT_NEAR(r.att_max_angle_deg, angle_deg, 1e-9);
  const auto j = nlohmann::json::parse(format_eval_json(r));
  EXPECT_DOUBLE_EQ(j["att_rms_angle_deg"].get<double>(), r.att_rms_angle_deg);
  EXPECT_DOUBLE_EQ(j["att_max_angle_deg"].get<double>(), r.att_max_angle_deg);
  for (const char* k : {"epochs", "availability", "rmse_enu", "max_enu", "mean_2d", "max_2d", "std_2d", "mean_3d", "max_3d",
                        "std_3d", "conv_h_0p2_s", "conv_h_0p1_s"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["rmse_enu"].size(), 3u);
  EXPECT_EQ(convergence_key(0.05), "conv_h_0p05_s");
  const std::string table = format_eval_table(r, "truth", "est");
  EXPECT_NE(table.find("RMSE"), std::string::npos);
  EXPECT_NE(table.find("attitude"), std::string::npos);
}

// Epochs whose status is unknown (TUM, a CSV without the column) are used; only status 0 drops an
// epoch, and when that leaves nothing the message says how many and why.
TEST(Eval, UnknownStatusIsUsedAndNoSolutionDropsAreCounted) {
  Truth truth;
  truth.trajectory = truth_drive(20);
  truth.name = "truth";
  Trajectory est = offset(*truth.trajectory, Eigen::Vector3d(0.0, 0.3, 0.0));
  for (auto& e : est.epochs) e.status = SolutionStatus::Unknown;
  const EvalResult r = evaluate(truth, est, EvalOptions{});
  EXPECT_EQ(r.epochs, 20);
  EXPECT_EQ(r.no_solution_epochs, 0);
  EXPECT_NEAR(r.rmse_enu.y(), 0.3, 1e-6);
  for (int i = 0; i < 5; ++i) est.epochs[static_cast<size_t>(i)].status = SolutionStatus::None;
  const EvalResult p = evaluate(truth, est, EvalOptions{});
  EXPECT_EQ(p.epochs, 15);
  EXPECT_EQ(p.no_solution_epochs, 5);
  EXPECT_EQ(nlohmann::json::parse(format_eval_json(p))["no_solution_epochs"], 5);
  EXPECT_NE(format_eval_table(p, "t", "e").find("5 estimate epochs in the window have status 0"), std::string::npos);
  for (auto& e : est.epochs) e.status = SolutionStatus::None;
  try {
    evaluate(truth, est, EvalOptions{});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("20 of its 20 epochs in the window have status 0 (no solution)"), std::string::npos) << e.what();
  }
  // The same for a static truth point.
  Truth point;
  point.static_p_ecef = truth.trajectory->epochs.front().p_ecef;
  try {
    evaluate(point, est, EvalOptions{});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("has a solution"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("20 of its 20 epochs"), std::string::npos) << e.what();
  }
}

// A trajectory built in code with a non-finite position is an error, not a NaN in the results.
TEST(Eval, NonFinitePositionIsAnError) {
  Truth truth;
  truth.trajectory = truth_drive(10);
  Trajectory est = offset(*truth.trajectory, Eigen::Vector3d::Zero());
  est.epochs[3].p_ecef.x() = std::numeric_limits<double>::quiet_NaN();
  try {
    evaluate(truth, est, EvalOptions{});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("est: the position error at"), std::string::npos) << e.what();
  }
}

TEST(Eval, ErrorsCsvReportsAFullDisk) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  Truth truth;
  truth.trajectory = truth_drive(10);
  const EvalResult r = evaluate(truth, offset(*truth.trajectory, Eigen::Vector3d::Zero()), EvalOptions{});
  try {
    write_eval_errors_csv("/dev/full", r);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'/dev/full' (" + std::string(std::strerror(ENOSPC)) + ")"), std::string::npos) << e.what();
  }
}

namespace {

// Estimate = truth plus errors drawn with sigmas sd_true (varying over the run), reporting sd_true /
// understate as its sigmas. Velocity likewise.
Trajectory noisy(const Trajectory& truth, double understate, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> z;
  Trajectory est = offset(truth, Eigen::Vector3d::Zero());
  for (size_t i = 0; i < est.epochs.size(); ++i) {
    TrajectoryEpoch& e = est.epochs[i];
    const double s = 0.2 + 0.15 * std::sin(0.01 * static_cast<double>(i));
    const Eigen::Vector3d sd(s, 1.5 * s, 3.0 * s), sdv(0.02, 0.03, 0.05 * (1.0 + 0.5 * std::cos(0.02 * static_cast<double>(i))));
    const Geodetic g = geodetic_from_ecef(e.p_ecef);
    const Eigen::Matrix3d R_ecef_enu = R_enu_ecef(g.lat, g.lon).transpose();
    e.p_ecef += R_ecef_enu * Eigen::Vector3d(sd.x() * z(rng), sd.y() * z(rng), sd.z() * z(rng));
    *e.v_ecef += R_ecef_enu * Eigen::Vector3d(sdv.x() * z(rng), sdv.y() * z(rng), sdv.z() * z(rng));
    e.sd_enu = sd / understate;
    e.sd_v_enu = sdv / understate;
  }
  return est;
}

double chi2_cdf(double x, int dof) { return boost::math::cdf(boost::math::chi_squared_distribution<double>(dof), x); }

}  // namespace

// Errors drawn with the reported sigmas: mean NEES ~ dof and ~95 % of the epochs inside the two-sided
// 95 % interval (and below the one-sided bound), for 3D position, horizontal position and velocity.
TEST(EvalConsistency, NeesOfAConsistentEstimate) {
  Truth truth;
  truth.trajectory = truth_drive(4000);
  const EvalResult r = evaluate(truth, noisy(*truth.trajectory, 1.0, 7), EvalOptions{});
  EXPECT_EQ(r.nees_pos.epochs, 4000);
  EXPECT_EQ(r.nees_pos.no_sigma_epochs, 0);
  EXPECT_NEAR(r.nees_pos.bounds.lower, 0.2158, 1e-4);  // chi2(0.025, 3)
  EXPECT_NEAR(r.nees_pos.bounds.upper, 9.3484, 1e-4);  // chi2(0.975, 3)
  EXPECT_NEAR(r.nees_pos.bounds.one_sided, 7.8147, 1e-4);
  EXPECT_NEAR(r.nees_pos_h.bounds.upper, 7.3778, 1e-4);  // chi2(0.975, 2)
  // Sampling spread over 4000 epochs: mean +-0.04 (1 sigma, 3 dof), shares +-0.0035.
  for (const NeesStats* s : {&r.nees_pos, &r.nees_pos_h, &r.nees_vel}) {
    EXPECT_NEAR(s->mean, s->bounds.dof, 0.15) << s->bounds.dof;
    EXPECT_NEAR(s->inside_95, 0.95, 0.012) << s->bounds.dof;
    EXPECT_NEAR(s->below_95, 0.95, 0.012) << s->bounds.dof;
    EXPECT_NEAR(s->sigma_scale(), 1.0, 0.03);
  }
  EXPECT_EQ(r.nees_vel.epochs, 4000);
  const auto j = nlohmann::json::parse(format_eval_json(r));
  EXPECT_EQ(j["nees_covariance"], "diagonal_enu");
  EXPECT_EQ(j["nees_epochs"], 4000);
  EXPECT_EQ(j["nees_no_sigma_epochs"], 0);
  EXPECT_DOUBLE_EQ(j["nees_pos_mean"].get<double>(), r.nees_pos.mean);
  EXPECT_DOUBLE_EQ(j["nees_pos_inside_95"].get<double>(), r.nees_pos.inside_95);
  EXPECT_DOUBLE_EQ(j["nees_pos_below_95"].get<double>(), r.nees_pos.below_95);
  EXPECT_DOUBLE_EQ(j["nees_h_mean"].get<double>(), r.nees_pos_h.mean);
  EXPECT_DOUBLE_EQ(j["nees_vel_mean"].get<double>(), r.nees_vel.mean);
  EXPECT_EQ(j["nees_vel_epochs"], 4000);
  EXPECT_DOUBLE_EQ(j["nees_bounds_95"]["dof3"]["upper"].get<double>(), r.nees_pos.bounds.upper);
  EXPECT_DOUBLE_EQ(j["nees_bounds_95"]["dof2"]["one_sided"].get<double>(), r.nees_pos_h.bounds.one_sided);
  const std::string table = format_eval_table(r, "truth", "est");
  EXPECT_NE(table.find("diagonal in ENU"), std::string::npos) << table;
  EXPECT_NE(table.find("position 3D"), std::string::npos) << table;
}

// Sigmas twice too small: mean NEES ~ 4 * dof (12 for 3D), and the share inside is what chi-square says
// for NEES / 4 (about 49 % for 3 dof), far from 95 %.
TEST(EvalConsistency, SigmasTwiceTooSmall) {
  Truth truth;
  truth.trajectory = truth_drive(4000);
  const EvalResult r = evaluate(truth, noisy(*truth.trajectory, 2.0, 11), EvalOptions{});
  EXPECT_NEAR(r.nees_pos.mean, 12.0, 0.6);
  EXPECT_NEAR(r.nees_pos.sigma_scale(), 2.0, 0.05);
  const NeesBounds& b = r.nees_pos.bounds;
  EXPECT_NEAR(r.nees_pos.inside_95, chi2_cdf(b.upper / 4.0, 3) - chi2_cdf(b.lower / 4.0, 3), 0.02);
  EXPECT_NEAR(r.nees_pos.below_95, chi2_cdf(b.one_sided / 4.0, 3), 0.02);
  EXPECT_LT(r.nees_pos.inside_95, 0.6);
  EXPECT_NEAR(r.nees_pos_h.mean, 8.0, 0.4);
  EXPECT_NEAR(r.nees_vel.mean, 12.0, 0.6);
}

// Epochs without sigmas (absent, zero, not finite) are left out and counted; the figures come from the
// rest. Without any, the JSON values are null and the table says so.
TEST(EvalConsistency, EpochsWithoutSigmasAreLeftOutAndCounted) {
  Truth truth;
  truth.trajectory = truth_drive(100);
  Trajectory est = offset(*truth.trajectory, Eigen::Vector3d(0.3, 0.0, 0.0));
  for (size_t i = 0; i < est.epochs.size(); ++i) est.epochs[i].sd_enu = Eigen::Vector3d(0.1, 0.1, 0.1);  // NEES 9 each
  for (size_t i = 0; i < 10; ++i) est.epochs[i].sd_enu.reset();
  est.epochs[10].sd_enu = Eigen::Vector3d(0.1, 0.0, 0.1);
  est.epochs[11].sd_enu = Eigen::Vector3d(0.1, 0.1, std::numeric_limits<double>::infinity());
  est.epochs[12].sd_enu = Eigen::Vector3d(0.1, 0.1, 0.0);  // horizontal still usable
  const EvalResult r = evaluate(truth, est, EvalOptions{});
  EXPECT_EQ(r.nees_pos.epochs, 87);
  EXPECT_EQ(r.nees_pos.no_sigma_epochs, 13);
  EXPECT_EQ(r.nees_pos_h.epochs, 89);
  EXPECT_NEAR(r.nees_pos.mean, 9.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.nees_pos.inside_95, 1.0);  // 9 <= 9.348
  EXPECT_DOUBLE_EQ(r.nees_pos.below_95, 0.0);   // 9 > 7.815
  EXPECT_DOUBLE_EQ(r.nees_pos_h.inside_95, 0.0);  // 9 > 7.378 (2 dof)
  EXPECT_EQ(r.nees_vel.epochs, 0);              // no velocity sigmas
  EXPECT_EQ(r.nees_vel.no_sigma_epochs, 100);
  const auto j = nlohmann::json::parse(format_eval_json(r));
  EXPECT_EQ(j["nees_no_sigma_epochs"], 13);
  EXPECT_TRUE(j["nees_vel_mean"].is_null());
  EXPECT_NE(format_eval_table(r, "t", "e").find("13 scored epochs without usable position sigmas"), std::string::npos);
  // --skip: only scored epochs count.
  EvalOptions o;
  o.skip_s = 50.0;
  EXPECT_EQ(evaluate(truth, est, o).nees_pos.epochs, 50);
  for (auto& e : est.epochs) e.sd_enu.reset();
  const auto n = nlohmann::json::parse(format_eval_json(evaluate(truth, est, EvalOptions{})));
  EXPECT_EQ(n["nees_epochs"], 0);
  EXPECT_TRUE(n["nees_pos_mean"].is_null());
  EXPECT_TRUE(n["nees_pos_inside_95"].is_null());
}

namespace {

// Truth: the east drive; estimate: truth until the outage, then a horizontal drift growing as
// 0.05 m/s^2 * t^2 / 2 (north) into each outage, with a sigma growing as 0.02 * t^2 (+0.1 m).
Trajectory drifting(const Trajectory& truth, const std::vector<OutageWindow>& windows) {
  Trajectory est = offset(truth, Eigen::Vector3d::Zero());
  for (auto& e : est.epochs) {
    e.sd_enu = Eigen::Vector3d(0.1, 0.1, 0.2);
    for (const auto& w : windows) {
      if (e.t < w.start || e.t > w.end) continue;
      const double t = e.t - w.start;
      const Geodetic g = geodetic_from_ecef(e.p_ecef);
      e.p_ecef += R_enu_ecef(g.lat, g.lon).transpose() * Eigen::Vector3d(0.0, 0.025 * t * t, 0.0);
      e.sd_enu = Eigen::Vector3d(0.1 + 0.02 * t * t, 0.1, 0.2);
      e.status = SolutionStatus::DeadReckoning;
    }
  }
  return est;
}

}  // namespace

TEST(EvalOutages, KnownDriftAtTheMarks) {
  Truth truth;
  truth.trajectory = truth_drive(600);  // tow 1000 .. 1599
  EvalOptions o;
  const GpsTime t0 = truth.trajectory->epochs.front().t;
  o.outages = {{t0 + 100.0, t0 + 130.0}, {t0 + 300.0, t0 + 330.0}};
  Trajectory est = drifting(*truth.trajectory, o.outages);
  // The second window drifts twice as fast.
  for (auto& e : est.epochs) {
    if (e.t < o.outages[1].start || e.t > o.outages[1].end) continue;
    const double t = e.t - o.outages[1].start;
    const Geodetic g = geodetic_from_ecef(e.p_ecef);
    e.p_ecef += R_enu_ecef(g.lat, g.lon).transpose() * Eigen::Vector3d(0.0, 0.025 * t * t, 0.0);
  }
  const EvalResult r = evaluate(truth, est, o);
  ASSERT_EQ(r.outages.size(), 2u);
  ASSERT_EQ(r.outages[0].marks.size(), 3u);
  for (int w = 0; w < 2; ++w)
    for (int k = 0; k < 3; ++k) {
      const OutageMark& m = r.outages[static_cast<size_t>(w)].marks[static_cast<size_t>(k)];
      const double t = 10.0 * (k + 1);
      ASSERT_TRUE(m.found) << w << " " << k;
      EXPECT_NEAR(m.err_h, (w + 1) * 0.025 * t * t, 1e-3) << w << " " << k;
      ASSERT_TRUE(m.sd_h.has_value());
      EXPECT_NEAR(*m.sd_h, std::hypot(0.1 + 0.02 * t * t, 0.1), 1e-9);
      EXPECT_EQ(m.status, SolutionStatus::DeadReckoning);
      EXPECT_EQ(m.t, m.target);
    }
  const OutageSummary& s = r.outage_summary;
  ASSERT_EQ(s.per_mark.size(), 3u);
  // Errors at 10/20/30 s: 2.5/10/22.5 m and twice that; mean 3.75/15/33.75, max 5/20/45.
  EXPECT_NEAR(s.per_mark[0].mean_err_h, 3.75, 1e-3);
  EXPECT_NEAR(s.per_mark[1].mean_err_h, 15.0, 1e-3);
  EXPECT_NEAR(s.per_mark[2].mean_err_h, 33.75, 1e-3);
  EXPECT_NEAR(s.per_mark[2].max_err_h, 45.0, 1e-3);
  EXPECT_EQ(s.pairs, 6);
  EXPECT_EQ(s.found, 6);
  // sigma_h at 10/20/30 s: 2.10/8.10/18.10 m. Window 1 (0.025 t^2): err/sigma 1.19, 1.23, 1.24: within 2.
  // Window 2 (0.05 t^2): 2.38, 2.47, 2.49: within 3 only.
  EXPECT_DOUBLE_EQ(s.within_2sigma, 0.5);
  EXPECT_DOUBLE_EQ(s.within_3sigma, 1.0);
  EXPECT_DOUBLE_EQ(s.per_mark[0].within_2sigma, 0.5);
  const auto j = nlohmann::json::parse(format_eval_json(r));
  ASSERT_EQ(j["outages"].size(), 2u);
  EXPECT_NEAR(j["outages"][1]["marks"][2]["err_h"].get<double>(), 45.0, 1e-3);
  EXPECT_EQ(j["outages"][1]["marks"][2]["status"], 7);
  EXPECT_NEAR(j["outages"][0]["start_tow"].get<double>(), 1100.0, 1e-9);
  EXPECT_NEAR(j["outage_summary"]["per_mark"][1]["mean_err_h"].get<double>(), 15.0, 1e-3);
  EXPECT_DOUBLE_EQ(j["outage_summary"]["within_3sigma"].get<double>(), 1.0);
  EXPECT_EQ(j["outage_summary"]["marks_s"].size(), 3u);
  const std::string table = format_eval_table(r, "truth", "est");
  EXPECT_NE(table.find("1100.0:1130.0"), std::string::npos) << table;
  EXPECT_NE(table.find("22.50 (18.10) s7"), std::string::npos) << table;

  // Other marks; a mark without an estimate epoch is counted as missing; a mark beyond the window is an error.
  o.outage_marks_s = {5.0, 30.0};
  est.epochs.erase(std::remove_if(est.epochs.begin(), est.epochs.end(), [&](const TrajectoryEpoch& e) { return e.t == t0 + 305.0; }),
                   est.epochs.end());
  const EvalResult m = evaluate(truth, est, o);
  EXPECT_FALSE(m.outages[1].marks[0].found);
  EXPECT_EQ(m.outage_summary.per_mark[0].windows, 1);
  EXPECT_EQ(m.outage_summary.per_mark[0].missing, 1);
  EXPECT_NEAR(m.outage_summary.per_mark[0].mean_err_h, 0.025 * 25.0, 1e-3);
  EXPECT_EQ(m.outage_summary.found, 3);
  EXPECT_NE(format_eval_table(m, "t", "e").find("no epoch"), std::string::npos);
  o.outage_marks_s = {10.0, 31.0};
  try {
    evaluate(truth, est, o);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("outage mark 31 s is outside the 30 s outage"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--outage-marks"), std::string::npos) << e.what();
  }
}
