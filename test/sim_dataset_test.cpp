// The simulator's dataset (issue 4): `gilnav sim` output contract, determinism, bad input, the shipped
// scenarios' realism, replay of a dataset, and outside readers (RTKLIB) on the written files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/io/imu_file.hpp"
#include "gilnav/io/point_cloud.hpp"
#include "gilnav/io/rinex_obs.hpp"
#include "gilnav/io/trajectory.hpp"
#include "gilnav/pipeline/dataset_input.hpp"
#include "gilnav/sim/dataset.hpp"
#include "gilnav/sim/scenario.hpp"
#include "reference_ins.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

namespace fs = std::filesystem;

const std::string kCli = GILNAV_CLI;
std::string scenario_file(const std::string& name) {
  return std::string(GILNAV_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml";
}

test::RunResult sim(const std::string& args) { return test::run("'" + kCli + "' sim " + args); }

// All regular files below dir, relative paths, sorted.
std::vector<std::string> files_below(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) v.push_back(fs::relative(e.path(), dir).string());
  std::sort(v.begin(), v.end());
  return v;
}

TEST(SimDataset, OutputContractAndReadersAgree) {
  const fs::path dir = test::temp_dir("sim_contract");
  const auto r = sim("--scenario partly_blocked --seed 3 --set scenario.duration_s=6 --out '" + dir.string() + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* f : {"manifest.yaml", "truth.csv", "imu.csv", "gnss/rover.obs", "gnss/base.obs", "gnss/nav.rnx",
                        "gnss/orbit.sp3", "gnss/clock.clk", "lidar/index.csv", "lidar/scan_000000.pcd"})
    EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
  const DatasetInput d = read_dataset_manifest(dir.string());
  EXPECT_EQ(d.scenario, "partly_blocked");
  EXPECT_NEAR(d.p_b_antenna_m.z(), -1.2, 1e-12);
  EXPECT_NEAR(d.p_b_l_m.z(), -1.5, 1e-12);
  EXPECT_NEAR(std::abs(d.R_b_l.determinant()), 1.0, 1e-12);
  // Truth and IMU at 200 Hz over the 6 s, read by the project's own readers.
  const Trajectory truth = read_trajectory(d.truth);
  const ImuData imu = read_imu_file(d.imu);
  EXPECT_EQ(truth.epochs.size(), 1201u);
  EXPECT_EQ(imu.records.size(), 1201u);
  EXPECT_NEAR(truth.epochs.back().t - truth.epochs.front().t, 6.0, 1e-9);
  ASSERT_TRUE(truth.epochs.front().attitude.has_value());
  // GNSS: 7 epochs at 1 Hz; LiDAR: 60 sweeps at 10 Hz with their start times.
  RinexObsReader rover(d.rover_obs);
  ObsEpoch ep;
  int n = 0;
  while (rover.next(ep)) ++n;
  EXPECT_EQ(n, 7);
  const auto index = read_scan_index_csv(d.lidar_index);
  ASSERT_EQ(index.size(), 60u);
  EXPECT_NEAR(index[10].tow_s - index[0].tow_s, 1.0, 1e-6);
  const auto pts = read_pcd((dir / "lidar" / index[10].file).string());
  EXPECT_GT(pts.size(), 5000u);
  fs::remove_all(dir);
}

TEST(SimDataset, SameSeedByteIdenticalOtherSeedOtherCity) {
  const fs::path a = test::temp_dir("sim_det_a"), b = test::temp_dir("sim_det_b"), c = test::temp_dir("sim_det_c");
  const std::string args = "--scenario partly_blocked --set scenario.duration_s=4 ";
  ASSERT_EQ(sim(args + "--seed 7 --out '" + a.string() + "'").status, 0);
  ASSERT_EQ(sim(args + "--seed 7 --out '" + b.string() + "'").status, 0);
  ASSERT_EQ(sim(args + "--seed 8 --out '" + c.string() + "'").status, 0);
  const auto fa = files_below(a);
  ASSERT_EQ(fa, files_below(b));
  ASSERT_GT(fa.size(), 40u);
  for (const auto& f : fa) EXPECT_EQ(test::read_file(a / f), test::read_file(b / f)) << f << " differs for the same seed";
  // Regenerating a shorter run without LiDAR into the same folder leaves exactly that dataset.
  ASSERT_EQ(sim("--scenario partly_blocked --set scenario.duration_s=2 --set lidar.enabled=false --set gnss.base=false --seed 7 --out '" +
                b.string() + "'").status, 0);
  EXPECT_FALSE(fs::exists(b / "lidar")) << "stale LiDAR scans left behind";
  EXPECT_FALSE(fs::exists(b / "gnss/base.obs")) << "stale base station file left behind";
  EXPECT_NE(test::read_file(a / "gnss/rover.obs"), test::read_file(c / "gnss/rover.obs"));
  EXPECT_NE(test::read_file(a / "lidar/scan_000020.pcd"), test::read_file(c / "lidar/scan_000020.pcd"));
  // Another city: the scenes differ (buildings and route).
  Config ca = Config::from_file(scenario_file("partly_blocked")), cc = Config::from_file(scenario_file("partly_blocked"));
  const Scenario sa = Scenario::load(ca, 7), sc = Scenario::load(cc, 8);
  const Scene scene_a = generate_scene(sa.trajectory.waypoints_en_m, sa.scene);
  const Scene scene_c = generate_scene(sc.trajectory.waypoints_en_m, sc.scene);
  ASSERT_FALSE(scene_a.boxes().empty());
  const bool same_first = scene_a.boxes().size() == scene_c.boxes().size() &&
                          (scene_a.boxes()[0].hi - scene_c.boxes()[0].hi).norm() < 1e-9;
  EXPECT_FALSE(same_first) << "seeds 7 and 8 built the same city";
  for (const auto& d : {a, b, c}) fs::remove_all(d);
}

