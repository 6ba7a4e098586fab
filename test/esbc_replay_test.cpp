// End-to-end GNSS replays on the real ESBC station day (../shared/data/esbc-2020-177), scored like the
// RTKLIB baseline of its SOURCE.md (window 00:30-23:45 GPST): regression bounds just outside today's
// figures (all of them tighter than RTKLIB's), plus degradation on damaged input.
#include <gtest/gtest.h>

#include <cstdio>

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

const Eigen::Vector3d kEsbc(3582104.7655, 532590.1789, 5232755.1393);

bool have_esbc() { return std::filesystem::exists(shared_data("esbc-2020-177/obs")); }

EvalResult replay_and_score(const std::string& config, const std::string& name, std::vector<std::string> sets = {}) {
  // The shipped configurations read ../shared/data relative to the repository root.
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(GILNAV_SOURCE_DIR);
  Config cfg = Config::from_file(config);
  for (const auto& s : sets) cfg.set_override(s);
  const RunConfig rc = RunConfig::load(cfg);
  const auto out = temp_dir(name);
  run_replay(rc, cfg.effective_yaml(), out.string());
  std::filesystem::current_path(cwd);
  Truth truth;
  truth.static_p_ecef = kEsbc;
  EvalOptions o;
  o.to = GpsTime::from_week_tow(2111, 431100.0);
  o.skip_s = 1800.0;
  return evaluate(truth, read_trajectory((out / "trajectory.csv").string()), o);
}

void print_figures(const char* what, const EvalResult& r) {
  const auto conv = [&](size_t i) { return r.convergence.size() > i && r.convergence[i].time_s ? *r.convergence[i].time_s : -1.0; };
  std::printf("ESBC %s: %d epochs, RMS E/N/U %.4f / %.4f / %.4f m, max H %.4f m, H < 0.2 m after %.0f s, H < 0.1 m "
              "after %.0f s\n", what, r.epochs, r.rmse_enu.x(), r.rmse_enu.y(), r.rmse_enu.z(), r.h.max, conv(0), conv(1));
}

}  // namespace

// Measured on this checkout (gilnav replay --config config/esbc_*.yaml, then gilnav eval --truth-xyz ESBC
// --to 431100 --skip 1800): every bound sits 10-15 % (convergence: one or two 30 s epochs) outside today's
// figure, all of them tighter than RTKLIB 2.4.3's on the same files (quoted for each mode).
TEST(EsbcReplay, PppKinematicBeatsRtklib) {
  if (!have_esbc()) GTEST_SKIP() << "shared data absent: " << shared_data("esbc-2020-177");
  const EvalResult r = replay_and_score("config/esbc_ppp_kinematic.yaml", "ppk");
  print_figures("PPP kinematic", r);
  EXPECT_EQ(r.epochs, 2791);
  // Today: RMS E/N/U 9.4 / 9.7 / 22.2 mm, max H 70.9 mm, H < 0.2 m after 30 s, H < 0.1 m after 17 min.
  // RTKLIB: 0.012 / 0.011 / 0.026 m, max H 0.082 m, H < 0.2 m after 6.5 min, H < 0.1 m after 23.5 min.
  EXPECT_LT(r.rmse_enu.x(), 0.0105);
  EXPECT_LT(r.rmse_enu.y(), 0.0107);
  EXPECT_LT(r.rmse_enu.z(), 0.0245);
  EXPECT_LT(r.h.max, 0.080);
  ASSERT_TRUE(r.convergence[0].time_s.has_value());
  ASSERT_TRUE(r.convergence[1].time_s.has_value());
  EXPECT_LE(*r.convergence[0].time_s, 60.0);
  EXPECT_LE(*r.convergence[1].time_s, 1140.0);
}

