#include "bench_job.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <system_error>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/strings.hpp"
#include "gilnav/io/output_file.hpp"
#include "gilnav/io/trajectory.hpp"
#include "gilnav/pipeline/run_config.hpp"

extern char** environ;

namespace gilnav::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

}  // namespace

std::string self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("cannot find the gilnav executable (/proc/self/exe: " + ec.message() + ")");
  return p.string();
}

ChildResult run_child(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path) {
  ChildResult r;
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  if (!out_path.empty()) posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (!err_path.empty() && err_path == out_path)
    posix_spawn_file_actions_adddup2(&fa, 1, 2);  // one file, one offset
  else if (!err_path.empty())
    posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    r.spawn_error = std::string("cannot start ") + argv[0] + " (" + std::strerror(rc) + ")";
    return r;
  }
  struct rusage ru {};
  pid_t w = 0;
  do {
    w = wait4(pid, &r.wait_status, 0, &ru);
  } while (w < 0 && errno == EINTR);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (w < 0) {
    r.spawn_error = std::string("wait4 failed (") + std::strerror(errno) + ")";
    return r;
  }
  const auto secs = [](const timeval& tv) { return static_cast<double>(tv.tv_sec) + 1e-6 * static_cast<double>(tv.tv_usec); };
  r.cpu_s = secs(ru.ru_utime) + secs(ru.ru_stime);
  r.peak_rss_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;
  return r;
}

