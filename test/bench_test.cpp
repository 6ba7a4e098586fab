// `gilnav bench`: the table of several modes over the same datasets, its rows against `gilnav eval` of
// the same trajectories, the merge of separately run jobs, and the errors that stop it before a job runs.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "gilnav/core/strings.hpp"
#include "test_util.hpp"

using namespace gilnav;
using namespace gilnav::test;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kCli = GILNAV_CLI;

// Small and cheap: 40 s of partly_blocked without LiDAR (ppp_kinematic and ppp_ins take well under a second).
const fs::path& dataset() {
  static const fs::path d = simulated_dataset("bench_pb7", "partly_blocked", 7, 40, "--set lidar.enabled=false");
  return d;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

json read_json(const fs::path& p) { return json::parse(read_file(p)); }

const json* find_row(const json& table, const std::string& mode) {
  for (const auto& r : table["rows"])
    if (r["mode"] == mode) return &r;
  return nullptr;
}

const std::vector<std::string> kAccuracy{"rmse_e_m",  "rmse_n_m",     "rmse_u_m",     "mean_2d_m",       "max_2d_m",
                                         "std_2d_m",  "mean_3d_m",    "vel_rmse_mps", "att_rmse_deg",    "availability_pct"};

}  // namespace

// Both rows there, every figure finite, and each equal to what `gilnav eval` prints for the trajectory
// the job wrote; the markdown shows the same numbers.
TEST(Bench, RowsEqualGilnavEvalOfTheSameTrajectory) {
  const fs::path out = temp_dir("bench_oneshot");
  const RunResult r = run(kCli + " bench --dataset " + q(dataset()) + " --modes ppp_kinematic,ppp_ins --out " + q(out) + " --no-plots");
  ASSERT_EQ(r.status, 0) << r.out;
  const json t = read_json(out / "bench.json");
  ASSERT_EQ(t["rows"].size(), 2u) << t.dump(2);
  const std::string md = read_file(out / "bench.md");
  const std::string name = dataset().filename().string();
  for (const std::string mode : {"ppp_kinematic", "ppp_ins"}) {
    SCOPED_TRACE(mode);
    const json* row = find_row(t, mode);
    ASSERT_NE(row, nullptr);
    EXPECT_EQ((*row)["status"], "ok") << row->dump(2);
    const json& m = (*row)["metrics"];
    const RunResult e = run(kCli + " eval --truth " + q(dataset() / "truth.csv") + " --est " +
                            q(out / "runs" / name / mode / "trajectory.csv") + " --json");
    ASSERT_EQ(e.status, 0) << e.out;
    const json ev = json::parse(e.out);
    EXPECT_DOUBLE_EQ(m["rmse_e_m"].get<double>(), ev["rmse_enu"][0].get<double>());
    EXPECT_DOUBLE_EQ(m["rmse_n_m"].get<double>(), ev["rmse_enu"][1].get<double>());
    EXPECT_DOUBLE_EQ(m["rmse_u_m"].get<double>(), ev["rmse_enu"][2].get<double>());
    EXPECT_DOUBLE_EQ(m["mean_2d_m"].get<double>(), ev["mean_2d"].get<double>());
    EXPECT_DOUBLE_EQ(m["max_2d_m"].get<double>(), ev["max_2d"].get<double>());
    EXPECT_DOUBLE_EQ(m["std_2d_m"].get<double>(), ev["std_2d"].get<double>());
    EXPECT_DOUBLE_EQ(m["mean_3d_m"].get<double>(), ev["mean_3d"].get<double>());
    EXPECT_DOUBLE_EQ(m["availability_pct"].get<double>(), 100.0 * ev["availability"].get<double>());
    // GNSS-only PPP has no velocity or attitude; the INS filter has both.
    if (mode == "ppp_ins") {
      EXPECT_DOUBLE_EQ(m["vel_rmse_mps"].get<double>(), ev["vel_rms_3d"].get<double>());
      EXPECT_DOUBLE_EQ(m["att_rmse_deg"].get<double>(), ev["att_rms_angle_deg"].get<double>());
    } else {
      EXPECT_TRUE(m["vel_rmse_mps"].is_null());
      EXPECT_TRUE(m["att_rmse_deg"].is_null());
    }
    for (const auto& k : kAccuracy) {
      if (m[k].is_null()) continue;
      EXPECT_TRUE(std::isfinite(m[k].get<double>())) << k;
    }
    // Accuracy in the range a PPP float solution reaches in 40 s (metres, not kilometres or zero).
    EXPECT_GT(m["mean_2d_m"].get<double>(), 0.01);
    EXPECT_LT(m["mean_2d_m"].get<double>(), 10.0);
    // Measured on the child: a replay of gilnav takes a few MB and runs faster than real time.
    EXPECT_GT(m["peak_rss_mb"].get<double>(), 2.0);
    EXPECT_LT(m["peak_rss_mb"].get<double>(), 500.0);
    EXPECT_GT(m["wall_s"].get<double>(), 0.0);
    EXPECT_GT(m["rtf"].get<double>(), 1.0);
    // Neither mode reports a per-frame step time: the columns stay empty.
    EXPECT_TRUE(m["frame_mean_ms"].is_null());
    const std::string line = "| " + name + " | " + mode + " | ok | " + strprintf("%.3f", m["rmse_e_m"].get<double>()) + " | ";
    EXPECT_NE(md.find(line), std::string::npos) << line << "\n" << md;
  }
  // CSV: the header and one line per row.
  const std::string csv = read_file(out / "bench.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << csv;
  EXPECT_EQ(csv.rfind("dataset,scenario,mode,status,rmse_e_m,", 0), 0u) << csv;
}

// The jobs --print-jobs prints, run one by one (as GNU parallel or a Slurm array would), then --merge:
// the same rows as the one-shot table (the accuracy figures exactly; the timings are measured anew).
TEST(Bench, MergeOfSeparateJobsEqualsTheOneShotTable) {
  const fs::path one = temp_dir("bench_merge_one"), sep = temp_dir("bench_merge_sep");
  const std::string args = " --dataset " + q(dataset()) + " --modes ppp_kinematic,ppp_ins";
  const RunResult a = run(kCli + " bench" + args + " --out " + q(one) + " --no-plots");
  ASSERT_EQ(a.status, 0) << a.out;
  const RunResult p = run(kCli + " bench --print-jobs" + args + " --out " + q(sep));
  ASSERT_EQ(p.status, 0) << p.out;
  std::vector<std::string> jobs;  // the command lines (stdout), not the hint on stderr
  for (size_t b = 0, e; (e = p.out.find('\n', b)) != std::string::npos; b = e + 1)
    if (p.out.compare(b, 13, "gilnav bench:") != 0) jobs.push_back(p.out.substr(b, e - b));
  ASSERT_EQ(jobs.size(), 2u) << p.out;
  EXPECT_FALSE(fs::exists(sep / "runs"));  // printing runs nothing
  for (const auto& j : jobs) {
    EXPECT_NE(j.find("--jobs-only"), std::string::npos) << j;
    const RunResult r = run(j);
    ASSERT_EQ(r.status, 0) << j << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(sep / "bench.json"));  // jobs write only their rows
  const RunResult m = run(kCli + " bench --merge " + q(sep) + " --no-plots");
  ASSERT_EQ(m.status, 0) << m.out;
  const json t1 = read_json(one / "bench.json"), t2 = read_json(sep / "bench.json");
  ASSERT_EQ(t1["rows"].size(), t2["rows"].size());
  for (size_t i = 0; i < t1["rows"].size(); ++i) {
    const json &r1 = t1["rows"][i], &r2 = t2["rows"][i];
    EXPECT_EQ(r1["mode"], r2["mode"]);
    EXPECT_EQ(r1["status"], r2["status"]);
    for (const auto& k : kAccuracy) EXPECT_EQ(r1["metrics"][k], r2["metrics"][k]) << r1["mode"] << " " << k;
    EXPECT_EQ(r1["eval"], r2["eval"]);
  }
}

// A dataset the replay cannot run in a mode (gil without LiDAR sweeps) is a failed row with the replay's
// reason; the other modes go on, and bench ends with status 0. fgo_ss is a mode bench knows (a row,
// failed until replay has it).
TEST(Bench, FailingJobIsAFailedRowAndTheOthersGoOn) {
  const fs::path out = temp_dir("bench_failing");
  const RunResult r = run(kCli + " bench --dataset " + q(dataset()) + " --modes gil,ppp_kinematic,fgo_ss --out " + q(out) + " --no-plots");
  ASSERT_EQ(r.status, 0) << r.out;
  const json t = read_json(out / "bench.json");
  ASSERT_EQ(t["rows"].size(), 3u);
  const json* gil = find_row(t, "gil");
  ASSERT_NE(gil, nullptr);
  EXPECT_EQ((*gil)["status"], "failed");
  EXPECT_EQ((*gil)["exit_status"], 1);
  EXPECT_NE((*gil)["reason"].get<std::string>().find("input.lidar_index"), std::string::npos) << (*gil)["reason"];
  EXPECT_TRUE((*gil)["metrics"]["mean_2d_m"].is_null());
  EXPECT_GT((*gil)["metrics"]["peak_rss_mb"].get<double>(), 0.0);  // measured all the same
  const json* ppp = find_row(t, "ppp_kinematic");
  ASSERT_NE(ppp, nullptr);
  EXPECT_EQ((*ppp)["status"], "ok");
  EXPECT_NE(find_row(t, "fgo_ss"), nullptr);
  const std::string md = read_file(out / "bench.md");
  EXPECT_NE(md.find("| gil | failed |"), std::string::npos) << md;
  EXPECT_NE(md.find("- " + dataset().filename().string() + " / gil: exit status 1: "), std::string::npos) << md;
}

// Bad arguments stop bench before any job runs: nothing under OUT/runs.
TEST(Bench, BadArgumentsFailBeforeAnyJobRuns) {
  const fs::path out = temp_dir("bench_bad"), empty = temp_dir("bench_bad_dataset");
  const std::string ds = " --dataset " + q(dataset());
  struct Case {
    std::string args, message;
  };
  for (const Case& c : {Case{ds + " --modes ppp_kinematic,fgo_xx", "unknown mode 'fgo_xx'"},
                        Case{ds, "give the modes to compare"},
                        Case{ds + " --modes ppp_kinematic,ppp_kinematic", "'ppp_kinematic' is given twice"},
                        Case{" --modes ppp_kinematic --dataset " + q(empty), "manifest.yaml: no such file"},
                        Case{ds + " --modes ppp_kinematic --set ppp.no_such_key=1", "ppp.no_such_key"},
                        Case{ds + " --modes ppp_kinematic --dataset " + q(dataset()), "two datasets are named"}}) {
    SCOPED_TRACE(c.args);
    const RunResult r = run(kCli + " bench" + c.args + " --out " + q(out) + " --no-plots");
    EXPECT_NE(r.status, 0) << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out / "runs")) << r.out;
  }
  const RunResult m = run(kCli + " bench --merge " + q(empty) + " --no-plots");
  EXPECT_NE(m.status, 0);
  EXPECT_NE(m.out.find("no bench_row.json"), std::string::npos) << m.out;
}

