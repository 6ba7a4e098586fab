// Every module's options, loaded from one configuration in one place. A key no module reads is an
// error (Config::require_all_used), so a typo never passes silently.
#pragma once

#include <string>
#include <vector>

#include "gilnav/eval/evaluation.hpp"

namespace gilnav {

class Config;

struct OutputOptions {
  // Trajectory files written next to trajectory.csv (always written): tum, kitti.
  std::vector<std::string> trajectory_formats{"tum"};
  void load(Config& cfg);  // key: output.trajectory_formats
};

struct RunConfig {
  OutputOptions output;
  EvalOptions eval;

  // Reads every module's section and rejects unknown keys. Throws ConfigError naming key and file:line.
  static RunConfig load(Config& cfg);
};

}  // namespace gilnav
