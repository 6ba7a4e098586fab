// `gilnav eval` as a user meets it on other tools' files and on bad input: exit status, messages on
// stderr, nothing non-finite on stdout.
#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>

#include "gilnav/core/frames.hpp"
#include "gilnav/io/trajectory.hpp"
#include "test_util.hpp"

using namespace gilnav;
using namespace gilnav::test;

namespace {

const std::string kCli = GILNAV_CLI;
const Geodetic kStart{55.4853 * kDegToRad, 8.4577 * kDegToRad, 60.0};

// A drive of n epochs at 1 Hz as the contract's five required columns; with d_enu, each position is
// moved by that ENU offset in its own local frame.
std::string five_column_csv(int n, const Eigen::Vector3d& d_enu = Eigen::Vector3d::Zero()) {
  std::string s = "week,tow,x_ecef,y_ecef,z_ecef\n";
  const Eigen::Vector3d o = ecef_from_geodetic(kStart);
  const Eigen::Matrix3d R0 = R_enu_ecef(kStart.lat, kStart.lon).transpose();
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d p = o + R0 * Eigen::Vector3d(8.0 * i, 3.0 * i, 0.05 * i);
    const Geodetic g = geodetic_from_ecef(p);
    p += R_enu_ecef(g.lat, g.lon).transpose() * d_enu;
    char buf[128];
    std::snprintf(buf, sizeof buf, "2111,%.1f,%.4f,%.4f,%.4f\n", 345600.0 + i, p.x(), p.y(), p.z());
    s += buf;
  }
  return s;
}

bool has_non_finite_text(const std::string& s) {
  return s.find("nan") != std::string::npos || s.find("inf") != std::string::npos || s.find("null") != std::string::npos;
}

}  // namespace

// The case: a 5-column CSV pair (what evo and other tools write) with a known offset.
TEST(EvalCli, FiveColumnCsvPairReproducesAKnownOffset) {
  const auto d = temp_dir("evalcli_five");
  const std::string truth = write_file(d / "truth.csv", five_column_csv(120));
  const std::string est = write_file(d / "est.csv", five_column_csv(120, Eigen::Vector3d(0.30, -0.20, 0.50)));
  const RunResult r = run(kCli + " eval --truth " + truth + " --est " + est + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["epochs"], 120);
  EXPECT_EQ(j["no_solution_epochs"], 0);
  EXPECT_NEAR(j["mean_enu"][0].get<double>(), 0.30, 1e-3);
  EXPECT_NEAR(j["mean_enu"][1].get<double>(), -0.20, 1e-3);
  EXPECT_NEAR(j["mean_enu"][2].get<double>(), 0.50, 1e-3);
  EXPECT_NEAR(j["rms_2d"].get<double>(), std::hypot(0.30, 0.20), 1e-3);
  EXPECT_NEAR(j["max_enu"][2].get<double>(), 0.50, 1e-3);
  // The same estimate as the project's TUM (no status either) scores the same.
  const std::string tum = (d / "est.tum").string();
  write_trajectory_tum(tum, read_trajectory(est));
  const RunResult rt = run(kCli + " eval --truth " + truth + " --est " + tum + " --json");
  ASSERT_EQ(rt.status, 0) << rt.out;
  EXPECT_NEAR(nlohmann::json::parse(rt.out)["mean_enu"][2].get<double>(), 0.50, 1e-3);
}

TEST(EvalCli, EpochsDroppedForTheirStatusAreCountedInTheMessage) {
  const auto d = temp_dir("evalcli_status");
  const std::string truth = write_file(d / "truth.csv", five_column_csv(3));
  const std::string est = write_file(d / "est.csv",
                                     "week,tow,x_ecef,y_ecef,z_ecef,status\n"
                                     "2111,345600.0,3582104.7,532590.1,5232755.1,0\n"
                                     "2111,345601.0,3582104.7,532590.1,5232755.1,0\n");
  const RunResult r = run(kCli + " eval --truth " + truth + " --est " + est);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("2 of its 2 epochs in the window have status 0 (no solution)"), std::string::npos) << r.out;
}

