// Real clients read our outputs (each test skips with a message where its tool is absent; Debian
// packages in scripts/setup.sh):
//   python3-nmea2  parses every sentence of a replay's NMEA file, checksums checked, fields equal to the
//                  replay's trajectory.csv
//   gpsd           connected to a SolutionOutputs' tcp: server, reports TPV fixes with our positions
//   pos2kml        (RTKLIB) converts the replay's trajectory.pos
//   gpsbabel       reads the replay's trajectory.kml as a track with every point
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <netinet/in.h>
#include <nlohmann/json.hpp>
#include <spawn.h>
#include <sstream>
#include <sys/socket.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "gilnav/core/frames.hpp"
#include "gilnav/io/nmea.hpp"
#include "gilnav/pipeline/solution_outputs.hpp"
#include "output_test_util.hpp"
#include "test_util.hpp"

extern char** environ;

using namespace gilnav;
namespace fs = std::filesystem;
using test::count_of;

namespace {

const std::string kCli = GILNAV_CLI;
const char* const kPython = "/usr/bin/python3";

bool have(const std::string& tool) { return test::run("command -v " + tool + " >/dev/null").status == 0; }

// A child process started without a shell where possible, stopped (SIGTERM, then SIGKILL) when this goes.
class Child {
 public:
  explicit Child(const std::vector<std::string>& argv) {
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    if (posix_spawnp(&pid_, a[0], nullptr, nullptr, a.data(), environ) != 0) pid_ = -1;
  }
  ~Child() { stop(); }
  bool running() {
    if (pid_ <= 0) return false;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
      pid_ = -1;
      return false;
    }
    return true;
  }
  void stop() {
    if (!running()) return;
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 100 && running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (running()) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    pid_ = -1;
  }
  bool started() const { return pid_ > 0; }

 private:
  pid_t pid_ = -1;
};

// One simulated GNSS + IMU drive replayed in ppp_ins with every output on: shared by the tests below.
class ReplayOutputs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(test::temp_dir("nmea_clients"));
    const fs::path ds = *dir_ / "ds", out = *dir_ / "out";
    const test::RunResult s = test::run(kCli + " sim --scenario open_sky --set scenario.duration_s=90 --set lidar.enabled=false --out " +
                                        ds.string());
    if (s.status != 0) {
      error_ = new std::string("gilnav sim failed: " + s.out);
      return;
    }
    const test::RunResult r =
        test::run(kCli + " replay --dataset " + ds.string() + " --mode ppp_ins --set 'output.trajectory_formats=[pos, kml]'" +
                  " --set output.nmea_rate_hz=5 --nmea file:" + (*dir_ / "run.nmea").string() + " --out " + out.string());
    if (r.status != 0) error_ = new std::string("gilnav replay failed: " + r.out);
  }
  static void TearDownTestSuite() {
    if (dir_) fs::remove_all(*dir_);
    delete dir_;
    delete error_;
    dir_ = nullptr;
    error_ = nullptr;
  }
  void SetUp() override { ASSERT_EQ(error_, nullptr) << *error_; }
  static fs::path out() { return *dir_ / "out"; }
  static fs::path nmea() { return *dir_ / "run.nmea"; }
  static fs::path dir() { return *dir_; }
  static nlohmann::json summary() { return nlohmann::json::parse(test::read_file(out() / "summary.json")); }

 private:
  static fs::path* dir_;
  static std::string* error_;
};
fs::path* ReplayOutputs::dir_ = nullptr;
std::string* ReplayOutputs::error_ = nullptr;

// What pynmea2 makes of each sentence, one JSON object per line.
const char* const kParseScript = R"PY(
import json, sys, pynmea2
for n, line in enumerate(open(sys.argv[1]), 1):
    m = pynmea2.parse(line.rstrip('\r\n'), check=True)
    t = m.sentence_type
    o = {"line": n, "type": t}
    if hasattr(m, "timestamp") and m.timestamp is not None:
        ts = m.timestamp
        o["sod"] = ts.hour * 3600 + ts.minute * 60 + ts.second + ts.microsecond * 1e-6
    if t == "GGA":
        o.update(lat=m.latitude, lon=m.longitude, alt=float(m.altitude), qual=int(m.gps_qual), sats=int(m.num_sats))
    elif t == "RMC":
        d = m.datestamp
        o.update(lat=m.latitude, lon=m.longitude, status=m.status, knots=m.spd_over_grnd, course=m.true_course,
                 date=[d.year, d.month, d.day], mode=m.data[11])
    elif t == "GST":
        o.update(sd_lat=m.std_dev_latitude, sd_lon=m.std_dev_longitude, sd_alt=m.std_dev_altitude,
                 major=m.std_dev_major, minor=m.std_dev_minor)
    elif t == "VTG":
        o.update(course=m.true_track, knots=float(m.spd_over_grnd_kts), kmph=m.spd_over_grnd_kmph, mode=m.faa_mode)
    print(json.dumps(o))
)PY";

