// SPP on the first 66 epochs of the ESBC station day with a damaged broadcast file (issue 8): a GPS
// mean anomaly set to 0.0 (G02, toe 00:00: a plausible orbit radius, 30,000 km off along the orbit)
// and a Galileo inclination of 4294967296 rad (E01 I/NAV, toe 23:40 of the day before). Before the
// change not one of the 66 epochs was solved ("no convergence" at each) and no warning said why. The
// cut observation file and the damaged copy of the navigation file are written to a temporary folder
// from ../shared/data at test time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <vector>

#include "gilnav/core/config.hpp"
#include "gilnav/gnss/ephemeris.hpp"
#include "gilnav/io/rinex_nav.hpp"
#include "gilnav/io/text_file.hpp"
#include "gilnav/io/trajectory.hpp"
#include "gilnav/pipeline/replay.hpp"
#include "gilnav/pipeline/run_config.hpp"
#include "test_util.hpp"

using namespace gilnav;
using namespace gilnav::test;

namespace {

const Eigen::Vector3d kEsbc(3582104.7655, 532590.1789, 5232755.1393);
const std::string kObs = "esbc-2020-177/obs/ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz";
const std::string kNav = "esbc-2020-177/nav/ESBC00DNK_R_20201770000_01D_MN.rnx.gz";

bool have_esbc() {
  return std::filesystem::exists(shared_data(kObs)) && std::filesystem::exists(shared_data(kNav));
}

// The header and the first `epochs` epochs of the observation file.
std::string cut_obs(const std::filesystem::path& dir, int epochs) {
  TextFile in(shared_data(kObs));
  std::ofstream out(dir / "esbc_cut.rnx");
  std::string s;
  int n = 0;
  while (in.getline(s)) {
    if (!s.empty() && s[0] == '>' && ++n > epochs) break;
    out << s << '\n';
  }
  return (dir / "esbc_cut.rnx").string();
}

// The navigation file with two fields replaced; *m0_line, *i0_line: their lines (1-based).
std::string damaged_nav(const std::filesystem::path& dir, int* m0_line, int* i0_line) {
  TextFile in(shared_data(kNav));
  std::vector<std::string> lines;
  std::string s;
  while (in.getline(s)) lines.push_back(s);
  const auto set = [&](size_t i, int field, const char* text) { lines[i].replace(4 + 19 * static_cast<size_t>(field), 19, text); };
  for (size_t i = 0; i + 7 < lines.size(); ++i) {
    if (lines[i].rfind("G02 2020 06 25 00 00 00", 0) == 0) {
      set(i + 1, 3, " 0.000000000000e+00");  // BROADCAST ORBIT 1: M0
      *m0_line = static_cast<int>(i + 2);
    }
    // The I/NAV record (data sources 517) of E01 at 23:40.
    if (lines[i].rfind("E01 2020 06 24 23 40 00", 0) == 0 && lines[i + 5].find("5.170000000000e+02") != std::string::npos) {
      set(i + 4, 0, " 4.294967296000e+09");  // BROADCAST ORBIT 4: i0
      *i0_line = static_cast<int>(i + 5);
    }
  }
  std::ofstream out(dir / "esbc_damaged.rnx");
  for (const auto& l : lines) out << l << '\n';
  return (dir / "esbc_damaged.rnx").string();
}

RunSummary replay(const std::string& obs, const std::string& nav, const std::filesystem::path& out) {
  Config cfg = Config::from_file(std::string(GILNAV_SOURCE_DIR) + "/config/esbc_spp.yaml");
  cfg.set_override("input.obs=" + obs);
  cfg.set_override("input.nav=[" + nav + "]");
  const RunConfig rc = RunConfig::load(cfg);
  return run_replay(rc, cfg.effective_yaml(), out.string());
}

double max_error_3d(const std::filesystem::path& out) {
  double worst = 0.0;
  for (const TrajectoryEpoch& s : read_trajectory((out / "trajectory.csv").string()).epochs)
    worst = std::max(worst, (s.p_ecef - kEsbc).norm());
  return worst;
}

bool has(const std::vector<std::string>& w, const std::string& needle) {
  return std::any_of(w.begin(), w.end(), [&](const std::string& x) { return x.find(needle) != std::string::npos; });
}

}  // namespace

TEST(EsbcDamagedNav, OneBadRecordNeverCostsTheEpoch) {
  if (!have_esbc()) GTEST_SKIP() << "shared data absent: " << shared_data("esbc-2020-177");
  const auto dir = temp_dir("esbc_damaged_nav");
  const std::string obs = cut_obs(dir, 66);
  int m0_line = 0, i0_line = 0;
  const std::string nav = damaged_nav(dir, &m0_line, &i0_line);
  ASSERT_GT(m0_line, 0);
  ASSERT_GT(i0_line, 0);

  const RunSummary clean = replay(obs, shared_data(kNav), dir / "clean");
  const RunSummary bad = replay(obs, nav, dir / "damaged");
  EXPECT_EQ(clean.epochs_read, 66);
  EXPECT_EQ(clean.epochs_solved, 66);
  EXPECT_EQ(bad.epochs_solved, 66);
  // Both records are named with file:line: the inclination by the reader's range check, the mean
  // anomaly by the comparison with G02's neighbouring records.
  EXPECT_TRUE(has(bad.warnings, nav + ":" + std::to_string(i0_line) + ": E01 record at line " +
                                    std::to_string(i0_line - 4) + " skipped: i0 [rad]"));
  EXPECT_TRUE(has(bad.warnings, nav + ":" + std::to_string(m0_line - 1) +
                                    ": G02 record (toe 2020-06-25 00:00:00) removed: 2 of its 2 neighbouring records"));
  EXPECT_EQ(bad.warnings_total, clean.warnings_total + 2);
  // Without G02 and with E01's F/NAV record the solutions stay as good as the clean ones.
  const double e_clean = max_error_3d(dir / "clean"), e_bad = max_error_3d(dir / "damaged");
  std::printf("ESBC SPP over 66 epochs, max 3D error: clean nav %.3f m, damaged nav %.3f m\n", e_clean, e_bad);
  EXPECT_LT(e_clean, 1.45);  // measured 1.267 m with either file
  EXPECT_LT(e_bad, 1.45);
  std::filesystem::remove_all(dir);
}

// The whole clean ESBC file passes the reader's range checks and the store's screening untouched.
TEST(EsbcDamagedNav, CleanFileLosesNoRecord) {
  if (!have_esbc()) GTEST_SKIP() << "shared data absent: " << shared_data("esbc-2020-177");
  const RinexNavData d = read_rinex_nav(shared_data(kNav));
  EXPECT_EQ(d.records_skipped, 0);
  EXPECT_TRUE(d.warnings.empty());
  EphemerisStore store;
  store.add(d);
  EXPECT_EQ(store.size(), d.kepler.size() + d.glonass.size());
  // Its only store warnings are the Galileo test satellites E14 and E18, unhealthy all day.
  ASSERT_EQ(store.warnings().size(), 2u);
  EXPECT_NE(store.warnings()[0].find(": E14: 42 of 42 records are marked unhealthy"), std::string::npos)
      << store.warnings()[0];
  EXPECT_NE(store.warnings()[1].find(": E18: 38 of 38 records are marked unhealthy"), std::string::npos)
      << store.warnings()[1];
}
