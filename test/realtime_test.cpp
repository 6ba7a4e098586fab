// The real-time loop (`gilnav rt`) end to end on a short simulated drive with LiDAR: the loop changes
// timing, not results (unpaced and paced runs without drops equal `replay`); its policies (LiDAR frames
// dropped oldest first when the estimator falls behind, IMU and GNSS never dropped, late measurements
// rejected and counted); faults (a sensor that stops, a burst of late GNSS epochs, a clock jump) reported
// while the filter goes on; SIGINT leaves complete files. Plus the ring buffer itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../src/pipeline/rt_channel.hpp"
#include "gilnav/io/lidar_sweep.hpp"
#include "gilnav/io/rinex_obs.hpp"
#include "gilnav/io/trajectory.hpp"
#include "output_test_util.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

namespace fs = std::filesystem;

// 30 s of partly_blocked with a VLP-16, seed 24 (not a tuning seed).
const fs::path& drive_dir() {
  static const fs::path dir = test::simulated_dataset("rt_drive", "partly_blocked", 24, 30);
  return dir;
}

struct RtRun {
  fs::path out;
  nlohmann::json summary;
  Trajectory traj;
  std::string log;
};

RtRun run(const std::string& cmd, const std::string& name, const std::string& args) {
  RtRun r;
  r.out = test::temp_dir(name);
  const auto res = test::run("'" + std::string(GILNAV_CLI) + "' " + cmd + " --dataset '" + drive_dir().string() + "' --out '" + r.out.string() +
                             "' " + args);
  r.log = res.out;
  EXPECT_EQ(res.status, 0) << res.out;
  std::ifstream f(r.out / "summary.json");
  if (f) f >> r.summary;
  if (fs::exists(r.out / "trajectory.csv")) r.traj = read_trajectory((r.out / "trajectory.csv").string());
  return r;
}

const nlohmann::json& sensor(const RtRun& r, const std::string& s) { return r.summary.at("realtime").at("sensors").at(s); }

double max_position_difference(const Trajectory& a, const Trajectory& b) {
  EXPECT_EQ(a.epochs.size(), b.epochs.size());
  double m = 0.0;
  for (size_t i = 0; i < std::min(a.epochs.size(), b.epochs.size()); ++i) {
    EXPECT_EQ(a.epochs[i].t, b.epochs[i].t) << i;
    m = std::max(m, (a.epochs[i].p_ecef - b.epochs[i].p_ecef).norm());
  }
  return m;
}

// Resident memory [MB] the health lines report: growth from the second line to the largest.
double rss_growth_mb(const fs::path& out) {
  std::ifstream h(out / "health.jsonl");
  std::string line;
  std::vector<double> r;
  while (std::getline(h, line)) r.push_back(nlohmann::json::parse(line)["rss_mb"].get<double>());
  EXPECT_GE(r.size(), 3u);
  if (r.size() < 3) return 0.0;
  return *std::max_element(r.begin() + 1, r.end()) - r[1];
}

bool all_finite(const Trajectory& t) {
  for (const auto& e : t.epochs)
    if (!e.p_ecef.allFinite()) return false;
  return true;
}

TEST(RtChannel, FullLidarRingDropsTheOldestAndKeepsCapacity) {
  RtSensorOptions o;
  o.buffer = 2;
  RtTypedChannel<LidarSweep> ch(RtSensor::Lidar, o);
  const GpsTime t0 = GpsTime::from_week_tow(2200, 100.0);
  for (int k = 0; k < 3; ++k) {
    LidarSweep v;
    v.points.resize(1000);
    ch.push(v, t0 + 0.1 * k, RtClock::now());
  }
  EXPECT_EQ(ch.report.dropped, 1);
  EXPECT_EQ(ch.size(), 2u);
  EXPECT_EQ(ch.front_stamp(), t0 + 0.1);  // the oldest (k = 0) went
  GpsTime t;
  RtClock::time_point a;
  ch.take(t, a);
  EXPECT_EQ(t, t0 + 0.1);
  ch.take(t, a);
  EXPECT_EQ(t, t0 + 0.2);
  EXPECT_TRUE(ch.empty());
  EXPECT_EQ(ch.report.buffer_max_fill, 2);
}