TEST(SimDataset, BadInputNamesTheKey) {
  const fs::path dir = test::temp_dir("sim_bad");
  const std::string base = "--scenario partly_blocked --out '" + dir.string() + "' ";
  const std::pair<std::string, std::string> cases[] = {
      {"--set scenario.duraton_s=10", "scenario.duraton_s"},
      {"--set scene.street_width_m=-5", "scene.street_width_m"},
      {"--set imu.rate_hz=0", "imu.rate_hz"},
      {"--set gnss.interval_s=0", "gnss.interval_s"},
      {"--set lidar.rotation_hz=0", "lidar.rotation_hz"},
      {"--set gnss.systems=[G,R]", "gnss.systems"},
      {"--set route.turn_probability=1.5", "route.turn_probability"},
      {"--set scene.building_length_max_m=5", "scene.building_length_max_m"},  // cross-field, from validate()
      {"--set scene.street_height_factor_max=0.5", "scene.street_height_factor_max"},  // below the min of 1
      {"--set scene.street_segment_length_m=-1", "scene.street_segment_length_m"},
  };
  for (const auto& [set, key] : cases) {
    const auto r = sim(base + set);
    EXPECT_EQ(r.status, 1) << set << ": " << r.out;
    EXPECT_NE(r.out.find("'" + key + "'"), std::string::npos) << set << " should name " << key << ": " << r.out;
  }
  // An unknown scenario name lists the shipped ones; a scenario file with an unknown key names file and key.
  const auto r = sim("--scenario no_such_city --out '" + dir.string() + "'");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("hk_canyon"), std::string::npos) << r.out;
  const std::string bad = test::write_file(dir / "bad.yaml", "scenario:\n  name: x\nscene:\n  street_widht_m: 20\n");
  const auto rb = sim("--scenario '" + bad + "' --out '" + dir.string() + "'");
  EXPECT_EQ(rb.status, 1);
  EXPECT_NE(rb.out.find("bad.yaml:4"), std::string::npos) << rb.out;
  EXPECT_NE(rb.out.find("scene.street_widht_m"), std::string::npos) << rb.out;
  fs::remove_all(dir);
}

// GNSS realism of each shipped scenario (two minutes, LiDAR off), against what the scenario promises.
RealismFigures realism_of(const std::string& name, double duration_s = 120.0) {
  Config cfg = Config::from_file(scenario_file(name));
  cfg.set("scenario.duration_s", std::to_string(duration_s), "test");
  cfg.set("lidar.enabled", "false", "test");
  const Scenario s = Scenario::load(cfg);
  const fs::path dir = test::temp_dir("sim_realism_" + name);
  const DatasetResult r = write_sim_dataset(s, cfg.effective_yaml(), dir.string());
  fs::remove_all(dir);
  const auto& all = r.realism.sats_by_system.at("all");
  std::printf("%-15s above mask %.1f, LOS %.1f, NLOS %.1f, blocked %.1f; PDOP median %.2f, > 6 in %.0f %%; < 4 LOS %.0f %%\n",
              name.c_str(), all.above_mask, all.los, all.nlos, all.blocked, r.realism.pdop_median,
              100 * r.realism.pdop_above_6_share, 100 * r.realism.epochs_lt4_los_share);
  return r.realism;
}

