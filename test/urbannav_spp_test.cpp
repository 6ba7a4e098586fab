// SPP on the real UrbanNav TST file (u-blox F9P in the Hong Kong urban canyon, broadcast ephemeris
// only) with config/urbannav_tst_spp.yaml, scored against the SPAN-CPT truth. The reference is RTKLIB
// 2.4.3 b34 SPP with RAIM FDE on the same file (scripts/rtklib/urbannav_tst_spp.conf): 386 of 657
// epochs solved, 2D mean 5.85 m, 2D max 28.8 m. The bounds sit a little outside what the solver
// reaches (523 epochs, 4.88 m, 25.3 m) and are all better than RTKLIB.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "gilnav/core/config.hpp"
#include "gilnav/eval/evaluation.hpp"
#include "gilnav/io/trajectory.hpp"
#include "gilnav/pipeline/replay.hpp"
#include "gilnav/pipeline/run_config.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

constexpr int kRtklibEpochs = 386;
constexpr double kRtklibMean2dM = 5.85;
constexpr double kRtklibMax2dM = 28.8;

TEST(UrbanNavSpp, BeatsRtklibOnTheTstCanyon) {
  const std::string dir = std::string(GILNAV_SHARED_DATA) + "/urbannav-tst-2021-05-17";
  if (!std::filesystem::exists(dir + "/gnss/20210517.light-urban.tste.ublox.f9p.obs"))
    GTEST_SKIP() << "UrbanNav TST data not found under " << dir;
  Config cfg = Config::from_file(std::string(GILNAV_SOURCE_DIR) + "/config/urbannav_tst_spp.yaml");
  // The shipped file names the data relative to the repository root; make it independent of the cwd.
  cfg.set_override("input.obs=" + dir + "/gnss/20210517.light-urban.tste.ublox.f9p.obs");
  cfg.set_override("input.nav=[" + dir + "/gnss/hksc137c.nav]");
  const RunConfig rc = RunConfig::load(cfg);
  const auto out = test::temp_dir("urbannav_spp");
  const RunSummary sum = run_replay(rc, cfg.effective_yaml(), out.string());
  EXPECT_EQ(sum.epochs_read, 657);

  Truth truth;
  truth.trajectory = read_urbannav_truth(dir + "/ground_truth/UrbanNav_TST_GT_raw.txt");
  EvalOptions eo;
  eo.time_tolerance_s = 0.01;  // receiver epochs are 5 ms past the whole second of the truth
  const EvalResult r = evaluate(truth, read_trajectory_csv((out / "trajectory.csv").string()), eo);

  std::printf("UrbanNav TST SPP: %d of %d epochs solved, %d scored, 2D mean %.3f m, max %.3f m\n", sum.epochs_solved,
              sum.epochs_read, r.epochs, r.h.mean, r.h.max);
  EXPECT_EQ(r.epochs, sum.epochs_solved);  // every solution associates with a truth epoch
  EXPECT_GE(r.epochs, 500);
  EXPECT_LE(r.h.mean, 5.2);
  EXPECT_LE(r.h.max, 27.5);
  EXPECT_GT(r.epochs, kRtklibEpochs);
  EXPECT_LT(r.h.mean, kRtklibMean2dM);
  EXPECT_LT(r.h.max, kRtklibMax2dM);
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace gilnav
