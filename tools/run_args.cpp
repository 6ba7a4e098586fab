#include "run_args.hpp"

#include "gilnav/core/error.hpp"
#include "commands.hpp"
#include "gilnav/pipeline/dataset_input.hpp"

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

void add_run_args(CLI::App* cmd, RunArgs& a) {
  cmd->add_option("--config", a.file, "YAML configuration (config/*.yaml); optional with --dataset (defaults)");
  cmd->add_option("--dataset", a.dataset, "Simulated dataset folder (gilnav sim --out): its manifest names the inputs");
  cmd->add_option("--mode", a.mode, "Estimator mode (same as --set run.mode=MODE)");
  cmd->add_option("--set", a.sets, "Override a key: --set run.mode=ppp_static (repeatable; wins over the file)");
  cmd->add_option("--outage", a.outages, "Cut all GNSS input in the GPST window TOW0:TOW1 [s of week] (repeatable; adds to run.outages)");
  cmd->add_option("--nmea", a.nmea,
                  "NMEA 0183 output: file:PATH, tcp:PORT, tcp:HOST:PORT, udp:HOST:PORT or - (repeatable; adds to output.nmea)");
  cmd->add_option("--out", a.out, "Output folder (trajectory.csv, summary.json, config_used.yaml)")->required();
}

Config build_run_config(const RunArgs& a) {
  if (a.file.empty() && a.dataset.empty()) throw Error("give --config FILE, --dataset DIR, or both");
  Config cfg = a.file.empty() ? Config() : Config::from_file(a.file);
  if (!a.dataset.empty()) apply_dataset(cfg, read_dataset_manifest(a.dataset));
  if (!a.mode.empty()) cfg.set("run.mode", a.mode, "--mode");
  for (const auto& s : a.sets) cfg.set_override(s);
  append_to_list(cfg, "run.outages", a.outages, "--outage");
  append_to_list(cfg, "output.nmea", a.nmea, "--nmea");
  return cfg;
}

}  // namespace gilnav::cli
