// Subcommands of the gilnav command line. Each registers its options on the app and returns the
// action to run when it is chosen; the action returns the process exit status.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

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

// A path to an existing scenario file, or the name of a shipped one (cmd_sim.cpp); throws Error.
std::string resolve_scenario(const std::string& arg);

}  // namespace gilnav::cli