TEST(SimDataset, ShippedScenariosDeliverTheirRealism) {
  const RealismFigures open = realism_of("open_sky");
  EXPECT_GT(open.sats_by_system.at("all").los / open.sats_by_system.at("all").above_mask, 0.97);
  EXPECT_LT(open.pdop_median, 2.0);
  const RealismFigures pb = realism_of("partly_blocked");
  const auto& p = pb.sats_by_system.at("all");
  EXPECT_GT(p.los + p.nlos, 10.0);  // about 13 of G + E + C
  EXPECT_LT(p.los + p.nlos, 17.0);
  // frequent blockages: not received (no path, or an edge path / reflection too weak to be acquired)
  EXPECT_GT(p.above_mask - p.los - p.nlos, 5.0);
  const RealismFigures hard = realism_of("difficult");
  const auto& h = hard.sats_by_system.at("all");
  EXPECT_GT(h.los + h.nlos, 5.5);   // about 7-8
  EXPECT_LT(h.los + h.nlos, 10.0);
  EXPECT_GT(hard.pdop_above_6_share, 0.2);  // PDOP often above 6
  const RealismFigures hk = realism_of("hk_canyon");
  const auto& k = hk.sats_by_system.at("all");
  // Calibrated against the UrbanNav TST drive (scripts/hk_canyon_seeds.sh): 16.5 satellites of G+E+C
  // tracked there; a fifth or more of the received ones not on the direct ray, some of those diffracted
  // at an edge (a few decimetres late) rather than reflected.
  EXPECT_GT(k.los + k.nlos, 14.0);
  EXPECT_LT(k.los + k.nlos, 19.0);
  EXPECT_GT(k.nlos / (k.los + k.nlos), 0.2);
  EXPECT_GT(k.diffracted / k.nlos, 0.2);
  EXPECT_LT(k.diffracted / k.nlos, 0.8);
  EXPECT_LT(hk.nlos_delay_median_m, 15.0);  // the constant-loss specular model gave ~18 m
  const RealismFigures tun = realism_of("tunnel", 150.0);
  // 60 s in the tunnel (660 m at 11 m/s) without a single satellite, give or take the portals.
  EXPECT_NEAR(tun.epochs_lt4_received_share * 151.0, 60.0, 6.0);
}

// Replay of a dataset: SPP on open_sky lands within about half a metre of the IMU-point truth (the
// vertical lever arm applied), and eval scores it against DIR/truth.csv.
TEST(SimDataset, ReplayDatasetAndEvaluate) {
  const fs::path dir = test::temp_dir("sim_replay"), out = dir / "spp";
  ASSERT_EQ(sim("--scenario open_sky --set scenario.duration_s=90 --set lidar.enabled=false --out '" + (dir / "data").string() + "'").status, 0);
  const auto r = test::run("'" + kCli + "' replay --dataset '" + (dir / "data").string() + "' --mode spp --out '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto e = test::run("'" + kCli + "' eval --truth '" + (dir / "data/truth.csv").string() + "' --est '" +
                           (out / "trajectory.csv").string() + "' --json");
  ASSERT_EQ(e.status, 0) << e.out;
  const auto j = nlohmann::json::parse(e.out.substr(e.out.find('{')));
  const double h_rms = j["rms_2d"].get<double>(), u_mean = j["mean_enu"][2].get<double>();
  std::printf("gilnav SPP on open_sky: H RMS %.2f m, U mean %+.2f m, %d epochs\n", h_rms, u_mean, j["epochs"].get<int>());
  EXPECT_EQ(j["epochs"].get<int>(), 91);
  EXPECT_LT(h_rms, 0.60);            // measured 0.53 m
  EXPECT_LT(std::abs(u_mean), 0.35);  // measured +0.29 m; without the 1.2 m lever arm about 1.2 m more
  fs::remove_all(dir);
}

// Consistency through the files: with an ideal IMU, integrating imu.csv from the truth at the start
// reproduces truth.csv after 60 s of driving (turns, stops, hills) to better than 1 cm.
TEST(SimDataset, IdealImuFileIntegratesToTheTruthFile) {
  const fs::path dir = test::temp_dir("sim_imu");
  ASSERT_EQ(sim("--scenario partly_blocked --set imu.grade=ideal --set scenario.duration_s=60 --set lidar.enabled=false --out '" +
                dir.string() + "'").status, 0);
  const Trajectory truth = read_trajectory((dir / "truth.csv").string());
  const ImuData imu = read_imu_file((dir / "imu.csv").string());
  ASSERT_EQ(truth.epochs.size(), imu.records.size());
  const TrajectoryEpoch& a = truth.epochs.front();
  const TrajectoryEpoch& b = truth.epochs.back();
  ASSERT_TRUE(a.v_ecef && a.attitude && b.attitude);
  const Geodetic g = geodetic_from_ecef(a.p_ecef);
  const Eigen::Matrix3d R_e_b = R_ned_ecef(g.lat, g.lon).transpose() * R_n_b_from_euler(*a.attitude);
  const test::RefInsState s = test::integrate_increments_ecef({a.p_ecef, *a.v_ecef, R_e_b}, imu.records);
  const double dp = (s.p_ecef - b.p_ecef).norm();
  const double travelled = (b.p_ecef - a.p_ecef).norm();
  std::printf("ideal imu.csv integrated over 60 s (%.0f m from the start): position error %.2e m\n", travelled, dp);
  EXPECT_GT(travelled, 100.0);
  EXPECT_LT(dp, 0.01);
  fs::remove_all(dir);
}

