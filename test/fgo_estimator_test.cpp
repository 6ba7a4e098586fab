// The factor-graph estimator end to end (gilnav replay --mode fgo_ss / fgo_ds) on a simulated drive
// without LiDAR: its accuracy against the EKF on the same files, the batch stage, a GNSS outage and
// bad configuration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "test_util.hpp"

namespace gilnav::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path& drive() {
  static const fs::path d = simulated_dataset("fgo_pb7", "partly_blocked", 7, 90, "--set lidar.enabled=false");
  return d;
}

json replay_and_eval(const std::string& mode, const std::string& extra = "") {
  const fs::path out = temp_dir("fgo_run_" + mode + std::to_string(std::hash<std::string>{}(extra) % 1000));
  const RunResult r = run("'" + std::string(GILNAV_CLI) + "' replay --dataset '" + drive().string() + "' --mode " + mode + " " + extra +
                          " --out '" + out.string() + "'");
  EXPECT_EQ(r.status, 0) << r.out;
  const RunResult e = run("'" + std::string(GILNAV_CLI) + "' eval --truth '" + (drive() / "truth.csv").string() + "' --est '" +
                          (out / "trajectory.csv").string() + "' --skip 20 --json");
  EXPECT_EQ(e.status, 0) << e.out;
  json j = json::parse(e.out, nullptr, false);
  j["summary"] = json::parse(read_file(out / "summary.json"), nullptr, false);
  j["trajectory"] = read_file(out / "trajectory.csv");
  return j;
}

TEST(FgoEstimator, SlidingWindowAndBatchMatchTheFilterOnTheSameFiles) {
  const json ekf = replay_and_eval("ppp_ins");
  const json ss = replay_and_eval("fgo_ss");
  const json ds = replay_and_eval("fgo_ds");
  ASSERT_TRUE(ekf.contains("mean_2d") && ss.contains("mean_2d") && ds.contains("mean_2d"));
  const double e2 = ekf["mean_2d"].get<double>(), s2 = ss["mean_2d"].get<double>(), d2 = ds["mean_2d"].get<double>();
  std::cout << "2D mean: ppp_ins " << e2 << " fgo_ss " << s2 << " fgo_ds " << d2 << " m\n";
  // Measured (seed 7, 90 s, PPP not converged yet): ppp_ins 1.447, fgo_ss 1.388 (0.96 of it), fgo_ds 1.193
  // (0.82: the batch improves on the window, GLIO's pattern).
  EXPECT_LT(s2, 1.05 * e2) << "fgo_ss " << s2 << " ppp_ins " << e2;
  EXPECT_LT(d2, 0.9 * e2) << "fgo_ds " << d2 << " ppp_ins " << e2;
  EXPECT_LT(d2, s2);
  for (const json* j : {&ss, &ds}) {
    EXPECT_GT((*j)["availability"].get<double>(), 0.99);
    EXPECT_EQ((*j)["trajectory"].get<std::string>().find("nan"), std::string::npos);
    const json& t = (*j)["summary"]["timing_ms"];
    EXPECT_GT(t["keyframes"].get<double>(), 100.0);
    EXPECT_GT(t["keyframe_mean_ms"].get<double>(), 0.0);
    EXPECT_GT((*j)["summary"]["updates"]["fgo_ppp"]["applied"].get<int>(), 50);
  }
  EXPECT_GT(ds["summary"]["timing_ms"]["batch_keyframes"].get<double>(), 100.0);
  // fgo_ss publishes the newest keyframe's marginal as sd (fgo.output_covariance): every epoch has it, and
  // it is consistent with the errors as the EKF's is (position NEES mean against the filter's).
  ASSERT_TRUE(ss.contains("nees_pos_mean") && ekf.contains("nees_pos_mean"));
  EXPECT_EQ(ss["nees_no_sigma_epochs"].get<int>(), 0);
  const double nees_ss = ss["nees_pos_mean"].get<double>(), nees_ekf = ekf["nees_pos_mean"].get<double>();
  std::cout << "position NEES mean (dof 3): ppp_ins " << nees_ekf << " fgo_ss " << nees_ss << "\n";
  EXPECT_GT(nees_ss, 0.3);
  EXPECT_LT(nees_ss, std::max(6.0, 1.3 * nees_ekf));  // measured 22.6 against 21.1 (90 s: PPP not converged)
  EXPECT_GT(ss["summary"]["timing_ms"]["covariance_mean_ms"].get<double>(), 0.0);
}

