// RINEX clock files, versions 2.x / 3.00-3.04 ("RINEX Extensions to Handle Clock Information").
// AS (satellite) records are kept per satellite; AR (receiver) records are kept per station name
// when requested; AR/CR/DR/MS records are otherwise skipped. The 3.04 layout (9-character names) is
// read as well: after the 3-character satellite id the record is read field by field.
//
// Units on output: clock bias [s] (RINEX clock values are seconds), its sigma [s], rate [s/s];
// epochs in GPST (converted from TIME SYSTEM ID; GPS assumed when absent). The satellite clocks
// include no relativistic periodic term.
//
// Errors: ParseError for a bad header (no RINEX VERSION / TYPE, not a clock file, no END OF HEADER);
// a bad record becomes a warning "file:line: ..." and is skipped; a file cut short (plain text cut in
// a record, or a truncated gzip stream) keeps everything read before the cut and adds a warning.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"

namespace gilnav {

struct ClockSample {
  GpsTime t;             // GPST
  double bias_s = 0.0;   // clock bias
  double sigma_s = 0.0;  // 0 when not given
};

struct RinexClockHeader {
  double version = 0.0;       // e.g. 3.00
  std::string time_system;    // "GPS" when the file has no TIME SYSTEM ID
  std::string analysis_center;
  std::vector<std::string> pcvs_applied;   // "SYS / PCVS APPLIED" lines (trimmed)
  std::vector<std::string> dcbs_applied;   // "SYS / DCBS APPLIED" lines (trimmed)
  std::vector<std::string> data_types;     // "# / TYPES OF DATA": AR, AS, ...
};

struct RinexClockReadOptions {
  bool keep_receivers = false;  // keep AR records (station clocks)
};

struct RinexClockData {
  RinexClockHeader header;
  std::map<SatId, std::vector<ClockSample>> satellites;    // sorted by time, unique epochs
  std::map<std::string, std::vector<ClockSample>> receivers;  // by 4/9-char station name (if kept)
  std::vector<std::string> files;
  std::vector<std::string> warnings;  // "file:line: what"

  bool has(SatId sat) const { return satellites.count(sat) != 0; }
  std::vector<SatId> satellite_ids() const;
  std::vector<SatId> missing(const std::vector<SatId>& wanted) const;
};

RinexClockData read_rinex_clock(const std::string& path, const RinexClockReadOptions& opt = {});
// Several files (consecutive days) joined; duplicate epochs: the later file wins.
RinexClockData read_rinex_clock(const std::vector<std::string>& paths, const RinexClockReadOptions& opt = {});

}  // namespace gilnav