TEST(RtChannel, ExpectedNextFromTheSmallestStep) {
  RtSensorOptions o;
  o.buffer = 4;
  RtTypedChannel<ObsEpoch> ch(RtSensor::Gnss, o);
  const GpsTime t0 = GpsTime::from_week_tow(2200, 100.0);
  EXPECT_FALSE(ch.expected_next());
  ch.note_arrival(t0);
  EXPECT_FALSE(ch.expected_next());
  ch.note_arrival(t0 + 2.0);
  ch.note_arrival(t0 + 3.0);
  ASSERT_TRUE(ch.expected_next());
  EXPECT_NEAR(*ch.expected_next() - t0, 3.9, 1e-9);
}

TEST(Realtime, UnpacedRunEqualsReplayExactly) {
  const RtRun rep = run("replay", "rt_rep_gil", "--mode gil");
  const RtRun rt = run("rt", "rt_max_gil", "--mode gil --speed max");
  EXPECT_EQ(test::read_file(rep.out / "trajectory.csv"), test::read_file(rt.out / "trajectory.csv"));
  for (const char* s : {"imu", "gnss", "lidar"}) {
    EXPECT_EQ(sensor(rt, s)["dropped"].get<long>(), 0) << s;
    EXPECT_EQ(sensor(rt, s)["late"].get<long>(), 0) << s;
    EXPECT_EQ(sensor(rt, s)["fed"].get<long>(), sensor(rt, s)["received"].get<long>()) << s;
  }
  EXPECT_EQ(sensor(rt, "imu")["fed"].get<long>(), rep.summary["imu_records"].get<long>());
  EXPECT_EQ(rt.summary["updates"]["lidar"]["applied"], rep.summary["updates"]["lidar"]["applied"]);
}

