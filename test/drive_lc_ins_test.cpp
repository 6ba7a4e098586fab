// The shipped loosely coupled INS configuration on the real car drive (../shared/data/
// rtklibexplorer-gnss-imu, config/rtklibexplorer_lc_ins.yaml) against its RTK solution: with all the
// fixes, and with the five 30 s GNSS outages of SOURCE.md (GPST tow 243380 ... 243740), the
// horizontal error at 10, 20 and 30 s into each and whether the reported sigma covers it. KF-GINS on
// the same windows: 3.9 / 18.4 / 45.5 m mean, 6.5 / 27.4 / 63.9 m max (SOURCE.md).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <nlohmann/json.hpp>

#include "gilnav/core/config.hpp"
#include "gilnav/eval/evaluation.hpp"
#include "gilnav/io/trajectory.hpp"
#include "gilnav/pipeline/replay.hpp"
#include "gilnav/pipeline/run_config.hpp"
#include "test_util.hpp"

using namespace gilnav;
using namespace gilnav::test;

namespace {

const char* kPos = "rtklibexplorer-gnss-imu/drive_0708/gnss_1934_sf.pos";
const double kOutages[] = {243380, 243470, 243560, 243650, 243740};
constexpr int kWeek = 2374;  // 2025-07-08

bool have_drive() { return std::filesystem::exists(shared_data(kPos)); }

struct DriveRun {
  RunSummary summary;
  EvalResult eval;
};

DriveRun replay(const std::string& name, bool outages) {
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(GILNAV_SOURCE_DIR);  // the configuration reads ../shared/data
  Config cfg = Config::from_file("config/rtklibexplorer_lc_ins.yaml");
  std::string win = "[";
  for (double t : kOutages) win += (win.size() > 1 ? "," : "") + std::to_string(static_cast<int>(t)) + ":" + std::to_string(static_cast<int>(t + 30));
  if (outages) cfg.set_override("run.outages=" + win + "]");
  const RunConfig rc = RunConfig::load(cfg);
  const auto out = temp_dir(name);
  DriveRun r;
  r.summary = run_replay(rc, cfg.effective_yaml(), out.string());
  std::filesystem::current_path(cwd);
  Truth truth;
  truth.trajectory = read_trajectory(shared_data(kPos));
  EvalOptions o;
  o.time_tolerance_s = 0.01;  // the .pos epochs fall at x.x99 s, the IMU-rate solution up to 8 ms off
  if (outages)
    for (double t : kOutages) o.outages.push_back({GpsTime::from_week_tow(kWeek, t), GpsTime::from_week_tow(kWeek, t + 30)});
  r.eval = evaluate(truth, read_trajectory((out / "trajectory.csv").string()), o);
  return r;
}

}  // namespace

TEST(DriveLcIns, FollowsTheRtkSolution) {
  if (!have_drive()) GTEST_SKIP() << "shared data absent: " << shared_data(kPos);
  const DriveRun r = replay("drive_lc_full", false);
  std::printf("full GNSS: 2D RMS %.3f m, max %.2f m, %d epochs\n", r.eval.h.rms, r.eval.h.max, r.eval.epochs);
  // Measured: 2D RMS 0.067 m (KF-GINS 8-10 cm), max 0.28 m; 3 rejected fixes, no reset.
  EXPECT_LT(r.eval.h.rms, 0.075);
  EXPECT_LT(r.eval.h.max, 0.35);
  EXPECT_GT(r.eval.epochs, 2100);  // the 4 Hz RTK epochs (measured 2178)
  ASSERT_TRUE(r.summary.updates.count("position"));
  // Rejected by the gate (measured 3; the 21 fixes while moving before the heading is known are
  // skipped, not rejected).
  const auto& rej = r.summary.updates.at("position").rejected;
  EXPECT_LT(rej.count("chi-square") ? rej.at("chi-square") : 0, 10);
  EXPECT_GT(r.summary.updates.at("position").applied, 2000);
  EXPECT_EQ(r.summary.epoch_failures.count("position reset to the fix after lc.max_rejections_before_reset rejections"), 0u);
}

TEST(DriveLcIns, FiveOutagesDriftLessThanKfGinsAndInsideTheSigma) {
  if (!have_drive()) GTEST_SKIP() << "shared data absent: " << shared_data(kPos);
  const DriveRun r = replay("drive_lc_outages", true);
  const OutageSummary& s = r.eval.outage_summary;
  ASSERT_EQ(s.per_mark.size(), 3u);
  for (const auto& m : s.per_mark)
    std::printf("%2.0f s into the outage: mean %.2f m, max %.2f m, mean sigma %.2f m, within 3 sigma %.0f %%\n", m.mark_s, m.mean_err_h,
                m.max_err_h, m.mean_sd_h, 100.0 * m.within_3sigma);
  EXPECT_EQ(s.found, 15);
  // Measured (10 / 20 / 30 s): mean 1.99 / 4.14 / 3.55 m, max 3.82 / 8.14 / 8.08 m, all within 3 sigma.
  // Target of the issue at 30 s: mean <= 9 m, max <= 13 m.
  EXPECT_LT(s.per_mark[0].max_err_h, 4.5);
  EXPECT_LT(s.per_mark[1].max_err_h, 9.5);
  EXPECT_LT(s.per_mark[2].mean_err_h, 4.5);
  EXPECT_LT(s.per_mark[2].max_err_h, 9.5);
  EXPECT_DOUBLE_EQ(s.within_3sigma, 1.0);
  // The sigma is not just huge: at 30 s it is about 10 m (KF-GINS reports 1.9 m with 45 m errors).
  EXPECT_LT(s.per_mark[2].mean_sd_h, 12.0);
}
