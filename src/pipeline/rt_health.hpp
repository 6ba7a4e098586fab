// The real-time loop's health line: one JSON object per period (buffer fill, counters, latency over the
// period, silent sensors, resident memory), formatted into a fixed buffer (no allocation) and written to
// a file or standard error.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "gilnav/core/time.hpp"
#include "rt_channel.hpp"

namespace gilnav {

// Resident set size now [MB] from /proc/self/statm (read without allocating); 0 when unavailable.
double current_rss_mb();
// Peak resident set size of the process [MB] (getrusage).
double peak_rss_mb();

class RtHealthLog {
 public:
  // path: a file; "-": standard error; "": off. Throws Error when the file cannot be opened.
  explicit RtHealthLog(const std::string& path);
  ~RtHealthLog();
  RtHealthLog(const RtHealthLog&) = delete;
  RtHealthLog& operator=(const RtHealthLog&) = delete;
  // One line; the channels' period histograms are cleared. Called with the loop's mutex held.
  void write(double wall_s, const GpsTime* filter_time, const std::vector<RtChannel*>& channels);
  long lines() const { return lines_; }
  long write_failures() const { return failures_; }

 private:
  FILE* f_ = nullptr;
  bool own_ = false;
  long lines_ = 0, failures_ = 0;
  char buf_[8192];
  char iobuf_[8192];  // the file's stdio buffer
};

}  // namespace gilnav
