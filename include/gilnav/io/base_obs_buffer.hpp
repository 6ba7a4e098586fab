// The base station's observations for double differencing (gnss/double_difference.hpp): a RINEX
// observation file read forward on demand, so that each rover epoch finds the base epoch of the same time
// while only one base epoch sits in memory.
//
//   BaseObsBuffer base(path);                          // header read here (errors as RinexObsReader)
//   if (const ObsEpoch* b = base.at(rover.time))        // rover epochs in increasing time
//     dd = build_double_differences(rover, *b, ...);
//
// Base epochs before the requested time are passed over (counted: base epochs without a rover epoch);
// event records (flags 2-5) and cycle-slip records (flag 6) are skipped; an epoch that repeats or goes
// back in time is skipped with a warning "file:line: ...". at() returns nullptr when the base has no epoch
// within the tolerance of t (counted), also for a time before the one of a previous call.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "gilnav/core/time.hpp"
#include "gilnav/io/rinex_obs.hpp"

namespace gilnav {

class BaseObsBuffer {
 public:
  // max_time_diff_s: how far a base epoch's time tag may be from the requested time [s] (> 0).
  explicit BaseObsBuffer(const std::string& path, double max_time_diff_s = 0.005);

  // The base epoch within max_time_diff_s of t, or nullptr. Valid until the next call.
  const ObsEpoch* at(const GpsTime& t);

  // APPROX POSITION XYZ of the header [m] (zero when the file has none): the base position unless the
  // configuration gives one (a simulated base writes its exact position there, to 0.1 mm).
  const Eigen::Vector3d& header_position_ecef_m() const { return reader_.header().approx_position_ecef_m; }
  const std::string& path() const { return reader_.path(); }
  // The reader's warnings, then this buffer's (repeated / backward epochs).
  std::vector<std::string> warnings() const;
  int epochs_read() const { return epochs_read_; }        // data epochs read
  int epochs_matched() const { return epochs_matched_; }  // at() calls answered
  int epochs_missing() const { return epochs_missing_; }  // at() calls without a base epoch
  int epochs_unused() const { return epochs_unused_; }    // base epochs passed over

 private:
  bool advance();  // next data epoch into next_; false at the end
  RinexObsReader reader_;
  double tol_s_;
  ObsEpoch next_;
  bool have_next_ = false, done_ = false, next_used_ = false;
  GpsTime last_;
  bool have_last_ = false;
  std::vector<std::string> warnings_;
  int epochs_read_ = 0, epochs_matched_ = 0, epochs_missing_ = 0, epochs_unused_ = 0;
};

}  // namespace gilnav