TEST(Realtime, PacedRunWithoutDropsEqualsReplay) {
  const RtRun rep = run("replay", "rt_rep_gil2", "--mode gil");
  // 2x real time; the reorder window generous for a loaded test machine (ctest -j2 beside other runs),
  // and room for the sweeps held at the start (before a sensor has shown its rate every measurement is
  // held that long: 0.2 s of data, two sweeps).
  const RtRun rt = run("rt", "rt_x2_gil", "--mode gil --speed 2 --set rt.reorder_window_s=0.1 --set rt.buffer.lidar=8");
  for (const char* s : {"imu", "gnss", "lidar"}) {
    ASSERT_EQ(sensor(rt, s)["dropped"].get<long>(), 0) << s;
    ASSERT_EQ(sensor(rt, s)["late"].get<long>(), 0) << s;
  }
  EXPECT_LT(max_position_difference(rep.traj, rt.traj), 1e-9);
  // About 30 s / 2 of wall time: a health line per second, each a JSON object with every sensor.
  std::ifstream h(rt.out / "health.jsonl");
  std::string line;
  int n = 0;
  while (std::getline(h, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_TRUE(j["sensors"].contains("lidar"));
    EXPECT_TRUE(j["sensors"]["imu"]["latency_ms"].contains("p99"));
    ++n;
  }
  EXPECT_GE(n, 13);
  EXPECT_LE(n, 18);
}

TEST(Realtime, BehindTheLidarFramesAreDroppedOldestFirstImuAndGnssNever) {
  // 300x: a sweep every 0.33 ms of wall time, far faster than a frame is processed (the producer's
  // reading of the files is the other limit).
  const RtRun rt = run("rt", "rt_x300_gil", "--mode gil --speed 300");
  const auto& l = sensor(rt, "lidar");
  EXPECT_GT(l["dropped"].get<long>(), 0);
  EXPECT_EQ(l["fed"].get<long>() + l["dropped"].get<long>() + l["late"].get<long>(), l["received"].get<long>());
  EXPECT_LE(sensor(rt, "lidar")["buffer_max_fill"].get<int>(), 2);
  for (const char* s : {"imu", "gnss"}) {
    EXPECT_EQ(sensor(rt, s)["dropped"].get<long>(), 0) << s;
    EXPECT_EQ(sensor(rt, s)["fed"].get<long>() + sensor(rt, s)["late"].get<long>(), sensor(rt, s)["received"].get<long>()) << s;
  }
  EXPECT_EQ(sensor(rt, "imu")["late"].get<long>(), 0);
  EXPECT_TRUE(test::any_contains(rt.summary["warnings"].get<std::vector<std::string>>(), "lidar measurements dropped"));
  ASSERT_FALSE(rt.traj.epochs.empty());
  EXPECT_TRUE(all_finite(rt.traj));
}

TEST(Realtime, LidarThatStopsIsReportedAndTheFilterGoesOn) {
  const RtRun rt = run("rt", "rt_lidar_stop", "--mode gil --speed 10 --set rt.faults.stop_sensor=lidar --set rt.faults.stop_after_s=10");
  const long fed = sensor(rt, "lidar")["fed"].get<long>();
  EXPECT_GE(fed, 95);  // 10 s of 10 Hz
  EXPECT_LE(fed, 101);
  EXPECT_TRUE(sensor(rt, "lidar")["silent_at_end"].get<bool>());
  EXPECT_TRUE(test::any_contains(rt.summary["warnings"].get<std::vector<std::string>>(), "lidar silent"));
  // IMU + GNSS to the end of the data.
  ASSERT_FALSE(rt.traj.epochs.empty());
  const Trajectory truth = read_trajectory((drive_dir() / "truth.csv").string());
  EXPECT_GT(rt.traj.epochs.back().t - truth.epochs.front().t, 29.0);
  EXPECT_GT(rt.summary["updates"]["ppp"]["applied"].get<int>(), 15);
  EXPECT_TRUE(all_finite(rt.traj));
}

TEST(Realtime, BurstOfLateGnssEpochsRejectedAndCounted) {
  // Epochs stamped 12..14 s arrive 3 s late; those behind them queue after them (one receiver link).
  const RtRun rt = run("rt", "rt_gnss_late", "--mode ppp_ins --speed 10 --set rt.faults.late_sensor=gnss --set rt.faults.late_from_s=12 "
                     "--set rt.faults.late_to_s=14 --set rt.faults.late_delay_s=3");
  const long late = sensor(rt, "gnss")["late"].get<long>();
  EXPECT_GE(late, 3);
  EXPECT_LE(late, 7);
  EXPECT_EQ(sensor(rt, "gnss")["fed"].get<long>() + late, sensor(rt, "gnss")["received"].get<long>());
  EXPECT_TRUE(test::any_contains(rt.summary["warnings"].get<std::vector<std::string>>(), "rejected as late"));
  EXPECT_GT(rt.summary["updates"]["ppp"]["applied"].get<int>(), 15);  // applied again after the burst
  EXPECT_TRUE(all_finite(rt.traj));
  EXPECT_LT(rss_growth_mb(rt.out), 1.0);  // measured 0.1 MB
}

TEST(Realtime, ClockJumpsAreReportedAndNothingBreaks) {
  // The GNSS clock jumps 5 s back at 12 s: every later epoch is behind the filter time.
  const RtRun back = run("rt", "rt_jump_back", "--mode ppp_ins --speed 10 --set rt.faults.jump_sensor=gnss --set rt.faults.jump_at_s=12 "
                       "--set rt.faults.jump_s=-5");
  EXPECT_EQ(sensor(back, "gnss")["time_back"].get<long>(), 1);
  EXPECT_GT(sensor(back, "gnss")["late"].get<long>(), 10);
  EXPECT_TRUE(all_finite(back.traj));
  // The IMU clock jumps 2 s ahead at 12 s: a gap for the estimator, the GNSS epochs behind it late.
  const RtRun fwd = run("rt", "rt_jump_fwd", "--mode ppp_ins --speed 10 --set rt.faults.jump_sensor=imu --set rt.faults.jump_at_s=12 "
                      "--set rt.faults.jump_s=2");
  EXPECT_EQ(sensor(fwd, "imu")["gaps"].get<long>(), 1);
  EXPECT_GE(sensor(fwd, "gnss")["late"].get<long>(), 1);
  ASSERT_FALSE(fwd.traj.epochs.empty());
  EXPECT_TRUE(all_finite(fwd.traj));
  EXPECT_LT(rss_growth_mb(fwd.out), 1.0);  // measured 0.1 MB
}

TEST(Realtime, SigintLeavesCompleteFiles) {
  const fs::path out = test::temp_dir("rt_sigint");
  const std::string cmd = "'" + std::string(GILNAV_CLI) + "' rt --dataset '" + drive_dir().string() + "' --mode ppp_ins --speed 1 --out '" +
                          out.string() + "' > /dev/null 2>&1 & p=$!; sleep 4; kill -INT $p; wait $p; echo status=$?";
  const auto r = test::run(cmd);
  EXPECT_NE(r.out.find("status=0"), std::string::npos) << r.out;
  nlohmann::json s;
  std::ifstream f(out / "summary.json");
  ASSERT_TRUE(f.good());
  f >> s;
  EXPECT_TRUE(s["realtime"]["stopped_by_signal"].get<bool>());
  const std::string csv = test::read_file(out / "trajectory.csv");
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv.back(), '\n');
  const Trajectory t = read_trajectory((out / "trajectory.csv").string());  // throws on a cut-off line
  EXPECT_GT(t.epochs.size(), 100u);
  EXPECT_LT(t.epochs.back().t - t.epochs.front().t, 10.0);  // stopped after about 4 s of the 30
  std::ifstream h(out / "health.jsonl");
  std::string line;
  while (std::getline(h, line)) EXPECT_NO_THROW(nlohmann::json::parse(line)) << line;
}

