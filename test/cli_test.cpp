// The command line as a user meets it: exit status and messages on bad input, and `gilnav eval`
// reproducing the published RTKLIB table on the ESBC data.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_util.hpp"

using namespace gilnav::test;

namespace {
const std::string kCli = GILNAV_CLI;
const std::string kEsbc = "3582104.7655,532590.1789,5232755.1393";
}  // namespace

TEST(Cli, UnknownConfigKeyFailsNamingKeyAndFile) {
  const auto d = temp_dir("cli_cfg");
  const std::string cfg = write_file(d / "c.yaml", "eval:\n  skip_s: 5\n  convergence_threshold_m: [0.1]\n");
  const RunResult r = run(kCli + " config --config " + cfg);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("c.yaml:3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("eval.convergence_threshold_m"), std::string::npos) << r.out;
  // A --set does not rescue a file with an unknown key; without the file the same --set works.
  const RunResult still_bad = run(kCli + " config --config " + cfg + " --set eval.skip_s=7");
  EXPECT_EQ(still_bad.status, 1) << still_bad.out;
  EXPECT_NE(still_bad.out.find("eval.convergence_threshold_m"), std::string::npos) << still_bad.out;
  const RunResult ok = run(kCli + " config --set eval.skip_s=7");
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_NE(ok.out.find("skip_s: 7"), std::string::npos) << ok.out;
}

TEST(Cli, BadTrajectoryFilesFailCleanly) {
  const auto d = temp_dir("cli_traj");
  const std::string hdr = "week,tow,x_ecef,y_ecef,z_ecef,status,num_sats\n";
  const std::string good = write_file(d / "good.csv", hdr + "2111,1.0,3582104.7,532590.1,5232755.1,6,9\n");
  struct Case {
    std::string name, text, expect;
  };
  const Case cases[] = {
      {"malformed.csv", hdr + "2111,1.0,1,2,3,6,9\n2111,2.0,1,2,x3,6,9\n", "malformed.csv:3"},
      {"empty.csv", "", "empty file"},
      {"backwards.csv", hdr + "2111,5.0,1,2,3,6,9\n2111,4.0,1,2,3,6,9\n", "backwards.csv:3"},
  };
  for (const auto& c : cases) {
    const std::string p = write_file(d / c.name, c.text);
    const RunResult r = run(kCli + " eval --truth-xyz " + kEsbc + " --est " + p);
    EXPECT_EQ(r.status, 1) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.name << ": " << r.out;
    const RunResult rt = run(kCli + " eval --truth " + p + " --est " + good);
    EXPECT_EQ(rt.status, 1) << c.name << ": " << rt.out;
  }
  const RunResult ok = run(kCli + " eval --truth-xyz " + kEsbc + " --est " + good + " --json");
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_EQ(nlohmann::json::parse(ok.out)["epochs"], 1);
  const std::pair<std::string, std::string> bad_args[] = {
      {" eval --est " + good, "--truth"},                                   // no truth
      {" eval --truth-xyz 1,2 --est " + good, "--truth-xyz"},               // malformed point
      {" eval --truth-xyz " + kEsbc + " --est " + good + " --from abc", "--from"},
  };
  for (const auto& [args, expect] : bad_args) {
    const RunResult b = run(kCli + args);
    EXPECT_EQ(b.status, 1) << args << ": " << b.out;
    EXPECT_NE(b.out.find(expect), std::string::npos) << args << ": " << b.out;
  }
}

// RTKLIB's PPP-kinematic G+E solution of ESBC scored by gilnav eval reproduces the table of
// ../shared/data/esbc-2020-177/SOURCE.md and rtklib/eval_summary.txt to the millimetre.
TEST(Cli, EvalReproducesRtklibTableOnEsbc) {
  const std::string s = shared_data("esbc-2020-177");
  if (!std::filesystem::exists(s + "/rtklib/rtklib_ppp.conf")) GTEST_SKIP() << "shared data absent: " << s;
  if (run("command -v rnx2rtkp").status != 0) GTEST_SKIP() << "rnx2rtkp (Debian package rtklib) not installed";
  const auto d = temp_dir("esbc_rtklib");
  for (const char* sub : {"obs", "nav", "products", "rtklib"}) std::filesystem::create_directories(d / sub);
  const std::string prep = "set -e; cd " + d.string() + "; S=" + s +
                           "; zcat $S/obs/ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz > obs/o.rnx"
                           "; zcat $S/nav/ESBC00DNK_R_20201770000_01D_MN.rnx.gz > nav/n.rnx"
                           "; for f in $S/products/*.gz; do b=$(basename $f .gz); zcat $f > products/$b; done"
                           "; cp $S/products/*.atx $S/products/*.pcv $S/products/*.DCB products/"
                           "; cp $S/rtklib/rtklib_ppp.conf rtklib/"
                           "; cd rtklib && rnx2rtkp -k rtklib_ppp.conf -o ../out.pos ../obs/o.rnx ../nav/n.rnx"
                           " ../products/GRG0MGXFIN_20201760000_01D_15M_ORB.SP3 ../products/GRG0MGXFIN_20201770000_01D_15M_ORB.SP3"
                           " ../products/GRG0MGXFIN_20201770000_01D_30S_CLK.CLK 2>/dev/null";
  const RunResult prep_r = run(prep);
  ASSERT_EQ(prep_r.status, 0) << prep_r.out;
  // Scored window 00:30-23:45 GPST (week 2111, day 4): --to 431100, --skip 1800.
  const RunResult r = run(kCli + " eval --truth-xyz " + kEsbc + " --est " + (d / "out.pos").string() + " --to 431100 --skip 1800 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  // RTKLIB table: n=2791, RMS E/N/U 0.012/0.011/0.026, H 0.016, 3D 0.030, max H 0.082, U 0.076,
  // p95 H 0.029 U 0.051, convergence 6.5 min (H<0.2 m) and 23.5 min (H<0.1 m).
  auto mm = [](double v) { return std::round(v * 1000.0) / 1000.0; };
  EXPECT_EQ(j["epochs"], 2791);
  EXPECT_DOUBLE_EQ(j["availability"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(mm(j["rmse_enu"][0]), 0.012);
  EXPECT_DOUBLE_EQ(mm(j["rmse_enu"][1]), 0.011);
  EXPECT_DOUBLE_EQ(mm(j["rmse_enu"][2]), 0.026);
  EXPECT_DOUBLE_EQ(mm(j["rms_2d"]), 0.016);
  EXPECT_DOUBLE_EQ(mm(j["rms_3d"]), 0.030);
  EXPECT_DOUBLE_EQ(mm(j["max_2d"]), 0.082);
  EXPECT_DOUBLE_EQ(mm(j["max_u"]), 0.076);
  EXPECT_DOUBLE_EQ(mm(j["p95_2d"]), 0.029);
  EXPECT_DOUBLE_EQ(mm(j["p95_u"]), 0.051);
  EXPECT_DOUBLE_EQ(mm(j["mean_enu"][0]), 0.005);
  EXPECT_DOUBLE_EQ(mm(j["mean_enu"][1]), -0.004);
  EXPECT_DOUBLE_EQ(mm(j["mean_enu"][2]), 0.008);
  EXPECT_DOUBLE_EQ(j["conv_h_0p2_s"].get<double>(), 6.5 * 60);
  EXPECT_DOUBLE_EQ(j["conv_h_0p1_s"].get<double>(), 23.5 * 60);
  std::filesystem::remove_all(d);
}
