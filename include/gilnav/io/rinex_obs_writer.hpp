// RINEX 3.04 observation files from the structs of rinex_obs.hpp (the inverse of RinexObsReader).
//
//   write_rinex_obs(path, header, epochs);     // whole file
//   RinexObsWriter w(path, header);            // streaming: one epoch per write(), then close()
//   for (...) w.write(epoch);
//   w.close();
//
// Layout (RINEX 3.04, section 5 and tables A1-A3):
//   - header: RINEX VERSION / TYPE (always 3.04, system letter of header.system_char), PGM / RUN BY /
//     DATE (empty program -> "gilnav", empty date -> the current UTC time), COMMENT, MARKER NAME /
//     NUMBER / TYPE, OBSERVER / AGENCY, REC # / TYPE / VERS, ANT # / TYPE, APPROX POSITION XYZ,
//     ANTENNA: DELTA H/E/N, SYS / # / OBS TYPES (13 codes a line, continuation lines), SIGNAL STRENGTH
//     UNIT, INTERVAL, TIME OF FIRST OBS (from the header, else from the first epoch written), TIME OF
//     LAST OBS (when the header has it), SYS / DCBS|PCVS APPLIED, SYS / SCALE FACTOR (factors != 1),
//     SYS / PHASE SHIFT, GLONASS SLOT / FRQ # (8 slots a line; when any FCN is known), GLONASS
//     COD/PHS/BIS (blank when unknown, written whenever GLONASS types exist), LEAP SECONDS, # OF
//     SATELLITES (when > 0), END OF HEADER;
//   - epoch record "> yyyy mm dd hh mm ss.sssssss  f nnn" (F11.7 seconds, receiver clock offset F15.12
//     when has_rx_clock), one line per satellite with the header's code order for its system, each
//     observation F14.3 + LLI digit + SSI digit (blank for 0), blank fields for missing observations,
//     trailing blanks removed. Event records (flags 2-5) are written with their special_records.
//
// Times: ObsEpoch::time is GPST; the file is written in header.time_system (GPS, GAL, QZS, IRN: same
// scale; BDT = GPST - 14 s; GLO and UTC: UTC through the leap-second table), rounded to 1e-7 s.
// Values are multiplied by the header's scale_factors (where != 1) as the reader divides by them.
//
// Errors: gilnav::Error naming the path when the file cannot be opened or written, or when an epoch
// cannot be represented (satellite of a system without observation types, a code absent from the
// system's header list, a value that does not fit F14.3). The writer never prints.
#pragma once

#include <fstream>
#include <string>
#include <vector>

#include "gilnav/io/rinex_obs.hpp"

namespace gilnav {

class RinexObsWriter {
 public:
  // Opens (truncates) the file. The header is written with the first epoch (or by close()), so that
  // TIME OF FIRST OBS can come from the first epoch when the header has none.
  RinexObsWriter(const std::string& path, const RinexObsHeader& header);
  ~RinexObsWriter();  // closes; errors in the destructor are swallowed: call close() to see them
  RinexObsWriter(const RinexObsWriter&) = delete;
  RinexObsWriter& operator=(const RinexObsWriter&) = delete;

  void write(const ObsEpoch& epoch);
  // Writes the header if not done, flushes and closes; throws Error on a write failure.
  void close();
  const std::string& path() const { return path_; }
  int epochs_written() const { return epochs_; }

 private:
  void write_header(const ObsEpoch* first);
  void check(const char* what);

  std::string path_;
  RinexObsHeader header_;
  std::ofstream out_;
  bool header_written_ = false;
  bool closed_ = false;
  int epochs_ = 0;
};

void write_rinex_obs(const std::string& path, const RinexObsHeader& header, const std::vector<ObsEpoch>& epochs);

// Epoch formatting shared with tests: GPST -> calendar in the file's time system, rounded to 1e-7 s
// (the whole seconds of `second` are exact, the fraction is n * 1e-7).
CalendarTime rinex_obs_calendar(const GpsTime& t, RinexTimeSystem ts);

}  // namespace gilnav