TEST(EsbcReplay, PppStaticBeatsRtklib) {
  if (!have_esbc()) GTEST_SKIP() << "shared data absent: " << shared_data("esbc-2020-177");
  const EvalResult r = replay_and_score("config/esbc_ppp_static.yaml", "pps");
  print_figures("PPP static", r);
  EXPECT_EQ(r.epochs, 2791);
  // Today: RMS E/N/U 6.1 / 2.4 / 7.4 mm, max H 61.5 mm, H < 0.2 m after 30 s, H < 0.1 m after 11 min.
  // RTKLIB: 0.0079 / 0.0076 / 0.0176 m, H < 0.2 m after 5.5 min, H < 0.1 m after 12.5 min.
  EXPECT_LT(r.rmse_enu.x(), 0.0068);
  EXPECT_LT(r.rmse_enu.y(), 0.0027);
  EXPECT_LT(r.rmse_enu.z(), 0.0082);
  EXPECT_LT(r.h.max, 0.070);
  ASSERT_TRUE(r.convergence[0].time_s.has_value());
  ASSERT_TRUE(r.convergence[1].time_s.has_value());
  EXPECT_LE(*r.convergence[0].time_s, 60.0);
  EXPECT_LE(*r.convergence[1].time_s, 720.0);
}

TEST(EsbcReplay, SppBeatsRtklib) {
  if (!have_esbc()) GTEST_SKIP() << "shared data absent: " << shared_data("esbc-2020-177");
  const EvalResult r = replay_and_score("config/esbc_spp.yaml", "spp");
  print_figures("SPP", r);
  EXPECT_EQ(r.epochs, 2791);
  // Today: RMS E/N/U 0.357 / 0.501 / 0.679 m, max H 2.39 m. RTKLIB SPP G+E: 0.363 / 0.854 / 1.110 m.
  EXPECT_LT(r.rmse_enu.x(), 0.40);
  EXPECT_LT(r.rmse_enu.y(), 0.56);
  EXPECT_LT(r.rmse_enu.z(), 0.76);
  EXPECT_LT(r.h.max, 2.7);
}

TEST(EsbcReplay, TruncatedObservationsAndMissingProductsDegrade) {
  if (!have_esbc()) GTEST_SKIP() << "shared data absent: " << shared_data("esbc-2020-177");
  // Observation file cut in the middle of an epoch (plain text, 3 MB of 33 MB), and a run that asks
  // for BeiDou, which the precise products do not have.
  const auto d = temp_dir("esbc_trunc");
  const std::string cut = (d / "cut.rnx").string();
  // Decompressed whole and then cut (a pipe into head would hide zcat's exit status).
  const RunResult unzip = run("zcat " + shared_data("esbc-2020-177/obs/ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz") + " > " + cut);
  ASSERT_EQ(unzip.status, 0) << unzip.out;
  ASSERT_GT(std::filesystem::file_size(cut), 3000000u);
  std::filesystem::resize_file(cut, 3000000);
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(GILNAV_SOURCE_DIR);
  Config cfg = Config::from_file("config/esbc_ppp_kinematic.yaml");
  cfg.set_override("input.obs=" + cut);
  cfg.set_override("ppp.systems=[G, E, C]");
  const RunConfig rc = RunConfig::load(cfg);
  const RunSummary s = run_replay(rc, cfg.effective_yaml(), (d / "out").string());
  std::filesystem::current_path(cwd);
  std::printf("ESBC cut at 3 MB: %d epochs read, %d solved, %d warnings\n", s.epochs_read, s.epochs_solved, s.warnings_total);
  // Measured: 260 epochs read (the 3 MB cut is deterministic), 259 solved, 25 warnings.
  EXPECT_EQ(s.epochs_read, 260);
  EXPECT_GT(s.epochs_solved, 200);  // everything before the cut
  EXPECT_GE(s.epochs_solved, s.epochs_read - 1);  // the epoch cut in half may lack satellites
  bool truncation = false, missing = false;
  for (const auto& w : s.warnings) {
    truncation = truncation || (w.find("cut.rnx") != std::string::npos && w.find("trunc") != std::string::npos);
    missing = missing || (w.find("C") == 0 && w.find("not in the precise orbit/clock products") != std::string::npos);
  }
  EXPECT_TRUE(truncation) << "no truncation warning";
  EXPECT_TRUE(missing) << "no missing-product warning for BeiDou";
  EXPECT_GT(s.rejections.at("no precise orbit/clock"), 0);
  const auto j = nlohmann::json::parse(read_file(d / "out" / "summary.json"));
  EXPECT_EQ(j["epochs_solved"], s.epochs_solved);
  EXPECT_TRUE(j.contains("rejections"));
  EXPECT_TRUE(std::filesystem::exists(d / "out" / "trajectory.csv"));
  EXPECT_TRUE(std::filesystem::exists(d / "out" / "config_used.yaml"));
}
