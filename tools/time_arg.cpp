#include "time_arg.hpp"

#include <cmath>
#include <string_view>

#include "gilnav/core/error.hpp"
#include "gilnav/io/text_fields.hpp"

namespace gilnav::cli {

GpsTime parse_time_arg(const std::string& s, const std::string& flag, const GpsTime& ref) {
  const size_t colon = s.find(':');
  double tow = 0.0;
  if (colon != std::string::npos) {
    int week = 0;
    if (!parse_int(std::string_view(s).substr(0, colon), week) || !parse_number(std::string_view(s).substr(colon + 1), tow))
      throw Error(flag + ": expected TOW or WEEK:TOW, got '" + s + "'");
    return GpsTime::from_week_tow(week, tow);
  }
  if (!parse_number(s, tow) || tow < 0.0 || tow >= kSecondsPerWeek)
    throw Error(flag + ": expected a time of week in [0, 604800), got '" + s + "'");
  GpsTime best;
  double best_d = 1e300;
  for (int w = ref.week() - 1; w <= ref.week() + 1; ++w) {
    const GpsTime c = GpsTime::from_week_tow(w, tow);
    if (std::abs(c - ref) < best_d) best_d = std::abs(c - ref), best = c;
  }
  return best;
}

}  // namespace gilnav::cli
