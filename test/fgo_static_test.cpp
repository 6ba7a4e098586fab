// The GNSS-only static factor graph (fgo_ss with fgo.motion: static, FgoStaticEstimator): on the ESBC station
// day against the EKF's ppp_static of the same configuration (the issue: "fgo_ss with the filter's GNSS factors
// on ESBC (static, GNSS only) matches ppp_static within 5 mm RMS per axis"), and bad input on a simulated base
// station (an epoch without satellites, NaN observations, time going backwards, IMU records).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "gilnav/core/config.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/eval/evaluation.hpp"
#include "gilnav/fgo/fgo_static_estimator.hpp"
#include "gilnav/io/rinex_obs.hpp"
#include "gilnav/io/trajectory.hpp"
#include "gilnav/pipeline/gnss_products.hpp"
#include "gilnav/pipeline/replay.hpp"
#include "gilnav/pipeline/run_config.hpp"
#include "test_util.hpp"

using namespace gilnav;
using namespace gilnav::test;

namespace {

const Eigen::Vector3d kEsbc(3582104.7655, 532590.1789, 5232755.1393);

bool have_esbc() { return std::filesystem::exists(shared_data("esbc-2020-177/obs")); }

Trajectory replay_config(const std::string& config, const std::string& name, RunSummary* sum) {
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(GILNAV_SOURCE_DIR);  // the shipped configurations read ../shared/data from the root
  Config cfg = Config::from_file(config);
  const RunConfig rc = RunConfig::load(cfg);
  const auto out = temp_dir(name);
  *sum = run_replay(rc, cfg.effective_yaml(), out.string());
  std::filesystem::current_path(cwd);
  return read_trajectory((out / "trajectory.csv").string());
}

class Capture final : public SolutionSink {
 public:
  void publish(const TrajectoryEpoch& e) override { epochs.push_back(e); }
  std::vector<TrajectoryEpoch> epochs;
};

}  // namespace

// Measured on this checkout (gilnav replay --config config/esbc_fgo_static.yaml and config/esbc_ppp_static.yaml,
// the whole day, epochs matched by time, the ESBC replay test's window: 00:30 (its 1800 s skip) to 23:45 GPST):
// RMS of the per-epoch E/N/U difference 0.029 / 0.032 / 0.043 mm (max 0.11 / 0.14 / 0.16 mm), far inside the
// issue's 5 mm; RMS against the reference coordinate 6.12 / 2.41 / 7.41 mm (the EKF: 6.12 / 2.41 / 7.43 mm);
// final position E/N/U -0.2 / 1.6 / -3.9 mm from it. Bounds just outside those figures.
TEST(FgoStatic, EsbcMatchesPppStatic) {
  if (!have_esbc()) GTEST_SKIP() << "shared data absent: " << shared_data("esbc-2020-177");
  RunSummary sf, se;
  const Trajectory fgo = replay_config("config/esbc_fgo_static.yaml", "fgo_static_esbc", &sf);
  const Trajectory ekf = replay_config("config/esbc_ppp_static.yaml", "fgo_static_esbc_ekf", &se);
  std::printf("ESBC fgo static: %d epochs read, %d solved, %zu solutions (EKF %zu)\n", sf.epochs_read, sf.epochs_solved, fgo.epochs.size(),
              ekf.epochs.size());
  EXPECT_EQ(sf.epochs_solved, 2880);
  EXPECT_EQ(fgo.epochs.size(), ekf.epochs.size());
  ASSERT_FALSE(fgo.epochs.empty());
  const Geodetic g = geodetic_from_ecef(kEsbc);
  const Eigen::Matrix3d R = R_enu_ecef(g.lat, g.lon);
  std::map<double, Eigen::Vector3d> e_by_t;
  for (const auto& e : ekf.epochs) e_by_t[e.t.to_double()] = e.p_ecef;
  const GpsTime from = ekf.epochs.front().t + 1800.0, to = GpsTime::from_week_tow(2111, 431100.0);
  Eigen::Vector3d sq = Eigen::Vector3d::Zero(), sq_ref = Eigen::Vector3d::Zero(), max_d = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& f : fgo.epochs) {
    if (f.t < from || to < f.t) continue;
    auto it = e_by_t.find(f.t.to_double());
    if (it == e_by_t.end()) continue;
    ASSERT_TRUE(f.p_ecef.allFinite());
    ASSERT_TRUE(f.sd_enu.has_value());
    const Eigen::Vector3d d = R * (f.p_ecef - it->second);
    const Eigen::Vector3d r = R * (f.p_ecef - kEsbc);
    sq += d.cwiseAbs2();
    sq_ref += r.cwiseAbs2();
    max_d = max_d.cwiseMax(d.cwiseAbs());
    ++n;
  }
  ASSERT_GT(n, 0);
  const Eigen::Vector3d rms = (sq / n).cwiseSqrt(), rms_ref = (sq_ref / n).cwiseSqrt();
  const Eigen::Vector3d fin = R * (fgo.epochs.back().p_ecef - kEsbc);
  std::printf("ESBC fgo static vs ppp_static: %d epochs, RMS dE/dN/dU %.4f / %.4f / %.4f mm, max %.4f / %.4f / %.4f mm; "
              "vs reference RMS %.2f / %.2f / %.2f mm, final %.2f / %.2f / %.2f mm\n",
              n, 1e3 * rms.x(), 1e3 * rms.y(), 1e3 * rms.z(), 1e3 * max_d.x(), 1e3 * max_d.y(), 1e3 * max_d.z(), 1e3 * rms_ref.x(),
              1e3 * rms_ref.y(), 1e3 * rms_ref.z(), 1e3 * fin.x(), 1e3 * fin.y(), 1e3 * fin.z());
  EXPECT_EQ(n, 2791);
  // The figure is 5 mm per axis; today's differences are 0.03-0.04 mm.
  EXPECT_LT(rms.x(), 0.000034);
  EXPECT_LT(rms.y(), 0.000037);
  EXPECT_LT(rms.z(), 0.000050);
  EXPECT_LT(max_d.maxCoeff(), 0.0002);
  // Against the reference coordinate: as the EKF (EsbcReplay.PppStaticBeatsRtklib: 6.1 / 2.4 / 7.4 mm).
  EXPECT_LT(rms_ref.x(), 0.0065);
  EXPECT_LT(rms_ref.y(), 0.0026);
  EXPECT_LT(rms_ref.z(), 0.0079);
  EXPECT_LT(std::abs(fin.x()), 0.0005);
  EXPECT_LT(std::abs(fin.y()), 0.0020);
  EXPECT_LT(std::abs(fin.z()), 0.0045);
}

