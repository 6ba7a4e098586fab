// The options `replay` and `rt` share: where the configuration comes from and what overrides it.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "gilnav/core/config.hpp"

namespace gilnav::cli {

struct RunArgs {
  std::string file, dataset, mode, out;
  std::vector<std::string> sets, outages, nmea;
};

// Registers --config, --dataset, --mode, --set, --outage, --nmea, --out on cmd.
void add_run_args(CLI::App* cmd, RunArgs& a);
// The configuration they describe (file, then the dataset's manifest, then --mode, --set, --outage, --nmea).
// Throws Error when neither --config nor --dataset is given.
Config build_run_config(const RunArgs& a);

}  // namespace gilnav::cli
