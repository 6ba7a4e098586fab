// gilnav sim: generate a simulated dataset (GNSS + IMU + LiDAR + truth) from a scenario.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/sim/dataset.hpp"
#include "gilnav/sim/scenario.hpp"

#ifndef GILNAV_SCENARIO_DIR
#define GILNAV_SCENARIO_DIR "config/scenarios"
#endif

namespace gilnav::cli {
namespace {

namespace fs = std::filesystem;

}  // namespace

// A path to an existing file, or a shipped scenario name: ./config/scenarios/NAME.yaml, then the
// source tree's config/scenarios.
std::string resolve_scenario(const std::string& arg) {
  if (fs::is_regular_file(arg)) return arg;
  for (const fs::path& dir : {fs::path("config/scenarios"), fs::path(GILNAV_SCENARIO_DIR)}) {
    const fs::path p = dir / (arg + ".yaml");
    if (fs::is_regular_file(p)) return p.string();
  }
  std::string names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(GILNAV_SCENARIO_DIR, ec))
    if (e.path().extension() == ".yaml") names += (names.empty() ? "" : ", ") + e.path().stem().string();
  throw Error("scenario '" + arg + "': no such file and no shipped scenario of that name" +
              (names.empty() ? std::string() : " (shipped: " + names + ")"));
}


Action add_sim_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("sim", "Simulate a dataset (GNSS RINEX + products, IMU, LiDAR PCD, truth) from a scenario");
  auto scenario = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto seed = std::make_shared<long long>(-1);
  auto sets = std::make_shared<std::vector<std::string>>();
  cmd->add_option("--scenario", *scenario, "Scenario YAML file, or the name of a shipped one (config/scenarios/NAME.yaml)")
      ->required();
  cmd->add_option("--seed", *seed, "Master seed (overrides scenario.seed): another seed, another city and noise")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--set", *sets, "Override a key: --set scenario.duration_s=300 (repeatable)");
  auto print = std::make_shared<bool>(false);
  cmd->add_option("--out", *out, "Output folder (manifest.yaml, truth.csv, imu.csv, gnss/, lidar/)");
  cmd->add_flag("--print-scenario", *print,
                "Print the effective scenario (every key with its value or default) and exit without simulating");
  return [scenario, out, seed, sets, print]() {
    const auto t0 = std::chrono::steady_clock::now();
    const std::string path = resolve_scenario(*scenario);
    Config cfg = Config::from_file(path);
    for (const auto& s : *sets) cfg.set_override(s);
    const Scenario sc = Scenario::load(cfg, *seed);
    if (*print) {
      std::printf("# effective scenario of %s (seed %llu)\n%s", path.c_str(), static_cast<unsigned long long>(sc.seed),
                  cfg.effective_yaml().c_str());
      return 0;
    }
    if (out->empty()) throw Error("--out DIR is required (or --print-scenario)");
    std::printf("gilnav sim: scenario %s (%s), seed %llu, %.0f s\n", sc.name.c_str(), path.c_str(),
                static_cast<unsigned long long>(sc.seed), sc.duration_s);
    const DatasetResult r = write_sim_dataset(sc, cfg.effective_yaml(), *out, [](const std::string& m) {
      std::printf("  %s\n", m.c_str());
      std::fflush(stdout);
    });
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const RealismFigures& f = r.realism;
    std::printf("realism (means per epoch)   above mask    LOS   NLOS  blocked\n");
    for (const auto& [sys, c] : f.sats_by_system)
      std::printf("  %-24s %10.1f %6.1f %6.1f %8.1f\n", sys.c_str(), c.above_mask, c.los, c.nlos, c.blocked);
    std::printf("  PDOP mean %.2f, median %.2f, p90 %.2f, max %.2f; above 6 in %.1f %% of epochs\n", f.pdop_mean,
                f.pdop_median, f.pdop_p90, f.pdop_max, 100.0 * f.pdop_above_6_share);
    std::printf("  epochs with < 4 LOS satellites: %.1f %%; NLOS extra path median %.1f m, p90 %.1f m\n",
                100.0 * f.epochs_lt4_los_share, f.nlos_delay_median_m, f.nlos_delay_p90_m);
    if (r.lidar_scans > 0)
      std::printf("  LiDAR: %d scans, points per scan mean %.0f (min %.0f, max %.0f)\n", r.lidar_scans,
                  f.lidar_points_per_scan_mean, f.lidar_points_per_scan_min, f.lidar_points_per_scan_max);
    std::printf("time:");
    for (const auto& [part, s] : r.seconds) std::printf(" %s %.1f s,", part.c_str(), s);
    std::printf(" total %.1f s\n", wall);
    std::printf("wrote %s/manifest.yaml\n", out->c_str());
    return 0;
  };
}

}  // namespace gilnav::cli