TEST(Realtime, StalledNmeaClientDoesNotHoldTheLoop) {
  // A TCP client that connects and never reads (a tiny receive buffer): its sentences are dropped, it
  // is closed after the stall limit, and the loop stays on time: the run equals the replay.
  const int port = test::free_port();
  const RtRun rep = run("replay", "rt_rep_ppp", "--mode ppp_ins");
  RtRun rt;
  std::thread runner([&] {
    rt = run("rt", "rt_stalled", "--mode ppp_ins --speed 10 --set output.nmea_rate_hz=200 --set output.nmea_tcp_stall_s=1 --nmea tcp:127.0.0.1:" +
                                     std::to_string(port));
  });
  int client = -1;
  for (int i = 0; i < 100 && client < 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    client = test::connect_to(port, 1024);
  }
  runner.join();
  if (client >= 0) ::close(client);
  ASSERT_GE(client, 0) << "could not connect to the rt NMEA server on port " << port;
  ASSERT_TRUE(rt.summary.contains("outputs"));
  bool found = false;
  for (const auto& o : rt.summary["outputs"]) {
    if (o["format"] != "nmea") continue;
    found = true;
    EXPECT_GE(o["clients_connected"].get<long>(), 1);
    EXPECT_GT(o["sentences_dropped"].get<long>(), 0);
    EXPECT_EQ(o["clients_closed_stalled"].get<long>(), 1);
  }
  EXPECT_TRUE(found);
  for (const char* s : {"imu", "gnss"}) EXPECT_EQ(sensor(rt, s)["late"].get<long>(), 0) << s;
  EXPECT_LT(max_position_difference(rep.traj, rt.traj), 1e-9);
  EXPECT_LT(rss_growth_mb(rt.out), 1.0);
}

TEST(Realtime, BadOptionsNameTheKey) {
  const auto r = test::run("'" + std::string(GILNAV_CLI) + "' rt --dataset '" + drive_dir().string() + "' --mode ppp_ins --speed fast --out '" +
                           test::temp_dir("rt_bad").string() + "'");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--speed"), std::string::npos) << r.out;
  const auto r2 = test::run("'" + std::string(GILNAV_CLI) + "' rt --dataset '" + drive_dir().string() +
                            "' --mode ppp_ins --set rt.buffer.imu=0 --out '" + test::temp_dir("rt_bad2").string() + "'");
  EXPECT_NE(r2.status, 0);
  EXPECT_NE(r2.out.find("rt.buffer.imu"), std::string::npos) << r2.out;
}

}  // namespace
}  // namespace gilnav
