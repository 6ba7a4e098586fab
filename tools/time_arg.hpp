// Time arguments of the command line (--from / --to of eval and obsstats).
#pragma once

#include <string>

#include "gilnav/core/time.hpp"

namespace gilnav::cli {

// "TOW" (seconds of week, in the GPS week nearest to ref) or "WEEK:TOW"; throws Error naming the flag.
GpsTime parse_time_arg(const std::string& s, const std::string& flag, const GpsTime& ref);

}  // namespace gilnav::cli