TEST(EvalCli, HeaderlessUrbanNavTruthReads) {
  const std::string p = shared_data("urbannav-tst-2021-05-17/ground_truth/UrbanNav_TST_GT_raw.txt");
  if (!std::filesystem::exists(p)) GTEST_SKIP() << "shared data absent: " << p;
  const auto d = temp_dir("evalcli_urbannav");
  std::string text = read_file(p);
  for (int i = 0; i < 2; ++i) text.erase(0, text.find('\n') + 1);
  const std::string bare = write_file(d / "UrbanNav_GT_no_header.txt", text);
  // The headerless truth against the original (with header) as the estimate: zero error, every epoch.
  for (const std::string fmt : {" --truth-format urbannav", ""}) {
    const RunResult r = run(kCli + " eval --truth " + bare + fmt + " --est " + p + " --json");
    ASSERT_EQ(r.status, 0) << fmt << ": " << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["epochs"], 787) << fmt;
    EXPECT_LT(j["max_3d"].get<double>(), 1e-6) << fmt;
  }
}

TEST(EvalCli, UnknownFormatNamesTheRealOptions) {
  const auto d = temp_dir("evalcli_fmt");
  const std::string good = write_file(d / "good.csv", five_column_csv(3));
  const std::string odd = write_file(d / "odd.txt", "1 2 3 4\n");
  const RunResult r = run(kCli + " eval --truth " + good + " --est " + odd);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("odd.txt:1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--est-format"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--truth-format"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("with --format"), std::string::npos) << r.out;
}

// Huge, infinite or NaN numbers: exit 1 with file:line, nothing printed on stdout.
TEST(EvalCli, NonFiniteOrHugeValuesFailNamingFileAndLine) {
  const auto d = temp_dir("evalcli_range");
  const std::string good = write_file(d / "good.csv", five_column_csv(3));
  const std::string hdr = "week,tow,x_ecef,y_ecef,z_ecef\n";
  struct Case {
    std::string name, text, expect;
  };
  const Case cases[] = {
      {"huge.csv", hdr + "2111,345600.0,1e308,532590.1,5232755.1\n", "huge.csv:2"},
      {"nan.csv", hdr + "2111,345600.0,3582104.7,nan,5232755.1\n", "nan.csv:2"},
      {"inf.csv", hdr + "2111,345600.0,3582104.7,532590.1,-inf\n", "inf.csv:2"},
      {"stamp.tum", "# origin_ecef 3582104.7 532590.1 5232755.1\n1e20 0 0 0 0 0 0 1\n", "stamp.tum:2"},
      {"gpstime.txt", "1621218775.00 2158 1e20 22 18 04.3 114 10 44.6 3.4 0 0 0 0 0 0 -1.7 0.4 -132.5 2\n", "gpstime.txt:1"},
  };
  for (const auto& c : cases) {
    const std::string p = write_file(d / c.name, c.text);
    for (const std::string& cmd : {kCli + " eval --truth " + good + " --est " + p + " --json",
                                   kCli + " eval --truth " + p + " --est " + good + " --json"}) {
      const RunResult r = run("( " + cmd + " 2>/dev/null )");  // stdout only
      const RunResult e = run(cmd);
      EXPECT_EQ(r.status, 1) << c.name << ": " << e.out;
      EXPECT_EQ(e.status, 1) << c.name << ": " << e.out;
      EXPECT_EQ(r.out, "") << c.name;
      EXPECT_NE(e.out.find(c.expect), std::string::npos) << c.name << ": " << e.out;
    }
  }
  const RunResult x = run(kCli + " eval --truth-xyz 1e308,0,0 --est " + good + " --json");
  EXPECT_EQ(x.status, 1) << x.out;
  EXPECT_NE(x.out.find("--truth-xyz"), std::string::npos) << x.out;
  EXPECT_FALSE(has_non_finite_text(x.out)) << x.out;
}

TEST(EvalCli, CutOffPosLineIsAWarning) {
  const auto d = temp_dir("evalcli_pos");
  const std::string pos = write_file(
      d / "cut.pos",
      "%  GPST              x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)   sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio\n"
      "2111 345600.000   3582105.1420    532590.2571   5232754.6545   6  16   1.4902   0.9221   2.1591  -0.2416   0.4744   1.1063   0.00    0.0\n"
      "2111 345630.000   3582105.1052    532590.2380   5232754.7387   6  16   1.0658   0.64");
  const RunResult r = run(kCli + " eval --truth-xyz 3582104.7655,532590.1789,5232755.1393 --est " + pos + " --json");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("warning: " + pos + ":3: 1 solution line with fewer than the header's 15 fields"), std::string::npos) << r.out;
}

