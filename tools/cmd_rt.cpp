// gilnav rt: the real-time loop over recorded data (sensors paced at --speed times real time), with the
// outputs of `replay` plus DIR/health.jsonl. SIGINT / SIGTERM end it cleanly (complete files).
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "commands.hpp"
#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/pipeline/realtime.hpp"
#include "gilnav/pipeline/run_config.hpp"
#include "run_args.hpp"

namespace gilnav::cli {
namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");
extern "C" void on_stop_signal(int) { g_stop.store(true); }

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);  // a client that goes away is an error of that output, not of the run
}

}  // namespace

Action add_rt_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("rt", "Run an estimator as a real-time unit: sensors paced at --speed times real time, fixed buffers, health log");
  auto a = std::make_shared<RunArgs>();
  auto speed = std::make_shared<std::string>();
  add_run_args(cmd, *a);
  cmd->add_option("--speed", *speed, "Pace: X times real time (default rt.speed, 1); 'max' or 0: as fast as the estimator allows, nothing dropped");
  return [a, speed]() {
    Config cfg = build_run_config(*a);
    if (!speed->empty()) {
      const std::string v = *speed == "max" ? std::string("0") : *speed;
      char* e = nullptr;
      const double x = std::strtod(v.c_str(), &e);
      if (e == v.c_str() || *e != '\0' || !(x >= 0.0)) throw Error("--speed: '" + *speed + "' is not a number >= 0 or 'max'");
      cfg.set("rt.speed", v, "--speed");
      (void)x;
    }
    const RunConfig rc = RunConfig::load(cfg);
    install_stop_handlers();
    RunSummary s;
    try {
      s = run_realtime(rc, cfg.effective_yaml(), a->out, &g_stop);
    } catch (const std::exception&) {
      std::error_code ec;
      std::fprintf(stderr, "gilnav rt: the run failed; %s\n",
                   std::filesystem::exists(a->out + "/summary.json", ec) ? "summary.json records the failure and what was computed before it"
                                                                        : "summary.json could not be written");
      throw;
    }
    const RtReport& r = *s.realtime;
    char speed_text[32] = "max";
    if (r.speed > 0) std::snprintf(speed_text, sizeof speed_text, "%gx", r.speed);
    std::printf("gilnav rt: mode %s, speed %s, %d solutions, %.2f s wall, real-time factor %.1f%s\n", s.mode.c_str(), speed_text,
                s.solutions, s.wall_time_s, s.realtime_factor, r.stopped_by_signal ? " (stopped by a signal)" : "");
    std::printf("  %-6s %9s %9s %8s %6s %8s %9s %9s %9s\n", "sensor", "received", "fed", "dropped", "late", "misses", "p50_ms", "p99_ms", "max_ms");
    for (const auto& kv : r.sensors) {
      const RtSensorReport& q = kv.second;
      std::printf("  %-6s %9ld %9ld %8ld %6ld %8ld %9.3f %9.3f %9.3f\n", kv.first.c_str(), q.received, q.fed, q.dropped, q.late, q.deadline_misses,
                  q.latency_p50_ms, q.latency_p99_ms, q.latency_max_ms);
    }
    for (size_t i = 0; i < s.warnings.size() && i < 10; ++i) std::fprintf(stderr, "  warning: %s\n", s.warnings[i].c_str());
    if (s.warnings_total > 10) std::fprintf(stderr, "  ... %d more warnings in %s/summary.json\n", s.warnings_total - 10, a->out.c_str());
    std::printf("wrote %s/trajectory.csv, %s/summary.json and the health log\n", a->out.c_str(), a->out.c_str());
    return s.solutions > 0 ? 0 : 1;
  };
}

}  // namespace gilnav::cli