// Two datasets of one scenario (two seeds): per mode, the mean and the sample standard deviation of the
// two rows.
TEST(Bench, ScenarioSpreadIsMeanAndSampleStdOverItsDatasets) {
  const fs::path other = simulated_dataset("bench_pb8", "partly_blocked", 8, 40, "--set lidar.enabled=false");
  const fs::path out = temp_dir("bench_spread");
  const RunResult r = run(kCli + " bench --dataset " + q(dataset()) + " --dataset " + q(other) + " --modes ppp_kinematic --out " + q(out) +
                          " --no-plots");
  ASSERT_EQ(r.status, 0) << r.out;
  const json t = read_json(out / "bench.json");
  ASSERT_EQ(t["rows"].size(), 2u);
  ASSERT_EQ(t["scenarios"].size(), 1u) << t["scenarios"].dump(2);
  const json& s = t["scenarios"][0];
  EXPECT_EQ(s["scenario"], "partly_blocked");
  EXPECT_EQ(s["ok"], 2);
  const double a = t["rows"][0]["metrics"]["mean_2d_m"].get<double>(), b = t["rows"][1]["metrics"]["mean_2d_m"].get<double>();
  EXPECT_NE(a, b);  // two seeds, two results
  EXPECT_NEAR(s["metrics"]["mean_2d_m"]["mean"].get<double>(), 0.5 * (a + b), 1e-12);
  EXPECT_NEAR(s["metrics"]["mean_2d_m"]["std"].get<double>(), std::abs(a - b) / std::sqrt(2.0), 1e-12);
  EXPECT_NE(read_file(out / "bench.md").find("| partly_blocked | ppp_kinematic | 2/2 |"), std::string::npos);
}
