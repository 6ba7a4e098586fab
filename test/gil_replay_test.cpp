// The GIL filter end to end on a short simulated drive with LiDAR (gilnav sim -> gilnav replay --mode
// gil / lio): LiDAR updates applied and consistent, the solution no worse than PPP/INS on the same
// files, and bad LiDAR input (an empty, a truncated, a NaN-riddled and a featureless sweep, one out of
// order, one without IMU around it) skipped or rejected, reported, and the filter goes on.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gilnav/eval/evaluation.hpp"
#include "gilnav/io/point_cloud.hpp"
#include "gilnav/io/trajectory.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

namespace fs = std::filesystem;

// 40 s of partly_blocked with a VLP-16, seed 21 (not a tuning seed).
const fs::path& drive_dir() {
  static const fs::path dir = test::simulated_dataset("gil_partly_blocked", "partly_blocked", 21, 40);
  return dir;
}

struct ReplayRun {
  EvalResult eval;
  nlohmann::json summary;
};

ReplayRun replay(const fs::path& data, const std::string& name, const std::string& mode, const std::string& sets = "") {
  const fs::path out = test::temp_dir(name);
  const auto r = test::run("'" + std::string(GILNAV_CLI) + "' replay --dataset '" + data.string() + "' --mode " + mode + " --out '" +
                           out.string() + "' " + sets);
  EXPECT_EQ(r.status, 0) << r.out;
  ReplayRun run;
  Truth truth;
  truth.trajectory = read_trajectory((data / "truth.csv").string());
  EvalOptions o;
  o.skip_s = 15.0;
  run.eval = evaluate(truth, read_trajectory((out / "trajectory.csv").string()), o);
  std::ifstream f(out / "summary.json");
  f >> run.summary;
  return run;
}

int count(const nlohmann::json& j, const std::string& section, const std::string& key) {
  if (!j.contains(section) || !j[section].contains(key)) return 0;
  return j[section][key].get<int>();
}

TEST(GilReplay, LidarUpdatesAppliedConsistentAndNoWorseThanPppIns) {
  const ReplayRun gil = replay(drive_dir(), "gil_run", "gil");
  const ReplayRun ppp = replay(drive_dir(), "gil_ppp_ins", "ppp_ins");
  const auto& l = gil.summary["updates"]["lidar"];
  std::printf("gil RMSE E/N/U %.3f %.3f %.3f, ppp_ins %.3f %.3f %.3f; lidar applied %d, NIS/dof %.2f\n", gil.eval.rmse_enu.x(),
              gil.eval.rmse_enu.y(), gil.eval.rmse_enu.z(), ppp.eval.rmse_enu.x(), ppp.eval.rmse_enu.y(), ppp.eval.rmse_enu.z(),
              l["applied"].get<int>(), l["nis_mean_per_dof"].get<double>());
  // 400 sweeps, the first seconds before the heading is known skipped.
  EXPECT_GT(l["applied"].get<int>(), 250);
  const double nis = l["nis_mean_per_dof"].get<double>();
  // Measured 0.14: the default plane noise (0.2 m, the GIL paper's) is ten times the simulated scene's.
  EXPECT_GT(nis, 0.05);
  EXPECT_LT(nis, 0.5);
  // A regression guard, not the GIL claim (which this filter does not reach: README, GIL section): the
  // LiDAR must not make the PPP/INS solution worse. Measured E/N/U 0.081 / 0.737 / 1.350 against
  // 0.081 / 0.712 / 1.344 m.
  for (int k = 0; k < 3; ++k) EXPECT_LT(gil.eval.rmse_enu(k), 1.1 * ppp.eval.rmse_enu(k) + 0.02) << k;
  EXPECT_LT(gil.eval.vel_rmse_enu.norm(), 0.1);
}

