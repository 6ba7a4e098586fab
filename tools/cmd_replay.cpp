// gilnav replay: run an estimator over recorded data and write the trajectory and a run summary.
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "commands.hpp"
#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/pipeline/dataset_input.hpp"
#include "gilnav/pipeline/replay.hpp"
#include "gilnav/pipeline/run_config.hpp"

namespace gilnav::cli {

void append_to_list(Config& cfg, const std::string& key, const std::vector<std::string>& values, const std::string& flag) {
  if (values.empty()) return;
  std::vector<std::string> all;
  if (cfg.has(key)) {
    Config probe = cfg;
    probe.get(key, all);
  }
  all.insert(all.end(), values.begin(), values.end());
  cfg.set(key, all, flag);
}

Action add_replay_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("replay", "Run an estimator (spp, ppp_static, ppp_kinematic, ppp_ins, lc_ins, ins_only) over recorded data");
  auto file = std::make_shared<std::string>();
  auto dataset = std::make_shared<std::string>();
  auto mode = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  auto outages = std::make_shared<std::vector<std::string>>();
  auto nmea = std::make_shared<std::vector<std::string>>();
  cmd->add_option("--config", *file, "YAML configuration (config/*.yaml); optional with --dataset (defaults)");
  cmd->add_option("--dataset", *dataset, "Simulated dataset folder (gilnav sim --out): its manifest names the inputs");
  cmd->add_option("--mode", *mode, "Estimator mode (same as --set run.mode=MODE)");
  cmd->add_option("--set", *sets, "Override a key: --set run.mode=ppp_static (repeatable; wins over the file)");
  cmd->add_option("--outage", *outages, "Cut all GNSS input in the GPST window TOW0:TOW1 [s of week] (repeatable; adds to run.outages)");
  cmd->add_option("--nmea", *nmea,
                  "NMEA 0183 output: file:PATH, tcp:PORT, tcp:HOST:PORT, udp:HOST:PORT or - (repeatable; adds to output.nmea)");
  cmd->add_option("--out", *out, "Output folder (trajectory.csv, summary.json, config_used.yaml)")->required();
  return [file, dataset, mode, out, sets, outages, nmea]() {
    if (file->empty() && dataset->empty()) throw Error("give --config FILE, --dataset DIR, or both");
    Config cfg = file->empty() ? Config() : Config::from_file(*file);
    if (!dataset->empty()) apply_dataset(cfg, read_dataset_manifest(*dataset));
    if (!mode->empty()) cfg.set("run.mode", *mode, "--mode");
    for (const auto& s : *sets) cfg.set_override(s);
    append_to_list(cfg, "run.outages", *outages, "--outage");
    append_to_list(cfg, "output.nmea", *nmea, "--nmea");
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