// A full disk: --errors-out, and stdout itself, are errors naming the file and the system's reason.
TEST(EvalCli, FullDiskIsANonZeroExit) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const auto d = temp_dir("evalcli_full");
  const std::string truth = write_file(d / "truth.csv", five_column_csv(10));
  const std::string reason = std::strerror(ENOSPC);
  const std::string base = kCli + " eval --truth " + truth + " --est " + truth;
  const RunResult e = run(base + " --errors-out /dev/full");
  EXPECT_EQ(e.status, 1) << e.out;
  EXPECT_NE(e.out.find("'/dev/full' (" + reason + ")"), std::string::npos) << e.out;
  for (const std::string& mode : {std::string(""), std::string(" --json")}) {
    const RunResult s = run("( " + base + mode + " > /dev/full )");
    EXPECT_EQ(s.status, 1) << mode << ": " << s.out;
    EXPECT_NE(s.out.find("cannot write to standard output (" + reason + ")"), std::string::npos) << mode << ": " << s.out;
  }
  EXPECT_EQ(run(base + " > /dev/null").status, 0);
}

// --outage / --outage-marks: a known constant offset is found at every mark of every window; bad windows
// and bad marks are errors naming the option.
TEST(EvalCli, OutageWindowsAndBadMarks) {
  const auto d = temp_dir("evalcli_outage");
  const std::string truth = write_file(d / "truth.csv", five_column_csv(120));
  const std::string est = write_file(d / "est.csv", five_column_csv(120, Eigen::Vector3d(0.30, -0.40, 0.0)));
  const std::string base = kCli + " eval --truth " + truth + " --est " + est;
  const RunResult r = run(base + " --outage 345610:345640 --outage 345650:345680 --outage-marks 5,30 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["outages"].size(), 2u);
  EXPECT_NEAR(j["outages"][1]["start_tow"].get<double>(), 345650.0, 1e-9);
  EXPECT_NEAR(j["outages"][1]["marks"][0]["tow"].get<double>(), 345655.0, 1e-9);
  EXPECT_NEAR(j["outages"][0]["marks"][1]["tow"].get<double>(), 345640.0, 1e-9);
  ASSERT_EQ(j["outage_summary"]["per_mark"].size(), 2u);
  EXPECT_NEAR(j["outage_summary"]["per_mark"][1]["mean_err_h"].get<double>(), 0.5, 1e-3);
  EXPECT_EQ(j["outage_summary"]["per_mark"][1]["windows"], 2);
  EXPECT_TRUE(j["outage_summary"]["within_3sigma"].is_null());  // a 5-column CSV has no sigmas
  EXPECT_EQ(j["nees_epochs"], 0);
  const RunResult dflt = run(base + " --outage 345610:345640");
  ASSERT_EQ(dflt.status, 0) << dflt.out;
  EXPECT_NE(dflt.out.find("345610.0:345640.0"), std::string::npos) << dflt.out;
  EXPECT_NE(dflt.out.find("30 s"), std::string::npos) << dflt.out;

  struct Case {
    std::string args, expect;
  };
  const Case bad[] = {
      {" --outage 345640:345610", "--outage"},
      {" --outage 345610-345640", "--outage"},
      {" --outage 345610:345640 --outage-marks 10,31", "--outage-marks"},
      {" --outage 345610:345640 --outage-marks 10,-5", "--outage-marks"},
      {" --outage 345610:345640 --outage-marks 10,abc", "--outage-marks"},
  };
  for (const auto& c : bad) {
    const RunResult e = run(base + c.args);
    EXPECT_NE(e.status, 0) << c.args << ": " << e.out;
    EXPECT_NE(e.out.find(c.expect), std::string::npos) << c.args << ": " << e.out;
  }
}
