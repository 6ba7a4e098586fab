// Subcommands of the gilnav command line. Each registers its options on the app and returns the
// action to run when it is chosen; the action returns the process exit status.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace gilnav::cli {

using Action = std::function<int()>;

Action add_eval_command(CLI::App& app);
Action add_config_command(CLI::App& app);
Action add_replay_command(CLI::App& app);
Action add_sim_command(CLI::App& app);
Action add_obsstats_command(CLI::App& app);
Action add_register_command(CLI::App& app);

}  // namespace gilnav::cli
