// The INS estimator (filter/ins_estimator.hpp) on a simulated drive: loosely coupled on position fixes
// made from the truth, at their own times between IMU samples, through an outage; the covariance finite,
// symmetric and positive definite at every published epoch; bad input handled and counted.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <filesystem>
#include <random>

#include "gilnav/core/frames.hpp"
#include "gilnav/filter/ins_estimator.hpp"
#include "gilnav/io/imu_file.hpp"
#include "gilnav/io/trajectory.hpp"
#include "gilnav/pipeline/dataset_input.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

namespace fs = std::filesystem;

// One simulated 90 s partly_blocked drive (LiDAR off), shared by the tests of this file.
struct Drive {
  fs::path dir;
  DatasetInput d;
  ImuData imu;
  Trajectory truth;
};
const Drive& drive() {
  static const Drive dr = [] {
    Drive x;
    x.dir = test::temp_dir("ins_estimator_drive");
    const auto r = test::run("'" + std::string(GILNAV_CLI) + "' sim --scenario partly_blocked --seed 11 --set lidar.enabled=false " +
                             "--set scenario.duration_s=90 --out '" + x.dir.string() + "'");
    EXPECT_EQ(r.status, 0) << r.out;
    x.d = read_dataset_manifest(x.dir.string());
    x.imu = read_imu_file(x.d.imu);
    x.truth = read_trajectory(x.d.truth);
    return x;
  }();
  return dr;
}

// The truth at t (linear between its 200 Hz epochs; attitude of the nearer one).
TrajectoryEpoch truth_at(const Trajectory& tr, const GpsTime& t) {
  auto it = std::lower_bound(tr.epochs.begin(), tr.epochs.end(), t, [](const TrajectoryEpoch& e, const GpsTime& x) { return e.t < x; });
  if (it == tr.epochs.begin()) return *it;
  if (it == tr.epochs.end()) return tr.epochs.back();
  const TrajectoryEpoch& b = *it;
  const TrajectoryEpoch& a = *(it - 1);
  const double u = (t - a.t) / (b.t - a.t);
  TrajectoryEpoch e = u < 0.5 ? a : b;
  e.t = t;
  e.p_ecef = a.p_ecef + u * (b.p_ecef - a.p_ecef);
  e.v_ecef = *a.v_ecef + u * (*b.v_ecef - *a.v_ecef);
  return e;
}

// Checks every published solution: P of the estimator finite, symmetric and positive definite; the
// position error against the truth.
class CheckingSink final : public SolutionSink {
 public:
  CheckingSink(const InsEstimator& est, const Trajectory& truth) : est_(est), truth_(truth) {}
  void publish(const TrajectoryEpoch& e) override {
    ++n;
    const auto P = est_.state().P();
    const Eigen::MatrixXd Pm = P;
    if (!Pm.allFinite() || (Pm - Pm.transpose()).cwiseAbs().maxCoeff() > 1e-9 * Pm.cwiseAbs().maxCoeff() ||
        Eigen::LLT<Eigen::MatrixXd>(Pm).info() != Eigen::Success)
      ++bad_p;
    if (!e.p_ecef.allFinite()) ++nan;
    const TrajectoryEpoch t = truth_at(truth_, e.t);
    const Geodetic g = geodetic_from_ecef(t.p_ecef);
    const Eigen::Vector3d enu = R_enu_ecef(g.lat, g.lon) * (e.p_ecef - t.p_ecef);
    last_err_h = enu.head<2>().norm();
    last_sd_h = e.sd_enu->head<2>().norm();
    last_t = e.t;
    // Scored from 15 s on: the heading of the MEMS comes from the GNSS course once the car moves
    // (about 8 s into the drive); before that the solution is the alignment's.
    if (e.t - truth_.epochs.front().t < 15.0) return;
    ++scored;
    max_err_h = std::max(max_err_h, last_err_h);
    sum2 += enu.squaredNorm();
  }
  int n = 0, scored = 0, bad_p = 0, nan = 0;
  double max_err_h = 0.0, last_err_h = 0.0, last_sd_h = 0.0, sum2 = 0.0;
  GpsTime last_t;