// Horizontal speed [m/s] and course [deg] of an epoch.
void ground_track(const TrajectoryEpoch& e, double& speed, double& course) {
  const Geodetic g = geodetic_from_ecef(e.p_ecef);
  const Eigen::Vector3d v = R_enu_ecef(g.lat, g.lon) * *e.v_ecef;
  speed = std::hypot(v.x(), v.y());
  course = std::atan2(v.x(), v.y()) * kRadToDeg;
  if (course < 0) course += 360.0;
}

// True when the parsed sentence agrees with the epoch within the printed precisions (NMEA: 1e-7 minute,
// mm, 1e-3 knot, 0.01 deg; trajectory.csv: 1e-9 deg, 0.1 mm, 1e-4 m/s); `why` says what differs.
bool agrees(const nlohmann::json& m, const TrajectoryEpoch& e, std::string& why) {
  const Geodetic g = geodetic_from_ecef(e.p_ecef);
  const std::string type = m["type"];
  auto near = [&](const char* what, const nlohmann::json& ja, double b, double tol) {
    const double a = ja.get<double>();
    if (std::abs(a - b) <= tol) return true;
    why = type + " " + what + ": " + std::to_string(a) + " vs " + std::to_string(b);
    return false;
  };
  const double knots_per_mps = 3600.0 / 1852.0;
  double speed = 0.0, course = 0.0;
  if (e.v_ecef) ground_track(e, speed, course);
  auto course_ok = [&](const nlohmann::json& jc) {
    const double c = jc.get<double>();
    if (speed < 1.0) return true;  // course of a vehicle at rest is noise
    const double d = std::remainder(c - course, 360.0);
    return near("course", nlohmann::json(d), 0.0, 0.02);
  };
  if (type == "GGA" || type == "RMC") {
    if (!near("lat", m["lat"], g.lat * kRadToDeg, 3e-9) || !near("lon", m["lon"], g.lon * kRadToDeg, 3e-9)) return false;
  }
  if (type == "GGA")
    return near("alt", m["alt"], g.h, 6e-4) && near("quality", m["qual"], nmea_gga_quality(e.status), 0) &&
           near("sats", m["sats"], e.num_sats, 0);
  if (type == "RMC")
    return m["status"] == "A" && m["mode"] == std::string(1, nmea_mode_indicator(e.status)) &&
           near("knots", m["knots"], speed * knots_per_mps, 1e-3) && course_ok(m["course"]);
  if (type == "GST")
    return near("sd_lat", m["sd_lat"], (*e.sd_enu)[1], 6e-4) && near("sd_lon", m["sd_lon"], (*e.sd_enu)[0], 6e-4) &&
           near("sd_alt", m["sd_alt"], (*e.sd_enu)[2], 6e-4) &&
           near("major", m["major"], std::max((*e.sd_enu)[0], (*e.sd_enu)[1]), 6e-4);
  if (type == "VTG")
    return m["mode"] == std::string(1, nmea_mode_indicator(e.status)) && near("knots", m["knots"], speed * knots_per_mps, 1e-3) &&
           near("kmph", m["kmph"], speed * 3.6, 1e-3) && course_ok(m["course"]);
  why = "unexpected sentence " + type;
  return false;
}

}  // namespace

