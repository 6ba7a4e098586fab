// Subcommands of the gilnav command line. Each registers its options on the app and returns the
// action to run when it is chosen; the action returns the process exit status.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace gilnav {
class Config;
}

namespace gilnav::cli {

using Action = std::function<int()>;

Action add_eval_command(CLI::App& app);
Action add_config_command(CLI::App& app);
Action add_replay_command(CLI::App& app);
Action add_sim_command(CLI::App& app);
Action add_obsstats_command(CLI::App& app);
Action add_register_command(CLI::App& app);
Action add_lidarstats_command(CLI::App& app);
Action add_rt_command(CLI::App& app);
Action add_bench_command(CLI::App& app);

// Appends the values of a repeatable flag (--outage, --nmea) to the list key they add to (run.outages,
// output.nmea), after what the file and --set gave it (run_args.cpp).
void append_to_list(Config& cfg, const std::string& key, const std::vector<std::string>& values, const std::string& flag);

// A path to an existing scenario file, or the name of a shipped one (cmd_sim.cpp); throws Error.
std::string resolve_scenario(const std::string& arg);

}  // namespace gilnav::cli