TEST(GilReplay, LioHoldsTheDriveWithoutGnss) {
  const ReplayRun lio = replay(drive_dir(), "gil_lio", "lio");
  const ReplayRun ins = replay(drive_dir(), "gil_ins_only", "ins_only");
  std::printf("lio max 2D %.2f m, ins_only %.2f m\n", lio.eval.h.max, ins.eval.h.max);
  EXPECT_GT(lio.summary["updates"]["lidar"]["applied"].get<int>(), 250);
  // Measured: lio 0.69 m, ins_only 1.05 m (25 s after the heading is known).
  EXPECT_LT(lio.eval.h.max, 1.0);
  EXPECT_LT(lio.eval.h.max, ins.eval.h.max);
  EXPECT_LT(lio.eval.rmse_enu.z(), 0.5);
}

void write_text(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

TEST(GilReplay, BadSweepsAreSkippedReportedAndTheFilterGoesOn) {
  // A copy of the drive with damaged LiDAR input.
  const fs::path d = test::temp_dir("gil_damaged");
  fs::copy(drive_dir(), d, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  const fs::path lid = d / "lidar";
  std::vector<ScanIndexEntry> idx = read_scan_index_csv((lid / "index.csv").string());
  ASSERT_GT(idx.size(), 390u);
  // 200: empty file; 210: truncated; 220: NaN in every other point; 230: featureless (a handful of
  // points); 240 and 241 swapped in the index (241's time goes back); 300: no such file.
  write_text(lid / idx[200].file, "");
  {
    const std::string full = test::read_file(lid / idx[210].file);
    write_text(lid / idx[210].file, full.substr(0, full.size() / 2));
  }
  {
    std::vector<PointXYZIRT> pts = read_pcd((lid / idx[220].file).string());
    for (size_t k = 0; k < pts.size(); k += 2) pts[k].x = std::numeric_limits<float>::quiet_NaN();
    write_pcd_binary((lid / idx[220].file).string(), pts);
  }
  {
    std::vector<PointXYZIRT> pts = read_pcd((lid / idx[230].file).string());
    pts.resize(12);
    write_pcd_binary((lid / idx[230].file).string(), pts);
  }
  std::swap(idx[240], idx[241]);
  idx[300].file = "missing.pcd";
  write_scan_index_csv((lid / "index.csv").string(), idx);
  // IMU records cut for 0.3 s inside sweep 260 (a gap the filter bridges, but the de-skew cannot).
  {
    std::ifstream in(d / "imu.csv");
    std::stringstream kept;
    std::string line;
    const double t0 = idx[260].tow_s + 0.02, t1 = t0 + 0.3;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string week, tow;
      if (std::getline(ls, week, ',') && std::getline(ls, tow, ',')) {
        char* end = nullptr;
        const double t = std::strtod(tow.c_str(), &end);
        if (end != tow.c_str() && t > t0 && t < t1) continue;
      }
      kept << line << '\n';
    }
    write_text(d / "imu.csv", kept.str());
  }
  const ReplayRun r = replay(d, "gil_damaged_run", "gil");
  const auto& s = r.summary;
  EXPECT_GE(count(s, "input_rejections", "lidar sweeps unreadable (skipped)"), 3);  // empty, truncated, missing
  EXPECT_GE(count(s, "input_rejections", "lidar sweeps not after the previous one (skipped)"), 1);
  EXPECT_GT(count(s, "input_rejections", "lidar points non-finite (dropped)"), 5000);
  const auto& rej = s["updates"]["lidar"]["rejected"];
  EXPECT_GE(rej.value("featureless sweep", 0), 1) << rej.dump();
  EXPECT_GE(rej.value("no IMU poses around the sweep", 0), 1) << rej.dump();
  EXPECT_GT(s["updates"]["lidar"]["applied"].get<int>(), 250);
  // Warnings name the files.
  bool named = false;
  for (const auto& w : s["warnings"]) named = named || w.get<std::string>().find(idx[210].file) != std::string::npos;
  EXPECT_TRUE(named) << s["warnings"].dump();
  // and the solution is whole: every IMU epoch published after the alignment, accuracy as undamaged.
  std::printf("damaged: RMSE %.3f m\n", r.eval.rmse_enu.norm());
  EXPECT_LT(r.eval.rmse_enu.norm(), 1.7);  // measured 1.56 m (undamaged 1.54 m)
}

}  // namespace
}  // namespace gilnav
