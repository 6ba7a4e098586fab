// Shared helpers of the RINEX-family writers (obs, nav, clock, SP3): fixed-width columns, header
// lines with their label in columns 61-80, and the creation date of the PGM / RUN BY / DATE record.
#pragma once

#include <ctime>
#include <string>

namespace gilnav::rinex_text {

// Text of exactly `width` characters (left-justified, cut when longer).
inline std::string col(const std::string& s, size_t width) {
  std::string r = s.substr(0, width);
  r.resize(width, ' ');
  return r;
}

// A header record: content in columns 1-60, label from column 61.
inline std::string header_line(const std::string& content, const char* label) { return col(content, 60) + label + "\n"; }

// "YYYYMMDD HHMMSS UTC" of now (the only non-reproducible field of a written file).
inline std::string current_date_utc() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d %H%M%S UTC", &tm);
  return buf;
}

}  // namespace gilnav::rinex_text