std::string last_line(const std::string& path) {
  std::ifstream f(path);
  std::string line, last;
  while (std::getline(f, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  const size_t b = last.find_first_not_of(" \t");
  return b == std::string::npos ? std::string() : last.substr(b);
}

namespace {

// The estimator's time per frame from summary.json timing_ms: <prefix>_mean_ms and <prefix>_p99_ms of
// the graph's keyframes or the filter's LiDAR frames, else of the first (by name) step that has a mean.
void frame_timing(const json& timing, json& row, json& m) {
  if (!timing.is_object()) return;
  std::string prefix;
  for (const char* p : {"keyframe", "lidar_frame"})
    if (timing.contains(std::string(p) + "_mean_ms")) {
      prefix = p;
      break;
    }
  if (prefix.empty())
    for (const auto& kv : timing.items()) {
      const std::string& k = kv.key();
      if (k.size() > 8 && k.compare(k.size() - 8, 8, "_mean_ms") == 0) {
        prefix = k.substr(0, k.size() - 8);
        break;
      }
    }
  if (prefix.empty()) return;
  row["frame_timing"] = prefix;
  m["frame_mean_ms"] = timing[prefix + "_mean_ms"];
  if (timing.contains(prefix + "_p99_ms")) m["frame_p99_ms"] = timing[prefix + "_p99_ms"];
}

// ENU of a trajectory about a fixed origin, decimated to epochs at least 0.1 s apart (for the plots); an
// estimate's epochs without a solution left out (a truth's status means nothing).
void write_enu_track(const std::string& path, const Trajectory& t, const Eigen::Vector3d& o_ecef, bool is_estimate) {
  const Geodetic g = geodetic_from_ecef(o_ecef);
  const Eigen::Matrix3d R = R_enu_ecef(g.lat, g.lon);
  std::string s = "week,tow,e,n,u\n";
  std::optional<GpsTime> last;
  for (const auto& e : t.epochs) {
    if ((is_estimate && e.status == SolutionStatus::None) || (last && e.t - *last < 0.1 - 1e-6)) continue;
    last = e.t;
    const Eigen::Vector3d enu = R * (e.p_ecef - o_ecef);
    s += strprintf("%d,%.6f,%.4f,%.4f,%.4f\n", e.t.week(), e.t.tow(), enu.x(), enu.y(), enu.z());
  }
  write_file_atomically(path, s);
}

json metric(const json& j, const char* key) { return j.contains(key) ? j[key] : json(); }

void put_eval_metrics(const json& e, json& m) {
  m["rmse_e_m"] = e["rmse_enu"][0];
  m["rmse_n_m"] = e["rmse_enu"][1];
  m["rmse_u_m"] = e["rmse_enu"][2];
  m["mean_2d_m"] = e["mean_2d"];
  m["max_2d_m"] = e["max_2d"];
  m["std_2d_m"] = e["std_2d"];
  m["mean_3d_m"] = e["mean_3d"];
  m["vel_rmse_mps"] = metric(e, "vel_rms_3d");
  m["att_rmse_deg"] = metric(e, "att_rms_angle_deg");
  m["availability_pct"] = 100.0 * e["availability"].get<double>();
}

json row_skeleton(const BenchDataset& d, const std::string& mode) {
  json row;
  row["format"] = "gilnav-bench-row";
  row["format_version"] = 1;
  row["dataset"] = d.name;
  row["dataset_dir"] = d.dir;
  row["scenario"] = d.scenario;
  row["mode"] = mode;
  row["run_dir"] = bench_run_dir_rel(d.name, mode);
  row["command"] = json::array();
  row["status"] = "ok";
  row["reason"] = nullptr;
  row["exit_status"] = nullptr;
  row["signal"] = nullptr;
  row["frame_timing"] = nullptr;
  row["data_duration_s"] = nullptr;
  row["eval"] = nullptr;
  row["warnings"] = json::array();
  json& m = row["metrics"];
  for (const auto& k : bench_metric_keys()) m[k] = nullptr;
  return row;
}

}  // namespace

const std::vector<std::string>& bench_modes() {
  static const std::vector<std::string> modes = [] {
    std::vector<std::string> m = run_modes();
    for (const char* f : {"fgo_ss", "fgo_ds"})
      if (std::find(m.begin(), m.end(), f) == m.end()) m.push_back(f);
    return m;
  }();
  return modes;
}

const std::vector<std::string>& bench_metric_keys() {
  static const std::vector<std::string> keys{"rmse_e_m",     "rmse_n_m",     "rmse_u_m",         "mean_2d_m",     "max_2d_m",
                                             "std_2d_m",     "mean_3d_m",    "vel_rmse_mps",     "att_rmse_deg",  "availability_pct",
                                             "frame_mean_ms", "frame_p99_ms", "rtf",             "peak_rss_mb",   "wall_s",
                                             "cpu_s"};
  return keys;
}

std::string bench_run_dir_rel(const std::string& dataset, const std::string& mode) { return "runs/" + dataset + "/" + mode; }

void write_failed_row(const BenchSetup& setup, const BenchDataset& d, const std::string& mode, const std::string& reason) {
  json row = row_skeleton(d, mode);
  row["status"] = "failed";
  row["reason"] = reason;
  const fs::path dir = fs::path(setup.out) / bench_run_dir_rel(d.name, mode);
  std::error_code ec;
  fs::create_directories(dir, ec);
  write_file_atomically((dir / "bench_row.json").string(), row.dump(2) + "\n");
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    OutputFile f(tmp);
    f.write(text);
    f.close();
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw Error("cannot move " + tmp + " to " + path + " (" + ec.message() + ")");
}

json run_bench_job(const BenchSetup& setup, const BenchDataset& d, const std::string& mode) {
  const std::string rel = bench_run_dir_rel(d.name, mode);
  const fs::path dir = fs::path(setup.out) / rel;
  std::error_code ec;
  fs::remove_all(dir, ec);  // nothing of an earlier run of this job may pass for this one's
  fs::create_directories(dir, ec);
  if (ec) throw Error("cannot create " + dir.string() + " (" + ec.message() + ")");

  std::vector<std::string> argv{self_exe(), "replay", "--dataset", d.dir, "--mode", mode, "--out", dir.string()};
  if (!setup.config.empty()) argv.insert(argv.end(), {"--config", setup.config});
  for (const auto& s : setup.sets) argv.insert(argv.end(), {"--set", s});

  json row = row_skeleton(d, mode);
  row["command"] = argv;
  json m = row["metrics"];

  const std::string err_log = (dir / "replay.err").string();
  const ChildResult c = run_child(argv, (dir / "replay.log").string(), err_log);
  const auto fail = [&](const std::string& why) {
    row["status"] = "failed";
    row["reason"] = why;
  };
  if (!c.spawn_error.empty()) {
    fail(c.spawn_error);
  } else {
    m["wall_s"] = c.wall_s;
    m["cpu_s"] = c.cpu_s;
    m["peak_rss_mb"] = c.peak_rss_mb;
    if (WIFSIGNALED(c.wait_status)) {
      const int sig = WTERMSIG(c.wait_status);
      row["signal"] = sig;
      fail(strprintf("killed by signal %d (%s)", sig, strsignal(sig)) + (last_line(err_log).empty() ? "" : ": " + last_line(err_log)));
    } else {
      const int st = WEXITSTATUS(c.wait_status);
      row["exit_status"] = st;
      if (st != 0) fail(strprintf("exit status %d: ", st) + (last_line(err_log).empty() ? "(no message)" : last_line(err_log)));
    }
  }

  // What the replay says about itself (also for a failed run: it records what it computed).
  const fs::path summary = dir / "summary.json";
  if (fs::exists(summary, ec)) {
    try {
      std::ifstream f(summary);
      const json s = json::parse(f);
      if (s.contains("timing_ms")) frame_timing(s["timing_ms"], row, m);
      if (s.contains("data_duration_s") && s["data_duration_s"].is_number()) {
        row["data_duration_s"] = s["data_duration_s"];
        const double dur = s["data_duration_s"].get<double>();
        if (c.wall_s > 0.0 && dur > 0.0) m["rtf"] = dur / c.wall_s;
      }
    } catch (const json::exception& e) {
      row["warnings"].push_back(summary.string() + ": not readable as JSON (" + e.what() + ")");
    }
  }

  if (row["status"] == "ok") {
    try {
      Truth truth;
      truth.trajectory = read_trajectory(d.truth);
      truth.name = d.truth;
      const Trajectory est = read_trajectory((dir / "trajectory.csv").string());
      for (const Trajectory* t : std::initializer_list<const Trajectory*>{&*truth.trajectory, &est})
        for (const auto& w : t->warnings) row["warnings"].push_back(w);
      const EvalResult r = evaluate(truth, est, setup.eval);
      const json e = json::parse(format_eval_json(r));
      row["eval"] = e;
      put_eval_metrics(e, m);
      write_eval_errors_csv((dir / "errors.csv").string(), r);
      // The plots' tracks, about the truth's first point (the same origin in every job of the dataset).
      const Eigen::Vector3d o = truth.trajectory->epochs.front().p_ecef;
      write_enu_track((dir / "track_enu.csv").string(), est, o, true);
      write_enu_track((dir.parent_path() / "truth_enu.csv").string(), *truth.trajectory, o, false);
    } catch (const Error& e) {
      fail(std::string("evaluation: ") + e.what());
    }
  }
  row["metrics"] = m;
  write_file_atomically((dir / "bench_row.json").string(), row.dump(2) + "\n");
  return row;
}

}  // namespace gilnav::cli
