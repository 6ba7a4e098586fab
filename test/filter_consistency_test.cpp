// Filter consistency on a simulated drive (a seed the weights were not calibrated on): the position
// NEES of ppp_kinematic and ppp_ins through `gilnav replay` + evaluate(), with the default
// time-correlation inflation of the PPP variances (ppp.code_correlation_time_s /
// ppp.phase_correlation_time_s, gnss/ppp_observations.hpp) and with white-noise weights. Calibrated on
// partly_blocked seeds 1-3 (600 s); this is seed 4, 300 s.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "gilnav/eval/evaluation.hpp"
#include "gilnav/io/trajectory.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

namespace fs = std::filesystem;

const fs::path& drive_dir() {
  static const fs::path dir = test::simulated_dataset("consistency_partly_blocked", "partly_blocked", 4, 300, "--set lidar.enabled=false");
  return dir;
}

EvalResult replay(const std::string& name, const std::string& mode, const std::string& sets) {
  const fs::path out = test::temp_dir(name);
  const auto r = test::run("'" + std::string(GILNAV_CLI) + "' replay --dataset '" + drive_dir().string() + "' --mode " + mode +
                           " --out '" + out.string() + "' " + sets);
  EXPECT_EQ(r.status, 0) << r.out;
  Truth truth;
  truth.trajectory = read_trajectory((drive_dir() / "truth.csv").string());
  EvalOptions o;
  o.skip_s = 30.0;
  return evaluate(truth, read_trajectory((out / "trajectory.csv").string()), o);
}

const char* kWhite = "--set ppp.code_correlation_time_s=0 --set ppp.phase_correlation_time_s=0";

void report(const char* what, const EvalResult& r) {
  std::printf("%-22s RMSE E/N/U %.2f %.2f %.2f m, NEES mean %.2f, inside 95 %% %.1f %% (%d epochs)\n", what, r.rmse_enu.x(),
              r.rmse_enu.y(), r.rmse_enu.z(), r.nees_pos.mean, 100.0 * r.nees_pos.inside_95, r.nees_pos.epochs);
}

TEST(FilterConsistency, PppInsSigmasCoverTheErrorOnAnUncalibratedSeed) {
  const EvalResult d = replay("consistency_ppp_ins", "ppp_ins", "");
  const EvalResult w = replay("consistency_ppp_ins_white", "ppp_ins", kWhite);
  report("ppp_ins default", d);
  report("ppp_ins white", w);
  ASSERT_GT(d.nees_pos.epochs, 50000);
  // Measured: default NEES 4.75 with 86.1 % inside; white weights 28.4 with 21.4 % (sigmas 3x small).
  EXPECT_LT(d.nees_pos.mean, 6.0);
  EXPECT_GT(d.nees_pos.inside_95, 0.80);
  EXPECT_GT(w.nees_pos.mean, 3.0 * d.nees_pos.mean);
  // And not bought with accuracy: horizontal RMSE 0.19/0.28 m against 0.27/0.42 m with white weights.
  EXPECT_LT(d.rmse_enu.head<2>().norm(), 0.40);
  EXPECT_LT(d.rmse_enu.head<2>().norm(), w.rmse_enu.head<2>().norm());
}

TEST(FilterConsistency, PppKinematicSigmasWithTheCorrelationInflation) {
  const EvalResult d = replay("consistency_ppk", "ppp_kinematic", "");
  const EvalResult w = replay("consistency_ppk_white", "ppp_kinematic", kWhite);
  report("ppp_kinematic default", d);
  report("ppp_kinematic white", w);
  ASSERT_GT(d.nees_pos.epochs, 250);
  // Measured: default NEES 6.66 with 63.5 % inside (still overconfident: the NLOS code biases of the
  // blocked stretches are not white either); white weights 25.1 with 15.5 %.
  EXPECT_LT(d.nees_pos.mean, 8.5);
  EXPECT_GT(d.nees_pos.inside_95, 0.55);
  EXPECT_GT(w.nees_pos.mean, 3.0 * d.nees_pos.mean);
}

}  // namespace
}  // namespace gilnav