TEST_F(ReplayOutputs, Pynmea2ParsesEverySentenceWithOurValues) {
  if (test::run(std::string(kPython) + " -c 'import pynmea2'").status != 0)
    GTEST_SKIP() << "python3-nmea2 absent (/usr/bin/python3 -c 'import pynmea2' failed; Debian python3-nmea2)";
  const std::string script = test::write_file(dir() / "parse.py", kParseScript);
  const test::RunResult r = test::run(std::string(kPython) + " " + script + " " + nmea().string() + " 2>&1");
  ASSERT_EQ(r.status, 0) << r.out.substr(0, 2000);
  const Trajectory traj = read_trajectory_csv((out() / "trajectory.csv").string());
  ASSERT_GT(traj.epochs.size(), 1000u);
  std::istringstream lines(r.out);
  std::string line;
  std::map<std::string, int> types;
  int checked = 0;
  std::array<int, 3> date{};
  std::vector<nlohmann::json> parsed;
  while (std::getline(lines, line)) {
    parsed.push_back(nlohmann::json::parse(line));
    if (parsed.back()["type"] == "RMC" && date[0] == 0) date = parsed.back()["date"].get<std::array<int, 3>>();
  }
  ASSERT_NE(date[0], 0) << "no RMC";
  double sod = -1.0;
  for (const auto& m : parsed) {
    ++types[m["type"].get<std::string>()];
    if (m.contains("sod")) sod = m["sod"].get<double>();  // VTG has no time: that of the sentence before it
    // The epoch: the UTC stamp is rounded to 0.01 s, so any solution within 5 ms may be it (adjacent
    // ones are 5 ms and ~0.1 m apart: far more than the tolerances).
    const double h = std::floor(sod / 3600), mi = std::floor((sod - 3600 * h) / 60);
    const GpsTime T = gpst_from_utc(CalendarTime{date[0], date[1], date[2], static_cast<int>(h), static_cast<int>(mi), sod - 3600 * h - 60 * mi});
    auto it = std::lower_bound(traj.epochs.begin(), traj.epochs.end(), T - 0.0051,
                               [](const TrajectoryEpoch& e, const GpsTime& t) { return e.t < t; });
    bool ok = false;
    std::string why = "no solution within 5 ms of the stamp";
    for (; it != traj.epochs.end() && it->t - T <= 0.0051 && !ok; ++it) ok = agrees(m, *it, why);
    EXPECT_TRUE(ok) << "line " << m["line"] << ": " << why << "\n" << m.dump();
    ++checked;
  }
  const int lines_in_file = static_cast<int>(count_of(test::read_file(nmea()), "\n"));
  EXPECT_EQ(checked, lines_in_file);
  for (const char* t : {"GGA", "RMC", "GST", "VTG"}) EXPECT_EQ(types[t], lines_in_file / 4) << t;
  // 5 Hz over a ~90 s run.
  EXPECT_GT(types["GGA"], 400);
  // The summary counts them.
  const auto j = summary();
  bool found = false;
  for (const auto& o : j["outputs"])
    if (o["format"] == "nmea") {
      found = true;
      EXPECT_EQ(o["sentences_written"], lines_in_file);
      EXPECT_EQ(o["sentences_dropped"], 0);
    }
  EXPECT_TRUE(found) << j["outputs"].dump(2);
}