// A simulated static base station (gilnav sim writes base.obs with the rover's products): the estimator fed
// directly, good epochs mixed with an epoch without satellites, an epoch whose values are NaN, an epoch going
// back in time and IMU records; every one counted, the run goes on, nothing non-finite published.
TEST(FgoStatic, BadInputIsCountedAndTheRunGoesOn) {
  const auto dir = simulated_dataset("fgo_static_sim", "open_sky", 3, 40, "--set lidar.enabled=false");
  Config cfg = Config::from_string("run:\n  mode: fgo_ss\nfgo:\n  motion: static\ninput:\n  obs: " + (dir / "gnss/base.obs").string() +
                                       "\n  nav: [" + (dir / "gnss/nav.rnx").string() + "]\n  sp3: [" + (dir / "gnss/orbit.sp3").string() +
                                       "]\n  clk: [" + (dir / "gnss/clock.clk").string() + "]\n  satellite_antex: " +
                                       (dir / "gnss/satellites.atx").string() + "\n",
                                   "fgo_static_test.yaml");
  const RunConfig rc = RunConfig::load(cfg);
  const GnssProducts products = GnssProducts::load(rc.input, true, rc.ephemeris);
  RinexObsReader reader(rc.input.obs);
  GnssEstimatorOptions go;
  go.signals = rc.signals;
  go.spp = rc.spp;
  go.ppp = rc.ppp;
  FgoStaticEstimator est(rc.fgo, go, products.ins_inputs(&reader.header()));
  Capture cap;
  est.set_sink(&cap);
  std::vector<ObsEpoch> epochs;
  ObsEpoch ep;
  while (reader.next(ep)) epochs.push_back(ep);
  ASSERT_GE(epochs.size(), 40u);
  int fed_good = 0;
  for (size_t i = 0; i < epochs.size(); ++i) {
    if (i == 10) {  // the same time without satellites
      ObsEpoch empty = epochs[i];
      empty.sats.clear();
      empty.signals.clear();
      est.feed(empty);
      continue;  // the real epoch of that time is not fed after it
    }
    if (i == 20) {  // every value NaN
      ObsEpoch bad = epochs[i];
      for (auto& s : bad.signals) s.value = std::nan("");
      est.feed(bad);
      continue;
    }
    est.feed(epochs[i]);
    ++fed_good;
    if (i == 30) est.feed(epochs[25]);  // back in time
    if (i == 5) {
      ImuRecord imu;
      imu.t = epochs[i].time;
      imu.dt = 0.005;
      est.feed(imu);
    }
  }
  const EstimatorStats s = est.stats();
  std::printf("fgo static on a simulated base: %d good epochs, %zu published\n", fed_good, cap.epochs.size());
  for (const auto& kv : s.epoch_failures) std::printf("  failure: %s %d\n", kv.first.c_str(), kv.second);
  for (const auto& kv : s.input_rejections) std::printf("  input: %s %d\n", kv.first.c_str(), kv.second);
  for (const auto& kv : s.rejections) std::printf("  rejected: %s %d\n", kv.first.c_str(), kv.second);
  EXPECT_EQ(static_cast<int>(cap.epochs.size()), fed_good);
  EXPECT_EQ(s.solutions, fed_good);
  EXPECT_EQ(s.epoch_failures.at("gnss epoch without a usable satellite"), 2);  // the empty one and the NaN one
  // NaN values are no observation to the front end (dropped as such, every satellite of that epoch).
  EXPECT_GT(s.rejections.at("no dual-frequency code and phase"), 0);
  EXPECT_EQ(s.input_rejections.at("gnss epoch not after the previous one"), 1);
  EXPECT_EQ(s.input_rejections.at("imu record not used by this mode"), 1);
  const Eigen::Vector3d truth = reader.header().approx_position_ecef_m;  // the simulated base's true position
  for (const auto& e : cap.epochs) {
    ASSERT_TRUE(e.p_ecef.allFinite());
    EXPECT_EQ(e.status, SolutionStatus::Ppp);
  }
  // 40 s of 1 Hz code and phase from the single-point start: a float solution at the decimetre level (0.29 m today).
  const double err = (cap.epochs.back().p_ecef - truth).norm();
  std::printf("  final position error %.3f m\n", err);
  EXPECT_LT(err, 0.35);
}
