// The Doppler update in ppp_ins (InsEstimator with doppler.enabled, filter/doppler_updater.hpp) on a
// short simulated hk_canyon drive through `gilnav replay`: applied at the GNSS epochs, its statistics
// in summary.json under updates.doppler, the velocity better than without it (the update's point), the
// trajectory finite; after a restart of the filter (an IMU gap) the update starts again.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <nlohmann/json.hpp>

#include "gilnav/eval/evaluation.hpp"
#include "gilnav/filter/ekf_state.hpp"
#include "gilnav/io/trajectory.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

namespace fs = std::filesystem;

const fs::path& drive_dir() {
  static const fs::path dir = test::simulated_dataset("ppp_ins_doppler_drive", "hk_canyon", 3, 150, "--set lidar.enabled=false");
  return dir;
}

struct ReplayRun {
  nlohmann::json summary;
  EvalResult eval;
};

ReplayRun replay(const std::string& name, const std::string& sets, const fs::path& dataset = drive_dir()) {
  const fs::path out = test::temp_dir(name);
  const auto r = test::run("'" + std::string(GILNAV_CLI) + "' replay --dataset '" + dataset.string() + "' --mode ppp_ins --out '" +
                           out.string() + "' " + sets);
  EXPECT_EQ(r.status, 0) << r.out;
  ReplayRun run;
  run.summary = nlohmann::json::parse(test::read_file(out / "summary.json"));
  Truth truth;
  truth.trajectory = read_trajectory((drive_dir() / "truth.csv").string());
  EvalOptions o;
  o.skip_s = 30.0;
  run.eval = evaluate(truth, read_trajectory((out / "trajectory.csv").string()), o);
  return run;
}

TEST(PppInsDoppler, AppliedAtTheGnssEpochsAndReportedInTheSummary) {
  const ReplayRun off = replay("ppp_ins_doppler_off", "");
  const ReplayRun on = replay("ppp_ins_doppler_on", "--set doppler.enabled=true");
  EXPECT_FALSE(off.summary["updates"].contains("doppler"));
  ASSERT_TRUE(on.summary["updates"].contains("doppler")) << on.summary["updates"].dump();
  const auto& d = on.summary["updates"]["doppler"];
  const int ppp = on.summary["updates"]["ppp"]["applied"].get<int>();
  const int applied = d["applied"].get<int>();
  // Every epoch the PPP update took also had Doppler rows (the simulator writes D1 for G and E; measured
  // 145 against 142: also the epochs where the PPP had nothing usable).
  EXPECT_GE(applied, ppp);
  EXPECT_GT(applied, 100);
  // NIS per dof: the default 0.1 m/s zenith sigma against the simulator's 0.05 Hz (~1 cm/s) Doppler
  // noise makes it small, but not zero (a row model that ignored the velocity would put it near 1e3).
  const double nis = d["nis_mean_per_dof"].get<double>();
  EXPECT_GT(nis, 1e-4);
  EXPECT_LT(nis, 0.1);
  std::printf("doppler applied %d (ppp %d), NIS/dof %.4f; velocity RMSE E/N/U off %.4f %.4f %.4f, on %.4f %.4f %.4f m/s; "
              "position RMSE off %.2f %.2f %.2f, on %.2f %.2f %.2f m\n",
              applied, ppp, nis, off.eval.vel_rmse_enu.x(), off.eval.vel_rmse_enu.y(), off.eval.vel_rmse_enu.z(), on.eval.vel_rmse_enu.x(),
              on.eval.vel_rmse_enu.y(), on.eval.vel_rmse_enu.z(), off.eval.rmse_enu.x(), off.eval.rmse_enu.y(), off.eval.rmse_enu.z(),
              on.eval.rmse_enu.x(), on.eval.rmse_enu.y(), on.eval.rmse_enu.z());
  ASSERT_GT(on.eval.epochs, 0);
  EXPECT_TRUE(on.eval.rmse_enu.allFinite() && on.eval.vel_rmse_enu.allFinite());
  EXPECT_EQ(on.eval.epochs, off.eval.epochs);
    // Measured (seed 3, 150 s, skip 30 s): 3D velocity RMSE 0.088 -> 0.057 m/s (east 0.083 -> 0.048). The
  // position is not asserted: here (as on the 600 s hk_canyon / difficult drives, east RMSE 4.67 ->
  // 5.34 m) it gets worse, which is why doppler.enabled stays false by default.
  EXPECT_LT(on.eval.vel_rmse_enu.norm(), off.eval.vel_rmse_enu.norm() * 0.75);
}

TEST(PppInsDoppler, ResumesAfterARestartOfTheFilter) {
  // The drive with 2 s of IMU records cut out at 80 s (longer than filter.max_imu_dt_s): the filter
  // restarts (the state, and with it the drift block, cleared), aligns again, and the Doppler update
  // starts its drift again instead of finding the block missing.
  const fs::path d = test::temp_dir("ppp_ins_doppler_gap");
  fs::copy(drive_dir(), d, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  std::ifstream in(drive_dir() / "imu.csv");
  std::ofstream out(d / "imu.csv");
  std::string line;
  int cut = 0;
  double tow0 = -1.0;
  while (std::getline(in, line)) {
    const auto c = line.find(',');
    if (line.empty() || line[0] == '#' || line[0] == 'w' || c == std::string::npos) {
      out << line << "\n";
      continue;
    }
    const double tow = std::stod(line.substr(c + 1));
    if (tow0 < 0.0) tow0 = tow;
    if (tow - tow0 > 80.0 && tow - tow0 <= 82.0) {
      ++cut;
      continue;
    }
    out << line << "\n";
  }
  out.close();
  ASSERT_GT(cut, 100);
  const ReplayRun r = replay("ppp_ins_doppler_gap_out", "--set doppler.enabled=true", d);
  bool restarted = false;
  for (const auto& kv : r.summary["epoch_failures"].items()) restarted |= kv.key().find("filter restarted") != std::string::npos;
  EXPECT_TRUE(restarted) << r.summary["epoch_failures"].dump();
  const auto& dop = r.summary["updates"]["doppler"];
  EXPECT_FALSE(dop["rejected"].contains(update_outcome_name(UpdateOutcome::RejectedMissingBlock))) << dop.dump();
  const int ppp = r.summary["updates"]["ppp"]["applied"].get<int>();
  EXPECT_GE(dop["applied"].get<int>(), ppp);
  EXPECT_GT(ppp, 100);  // also after the restart (150 s of 1 Hz epochs, 2 s cut, a few to align again)
  std::printf("with the gap: doppler applied %d, ppp %d; velocity RMSE %.4f m/s\n", dop["applied"].get<int>(), ppp,
              r.eval.vel_rmse_enu.norm());
  EXPECT_TRUE(r.eval.rmse_enu.allFinite() && r.eval.vel_rmse_enu.allFinite());
}

}  // namespace
}  // namespace gilnav
