#include "gilnav/pipeline/run_config.hpp"

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"

namespace gilnav {

void OutputOptions::load(Config& cfg) {
  cfg.get("output.trajectory_formats", trajectory_formats);
  for (const auto& f : trajectory_formats)
    if (f != "tum" && f != "kitti")
      throw ConfigError(cfg.origin(), "output.trajectory_formats", "unknown format '" + f + "' (tum, kitti)");
}

RunConfig RunConfig::load(Config& cfg) {
  RunConfig rc;
  rc.output.load(cfg);
  rc.eval.load(cfg);
  cfg.require_all_used();
  return rc;
}

}  // namespace gilnav
