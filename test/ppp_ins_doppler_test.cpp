// The Doppler update in ppp_ins (InsEstimator with doppler.enabled, filter/doppler_updater.hpp) on a
// short simulated hk_canyon drive through `gilnav replay`: applied at the GNSS epochs, its statistics
// in summary.json under updates.doppler, the velocity better than without it (the update's point), the
// trajectory finite.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "gilnav/eval/evaluation.hpp"
#include "gilnav/io/trajectory.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

namespace fs = std::filesystem;

const fs::path& drive_dir() {
  static const fs::path dir = [] {
    const fs::path d = test::temp_dir("ppp_ins_doppler_drive");
    const auto r = test::run("'" + std::string(GILNAV_CLI) + "' sim --scenario hk_canyon --seed 3 --set lidar.enabled=false " +
                             "--set scenario.duration_s=150 --out '" + d.string() + "'");
    EXPECT_EQ(r.status, 0) << r.out;
    return d;
  }();
  return dir;
}

struct ReplayRun {
  nlohmann::json summary;
  EvalResult eval;
};

ReplayRun replay(const std::string& name, const std::string& sets) {
  const fs::path out = test::temp_dir(name);
  const auto r = test::run("'" + std::string(GILNAV_CLI) + "' replay --dataset '" + drive_dir().string() + "' --mode ppp_ins --out '" +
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

}  // namespace
}  // namespace gilnav