 private:
  const InsEstimator& est_;
  const Trajectory& truth_;
};

InsEstimatorOptions lc_options(const DatasetInput& d) {
  InsEstimatorOptions o;
  o.mode = "lc_ins";
  o.p_b_antenna_m = d.p_b_antenna_m;
  return o;
}

// Antenna fixes from the truth every `every_s`, offset by `offset_s` from the IMU grid, with noise.
std::vector<PositionFix> fixes(const Drive& dr, double every_s, double offset_s, double sigma, unsigned seed,
                               std::pair<double, double> outage = {0.0, 0.0}, bool with_velocity = false) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  std::vector<PositionFix> out;
  const GpsTime t0 = dr.truth.epochs.front().t, t1 = dr.truth.epochs.back().t;
  for (double s = 1.0 + offset_s; t0 + s < t1; s += every_s) {
    if (s >= outage.first && s < outage.second) continue;
    const TrajectoryEpoch t = truth_at(dr.truth, t0 + s);
    const Geodetic g = geodetic_from_ecef(t.p_ecef);
    const Eigen::Matrix3d R_e_b = R_ned_ecef(g.lat, g.lon).transpose() * R_n_b_from_euler(*t.attitude);
    PositionFix f;
    f.t = t.t;
    f.p_ecef = t.p_ecef + R_e_b * dr.d.p_b_antenna_m + Eigen::Vector3d(n(rng), n(rng), n(rng));
    f.cov_ecef = Eigen::Matrix3d::Identity() * sigma * sigma;
    f.status = SolutionStatus::Fix;
    if (with_velocity) {
      f.has_velocity = true;
      f.v_ecef = *t.v_ecef;
      f.cov_v_ecef = Eigen::Matrix3d::Identity() * 0.01;
    }
    out.push_back(f);
  }
  return out;
}

// Feeds IMU and fixes in time order (IMU first on ties).
void run(InsEstimator& est, const Drive& dr, const std::vector<PositionFix>& fx) {
  size_t j = 0;
  for (const ImuRecord& r : dr.imu.records) {
    while (j < fx.size() && fx[j].t < r.t) est.feed(fx[j++]);
    est.feed(r);
  }
  est.finish();
}

TEST(InsEstimator, LooselyCoupledFollowsFixesBetweenImuSamples) {
  const Drive& dr = drive();
  InsEstimatorOptions o = lc_options(dr.d);
  o.lc.min_sigma_m = 0.002;
  InsEstimator est(o, InsGnssInputs{});
  CheckingSink sink(est, dr.truth);
  est.set_sink(&sink);
  // 5 Hz fixes of 3 mm noise half-way between the 200 Hz samples (2.5 ms off the grid): applied at the
  // nearest sample instead of their own time they would be 2-3 cm off at 10 m/s.
  run(est, dr, fixes(dr, 0.2, 0.0025, 0.003, 1));
  ASSERT_TRUE(est.aligned());
  // IMU-rate solutions once the heading is known (until then the fixes themselves: 16434 in all).
  EXPECT_GT(sink.n, 16300);
  EXPECT_EQ(sink.bad_p, 0);
  EXPECT_EQ(sink.nan, 0);
  const double rms = std::sqrt(sink.sum2 / sink.scored);
  EXPECT_LT(rms, 0.05);
  const EstimatorStats st = est.stats();
  ASSERT_TRUE(st.updaters.count("position"));
  EXPECT_GT(st.updaters.at("position").applied, 400);
}