// Antenna truth (IMU point + lever arm, level vehicle) for comparing receiver-point solutions.
double rtklib_mean_3d_error(const std::string& pos, const Trajectory& truth, double lever_up_m, double from_s, int* n_out) {
  const Trajectory est = read_trajectory(pos);
  double sum = 0.0;
  int n = 0;
  size_t j = 0;
  for (const auto& e : est.epochs) {
    if (e.t - truth.epochs.front().t < from_s) continue;
    while (j + 1 < truth.epochs.size() && truth.epochs[j].t < e.t - 1e-6) ++j;
    if (std::abs(truth.epochs[j].t - e.t) > 1e-3) continue;
    const Geodetic g = geodetic_from_ecef(truth.epochs[j].p_ecef);
    const Eigen::Vector3d up = R_enu_ecef(g.lat, g.lon).row(2).transpose();
    sum += (e.p_ecef - (truth.epochs[j].p_ecef + lever_up_m * up)).norm();
    ++n;
  }
  *n_out = n;
  return n ? sum / n : 1e9;
}

// An outside reader agrees: RTKLIB SPP on open_sky is within a few metres, and its kinematic PPP with
// the simulated SP3/CLK converges.
TEST(SimDataset, RtklibSppAndPppOnOpenSky) {
  if (test::run("command -v rnx2rtkp").status != 0) GTEST_SKIP() << "rnx2rtkp not installed (Debian package rtklib)";
  const fs::path dir = test::temp_dir("sim_rtklib");
  ASSERT_EQ(sim("--scenario open_sky --set scenario.duration_s=1200 --set lidar.enabled=false --out '" + dir.string() + "'").status, 0);
  const std::string spp_conf = test::write_file(dir / "spp.conf",
                                                "pos1-posmode =single\npos1-navsys =41\npos1-elmask =10\n"
                                                "pos1-ionoopt =brdc\npos1-tropopt =saas\nout-solformat =xyz\n");
  const std::string ppp_conf = test::write_file(dir / "ppp.conf",
                                                "pos1-posmode =ppp-kine\npos1-frequency =l1+l2\npos1-navsys =1\n"
                                                "pos1-elmask =10\npos1-ionoopt =dual-freq\npos1-tropopt =est-ztd\n"
                                                "pos1-sateph =precise\npos2-armode =off\nout-solformat =xyz\n");
  const std::string g = "'" + (dir / "gnss").string() + "/";
  ASSERT_EQ(test::run("rnx2rtkp -k '" + spp_conf + "' -o '" + (dir / "spp.pos").string() + "' " + g + "rover.obs' " + g +
                      "nav.rnx' 2>/dev/null").status, 0);
  ASSERT_EQ(test::run("rnx2rtkp -k '" + ppp_conf + "' -o '" + (dir / "ppp.pos").string() + "' " + g + "rover.obs' " + g +
                      "nav.rnx' " + g + "orbit.sp3' " + g + "clock.clk' 2>/dev/null").status, 0);
  const Trajectory truth = read_trajectory((dir / "truth.csv").string());
  const double lever_up = 1.2;  // open_sky.yaml gnss.p_b_antenna_m = [0, 0, -1.2]
  int n_spp = 0, n_ppp = 0;
  const double e_spp = rtklib_mean_3d_error((dir / "spp.pos").string(), truth, lever_up, 0.0, &n_spp);
  const double e_ppp = rtklib_mean_3d_error((dir / "ppp.pos").string(), truth, lever_up, 900.0, &n_ppp);
  std::printf("RTKLIB on open_sky: SPP %d epochs, mean 3D error %.2f m; kinematic PPP after 15 min %d epochs, mean 3D %.3f m\n",
              n_spp, e_spp, n_ppp, e_ppp);
  EXPECT_GT(n_spp, 1150);
  EXPECT_LT(e_spp, 3.0);
  EXPECT_GT(n_ppp, 250);
  EXPECT_LT(e_ppp, 0.3);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gilnav
