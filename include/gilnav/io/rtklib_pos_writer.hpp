// Streaming writer of RTKLIB solution files (.pos), lat/lon/height form, one epoch at a time, in the
// layout RTKLIB's own solution output uses (so that RTKLIB's tools, pos2kml and rtkplot, read it, and
// read_rtklib_pos reads it back):
//   '%' header lines: program, the run's description, the Q legend, the column header
//   %  GPST  latitude(deg) longitude(deg) height(m) Q ns sdn(m) sde(m) sdu(m) sdne(m) sdeu(m) sdun(m) age(s) ratio
//        [vn(m/s) ve(m/s) vu(m/s) sdvn sdve sdvu sdvne sdveu sdvun]   (when the solutions carry velocity)
// Time: GPST, as "yyyy/mm/dd hh:mm:ss.sss" (calendar) or "week tow" (3 decimals of a second).
// Precision: latitude/longitude 1e-9 deg, height and standard deviations 1e-4 m, velocities 1e-5 m/s.
// Q is the SolutionStatus number (RTKLIB's 1 fix .. 6 ppp, 7 dead reckoning); an Unknown status is
// written as 5 (single: a position of unknown kind). The correlations (sdne, sdeu, sdun), age and ratio
// are not known to gilnav's estimators and are written as 0. An epoch without standard deviations
// gets zeros in their place.
#pragma once

#include <memory>
#include <string>

#include "gilnav/io/trajectory.hpp"

namespace gilnav {

class OutputFile;

class RtklibPosWriter {
 public:
  enum class TimeForm { Calendar, WeekTow };
  // description: one header line about the run (e.g. "gilnav replay, mode ppp_ins"). Throws Error when
  // the file cannot be opened.
  RtklibPosWriter(const std::string& path, TimeForm form, bool velocity, const std::string& description);
  ~RtklibPosWriter();
  RtklibPosWriter(const RtklibPosWriter&) = delete;
  RtklibPosWriter& operator=(const RtklibPosWriter&) = delete;

  // Throws Error on a write failure.
  void write(const TrajectoryEpoch& e);
  // Flushes and closes, throwing Error when anything could not be written.
  void close();
  int rows() const { return rows_; }

 private:
  std::unique_ptr<OutputFile> f_;
  std::string path_;
  TimeForm form_;
  bool velocity_;
  int rows_ = 0;
};

}  // namespace gilnav