TEST(FgoEstimator, GnssOutageIsBridgedAndTheGraphGoesOn) {
  // 20 s without GNSS from 40 s: the graph keeps publishing (IMU and vehicle factors), dead reckoning.
  const RunResult h = run("head -3 '" + (drive() / "truth.csv").string() + "' | tail -1 | cut -d, -f2");
  const double tow0 = std::stod(h.out);
  const std::string outage = std::to_string(tow0 + 40.0) + ":" + std::to_string(tow0 + 60.0);
  const json ss = replay_and_eval("fgo_ss", "--outage " + outage);
  ASSERT_TRUE(ss.contains("max_2d"));
  EXPECT_GT(ss["availability"].get<double>(), 0.99);
  std::cout << "outage: 2D max " << ss["max_2d"].get<double>() << " m\n";
  EXPECT_LT(ss["max_2d"].get<double>(), 2.0);  // measured 1.61 m
  EXPECT_EQ(ss["trajectory"].get<std::string>().find("nan"), std::string::npos);
}

TEST(FgoEstimator, GlioGnssFactorsDoubleDifferencesAndDoppler) {
  // GLIO's GNSS factors: DD pseudorange against the simulated base (its header position) and Doppler.
  const json dd = replay_and_eval("fgo_ss", "--set fgo.factors.gnss=dd");
  ASSERT_TRUE(dd.contains("mean_2d"));
  std::cout << "dd: 2D mean " << dd["mean_2d"].get<double>() << " m, max " << dd["max_2d"].get<double>() << " m\n";
  EXPECT_GT(dd["summary"]["updates"]["fgo_dd"]["applied"].get<int>(), 50);
  EXPECT_GT(dd["availability"].get<double>(), 0.99);
  EXPECT_LT(dd["mean_2d"].get<double>(), 2.0);  // measured 1.65 m (seed 7, 90 s; the start from the SPP-aligned filter)
  // Without the base file the mode is refused with the key named.
  const fs::path out = temp_dir("fgo_dd_nobase");
  const RunResult r = run("'" + std::string(GILNAV_CLI) + "' replay --dataset '" + drive().string() +
                          "' --mode fgo_ss --set fgo.factors.gnss=dd --set input.base_obs= --out '" + out.string() + "'");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("input.base_obs"), std::string::npos) << r.out;
}

TEST(FgoEstimator, UnknownOrBadFgoKeysAreConfigErrors) {
  const fs::path out = temp_dir("fgo_badkey");
  const RunResult r = run("'" + std::string(GILNAV_CLI) + "' replay --dataset '" + drive().string() +
                          "' --mode fgo_ss --set fgo.window_sizee=4 --out '" + out.string() + "'");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("fgo.window_sizee"), std::string::npos) << r.out;
  const RunResult r2 = run("'" + std::string(GILNAV_CLI) + "' replay --dataset '" + drive().string() +
                           "' --mode fgo_ss --set fgo.window_size=1 --out '" + out.string() + "'");
  EXPECT_NE(r2.status, 0);
  EXPECT_NE(r2.out.find("fgo.window_size"), std::string::npos) << r2.out;
  const RunResult r3 = run("'" + std::string(GILNAV_CLI) + "' replay --dataset '" + drive().string() +
                           "' --mode fgo_ss --set fgo.factors.gnss=dgps --out '" + out.string() + "'");
  EXPECT_NE(r3.status, 0);
  EXPECT_NE(r3.out.find("fgo.factors.gnss"), std::string::npos) << r3.out;
}

}  // namespace
}  // namespace gilnav::test