TEST_F(ReplayOutputs, Pos2kmlConvertsOurPos) {
  if (!have("pos2kml")) GTEST_SKIP() << "pos2kml absent (Debian rtklib)";
  const fs::path kml = dir() / "pos2kml.kml";
  const test::RunResult r = test::run("pos2kml -o " + kml.string() + " " + (out() / "trajectory.pos").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string k = test::read_file(kml);
  const Trajectory pos = read_rtklib_pos((out() / "trajectory.pos").string());
  EXPECT_EQ(count_of(k, "<Point>"), pos.epochs.size());
  // Its first point is our first solution (pos2kml prints lon,lat with 9 decimals, as our .pos).
  const size_t c = k.find("<Point>\n<coordinates>");
  ASSERT_NE(c, std::string::npos);
  double lon = 0, lat = 0;
  ASSERT_EQ(std::sscanf(k.c_str() + c + 21, "%lf,%lf", &lon, &lat), 2);
  const Geodetic g = geodetic_from_ecef(pos.epochs.front().p_ecef);
  EXPECT_NEAR(lat, g.lat * kRadToDeg, 2e-9);
  EXPECT_NEAR(lon, g.lon * kRadToDeg, 2e-9);
}

TEST_F(ReplayOutputs, GpsbabelReadsOurKml) {
  if (!have("gpsbabel")) GTEST_SKIP() << "gpsbabel absent (Debian gpsbabel)";
  const fs::path gpx = dir() / "track.gpx";
  const fs::path kml = out() / "trajectory.kml";
  const test::RunResult r = test::run("gpsbabel -i kml -f " + kml.string() + " -o gpx -F " + gpx.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string k = test::read_file(kml), x = test::read_file(gpx);
  long long epochs = -1;
  const nlohmann::json j = summary();
  for (const auto& o : j["outputs"])
    if (o["format"] == "kml") epochs = o["records"].get<long long>();
  ASSERT_GT(epochs, 80) << "1 s KML interval over ~90 s";
  const size_t segments = count_of(k, "<Placemark>");
  ASSERT_GE(segments, 2u) << "dead reckoning at the start, then PPP: two styles at least";
  EXPECT_EQ(count_of(x, "<trkpt "), static_cast<size_t>(epochs) + segments - 1);
  // Its first point carries our first time stamp.
  const size_t w = k.find("<when>"), p = x.find("<trkpt "), t = x.find("<time>", p);
  ASSERT_TRUE(w != std::string::npos && p != std::string::npos && t != std::string::npos);
  EXPECT_EQ(x.substr(t + 6, x.find('<', t + 6) - t - 6), k.substr(w + 6, k.find('<', w + 6) - w - 6));
}

TEST_F(ReplayOutputs, BadNmeaUriOnTheCommandLineNamesTheKey) {
  const test::RunResult r =
      test::run(kCli + " replay --dataset " + (dir() / "ds").string() + " --nmea tcp:notaport --out " + (dir() / "bad").string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("output.nmea"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tcp:notaport"), std::string::npos) << r.out;
}

TEST(NmeaClients, GpsdReportsOurFixesFromTheTcpOutput) {
  if (!have("gpsd") && !fs::exists("/usr/sbin/gpsd")) GTEST_SKIP() << "gpsd absent (Debian gpsd)";
  if (!have("gpspipe")) GTEST_SKIP() << "gpspipe absent (Debian gpsd-clients)";
  const fs::path d = test::temp_dir("gpsd");
  const RunConfig cfg = test::run_config("output:\n  trajectory_formats: []\n  nmea: ['tcp:127.0.0.1:0']\n  nmea_rate_hz: 100\n");
  SolutionOutputs o(cfg, d.string(), TrajectoryColumns{});
  const int ours = o.nmea_outputs().at(0)->port();
  const int gpsd_port = test::free_port();
  const std::string gpsd_bin = fs::exists("/usr/sbin/gpsd") ? "/usr/sbin/gpsd" : "gpsd";
  Child gpsd({gpsd_bin, "-N", "-n", "-S", std::to_string(gpsd_port), "tcp://127.0.0.1:" + std::to_string(ours)});
  ASSERT_TRUE(gpsd.started());
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const fs::path report = d / "gpspipe.json";
  Child pipe({"/bin/sh", "-c", "exec gpspipe -w -n 40 127.0.0.1:" + std::to_string(gpsd_port) + " > " + report.string()});
  // Our fixes at 5 Hz until gpspipe has its 40 reports (or 30 s).
  const GpsTime t0 = test::gpst(2024, 3, 10, 6, 0, 0.0);
  std::vector<TrajectoryEpoch> sent;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; pipe.running() && std::chrono::steady_clock::now() - start < std::chrono::seconds(30); ++i) {
    TrajectoryEpoch e = test::drive_epoch(i, t0, 5.0, 1000000, 1000000);
    e.status = SolutionStatus::Single;
    o.publish(e);
    sent.push_back(e);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  const bool finished = !pipe.running();
  pipe.stop();
  gpsd.stop();
  o.close();
  ASSERT_TRUE(finished) << "gpspipe did not get 40 reports in 30 s:\n" << test::read_file(report);
  EXPECT_GE(o.nmea_outputs().at(0)->stats().clients_connected, 1);
  std::istringstream in(test::read_file(report));
  std::string line;
  int tpv = 0, matched = 0;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || j.value("class", "") != "TPV" || !j.contains("lat") || !j.contains("time")) continue;
    ++tpv;
    // "2024-03-10T05:59:42.200Z" (UTC) -> the epoch sent with that time.
    int y, mo, dd, hh, mm;
    double ss;
    ASSERT_EQ(std::sscanf(j["time"].get<std::string>().c_str(), "%d-%d-%dT%d:%d:%lfZ", &y, &mo, &dd, &hh, &mm, &ss), 6) << line;
    const GpsTime T = gpst_from_utc(CalendarTime{y, mo, dd, hh, mm, ss});
    for (const auto& e : sent) {
      if (std::abs(e.t - T) > 0.006) continue;
      const Geodetic g = geodetic_from_ecef(e.p_ecef);
      EXPECT_NEAR(j["lat"].get<double>(), g.lat * kRadToDeg, 1e-6) << line;
      EXPECT_NEAR(j["lon"].get<double>(), g.lon * kRadToDeg, 1e-6) << line;
      if (j.contains("altHAE")) {
        EXPECT_NEAR(j["altHAE"].get<double>(), g.h, 1e-3) << line;
      }
      EXPECT_GE(j.value("mode", 0), 2) << line;
      if (j.contains("speed")) {
        EXPECT_NEAR(j["speed"].get<double>(), 12.0, 2e-3) << "the drive's ground speed\n" << line;
      }
      ++matched;
    }
  }
  EXPECT_GE(tpv, 5) << test::read_file(report);
  EXPECT_EQ(matched, tpv) << "every TPV is one of our fixes\n" << test::read_file(report);
}
