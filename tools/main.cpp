// gilnav: command line of the navigation engine. Library errors arrive as exceptions and leave here as
// one message on stderr and a non-zero exit status.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <map>

#include "commands.hpp"
#include "gilnav/core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"gilnav: GNSS PPP / IMU / LiDAR navigation engine"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "gilnav 0.1.0");
  std::map<std::string, gilnav::cli::Action> actions;
  actions["eval"] = gilnav::cli::add_eval_command(app);
  actions["config"] = gilnav::cli::add_config_command(app);
  actions["replay"] = gilnav::cli::add_replay_command(app);
  actions["sim"] = gilnav::cli::add_sim_command(app);
  actions["obsstats"] = gilnav::cli::add_obsstats_command(app);
  actions["register"] = gilnav::cli::add_register_command(app);
  actions["lidarstats"] = gilnav::cli::add_lidarstats_command(app);
  actions["rt"] = gilnav::cli::add_rt_command(app);
  actions["bench"] = gilnav::cli::add_bench_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  for (auto* sub : app.get_subcommands()) {
    try {
      const int status = actions.at(sub->get_name())();
      // Output that could not be written (full disk, closed pipe) must not end with status 0.
      errno = 0;
      if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
        std::fprintf(stderr, "gilnav %s: error: cannot write to standard output (%s)\n", sub->get_name().c_str(),
                     errno ? std::strerror(errno) : "write error");
        return 1;
      }
      return status;
    } catch (const gilnav::Error& e) {
      std::fprintf(stderr, "gilnav %s: error: %s\n", sub->get_name().c_str(), e.what());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "gilnav %s: internal error: %s\n", sub->get_name().c_str(), e.what());
      return 3;
    }
  }
  return 2;
}
