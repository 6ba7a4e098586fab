// gilnav replay: run an estimator over recorded data and write the trajectory and a run summary.
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "commands.hpp"
#include "run_args.hpp"
#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/pipeline/replay.hpp"
#include "gilnav/pipeline/run_config.hpp"

namespace gilnav::cli {

Action add_replay_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("replay", "Run an estimator (spp, ppp_static, ppp_kinematic, ppp_ins, lc_ins, ins_only) over recorded data");
  auto a = std::make_shared<RunArgs>();
  add_run_args(cmd, *a);
  return [a]() {
    Config cfg = build_run_config(*a);
    const auto* out = &a->out;
    const RunConfig rc = RunConfig::load(cfg);
    RunSummary s;
    try {
      s = run_replay(rc, cfg.effective_yaml(), *out);
    } catch (const std::exception&) {
      const std::string summary = *out + "/summary.json";
      std::error_code ec;
      if (std::filesystem::exists(summary, ec))
        std::fprintf(stderr, "gilnav replay: the run failed; %s records the failure and what was computed before it\n",
                     summary.c_str());
      else
        std::fprintf(stderr, "gilnav replay: the run failed and %s could not be written\n", summary.c_str());
      throw;  // main() reports the error and sets the exit status
    }
    std::printf("gilnav replay: mode %s, %d GNSS epochs, %d solved, %d solutions, %.2f s wall (%.2f s reading, real-time factor %.0f); %d warnings\n",
                s.mode.c_str(), s.epochs_read, s.epochs_solved, s.solutions, s.wall_time_s, s.read_time_s, s.realtime_factor,
                s.warnings_total);
    for (size_t i = 0; i < s.warnings.size() && i < 10; ++i) std::fprintf(stderr, "  warning: %s\n", s.warnings[i].c_str());
    if (s.warnings_total > 10) std::fprintf(stderr, "  ... %d more warnings in %s/summary.json\n", s.warnings_total - 10, out->c_str());
    std::printf("wrote %s/trajectory.csv and %s/summary.json\n", out->c_str(), out->c_str());
    return s.solutions > 0 ? 0 : 1;
  };
}

}  // namespace gilnav::cli