TEST(InsEstimator, OutageDriftStaysInsideItsReportedSigma) {
  const Drive& dr = drive();
  InsEstimator est(lc_options(dr.d), InsGnssInputs{});
  CheckingSink sink(est, dr.truth);
  est.set_sink(&sink);
  // 1 Hz fixes of 2 cm, none between 50 s and 70 s.
  const auto fx = fixes(dr, 1.0, 0.0, 0.02, 2, {50.0, 70.0});
  size_t j = 0;
  const GpsTime t_cut = dr.truth.epochs.front().t + 69.99;
  double err_end = -1.0, sd_end = 0.0;
  for (const ImuRecord& r : dr.imu.records) {
    while (j < fx.size() && fx[j].t < r.t) est.feed(fx[j++]);
    est.feed(r);
    if (err_end < 0.0 && r.t >= t_cut) {
      err_end = sink.last_err_h;
      sd_end = sink.last_sd_h;
    }
  }
  EXPECT_EQ(sink.bad_p, 0);
  // 20 s without GNSS on the simulated MEMS with NHC/ZUPT: metres at most, and the filter knows it.
  EXPECT_LT(err_end, 3.0);
  EXPECT_LT(err_end, 3.0 * sd_end) << "error " << err_end << " m, sigma " << sd_end << " m";
}

TEST(InsEstimator, BadInputIsCountedAndNeverReachesTheSolution) {
  const Drive& dr = drive();
  InsEstimator est(lc_options(dr.d), InsGnssInputs{});
  CheckingSink sink(est, dr.truth);
  est.set_sink(&sink);
  auto fx = fixes(dr, 1.0, 0.0, 0.02, 3);
  fx[20].p_ecef.x() = std::nan("");
  fx[21].cov_ecef(1, 1) = -1.0;
  size_t j = 0;
  int k = 0;
  for (const ImuRecord& r0 : dr.imu.records) {
    while (j < fx.size() && fx[j].t < r0.t) est.feed(fx[j++]);
    ImuRecord r = r0;
    ++k;
    if (k == 6000) r.dv_b.x() = std::nan("");  // a NaN sample: skipped
    est.feed(r);
    if (k == 7000) est.feed(r);  // the same record again: skipped
    if (k == 8000) est.feed(fx[10]);  // a fix older than the filter time: rejected
  }
  const EstimatorStats st = est.stats();
  EXPECT_EQ(st.input_rejections.at("imu record with a non-finite value or interval"), 1);
  EXPECT_EQ(st.input_rejections.at("imu record not after the previous one"), 1);
  EXPECT_EQ(st.input_rejections.at("position fix older than the filter time"), 1);
  EXPECT_EQ(st.input_rejections.at("position fix with a non-finite value or a non-positive variance"), 2);
  EXPECT_EQ(sink.nan, 0);
  EXPECT_EQ(sink.bad_p, 0);
  EXPECT_LT(sink.max_err_h, 1.0);
}

TEST(InsEstimator, ImuGapRestartsTheAlignmentAndTheRunGoesOn) {
  const Drive& dr = drive();
  InsEstimator est(lc_options(dr.d), InsGnssInputs{});
  CheckingSink sink(est, dr.truth);
  est.set_sink(&sink);
  const auto fx = fixes(dr, 1.0, 0.0, 0.02, 4, {0.0, 0.0}, true);
  size_t j = 0;
  for (size_t k = 0; k < dr.imu.records.size(); ++k) {
    if (k >= 8000 && k < 8400) continue;  // 2 s without IMU data
    const ImuRecord& r = dr.imu.records[k];
    while (j < fx.size() && fx[j].t < r.t) est.feed(fx[j++]);
    est.feed(r);
  }
  const EstimatorStats st = est.stats();
  EXPECT_EQ(st.input_rejections.at("imu gap longer than filter.max_imu_dt_s (filter restarted)"), 1);
  EXPECT_TRUE(est.aligned());  // aligned again, in motion from the fixes' velocity
  EXPECT_EQ(sink.nan, 0);
  EXPECT_EQ(sink.bad_p, 0);
}

}  // namespace
}  // namespace gilnav
