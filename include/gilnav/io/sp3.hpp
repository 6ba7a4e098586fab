// SP3-c / SP3-d precise orbit files (IGS format description, "The Extended Standard Product 3 Orbit
// Format"), one file or several joined (e.g. the previous day for interpolation across midnight).
//
// Units on output: positions [m] of the satellite centre of mass in the file's terrestrial frame
// (ITRF/IGS realisation, ECEF), velocities [m/s], clocks [s], clock rates [s/s]; epochs in GPST
// (converted from the header time system). The SP3 clock includes no relativistic periodic term.
//
// Missing values: a position with any component written 0.000000 (the spec's bad/absent marker) is
// dropped; a clock >= 999999 (999999.999999) is NaN; an all-zero velocity record is ignored.
//
// Errors: ParseError for a structurally bad header (first line not #c/#d, unreadable epoch/
// interval lines); a single bad record (malformed epoch line, bad P/V line) becomes a warning
// "file:line: ..." and the reader skips it (records after a malformed epoch line are skipped up to
// the next good epoch line), the rest is read.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"

namespace gilnav {

struct Sp3Header {
  char version = 'c';          // 'a'..'d'
  bool has_velocity = false;   // 'V' in line 1: V records follow the P records
  GpsTime first_epoch;         // GPST
  int num_epochs = 0;          // as declared in line 1
  double interval_s = 0.0;     // nominal sample interval (line 2)
  std::string coord_system;    // e.g. "IGb14"
  std::string orbit_type;      // e.g. "FIT"
  std::string agency;          // e.g. "GRGS"
  std::string time_system;     // "GPS", "GLO", "GAL", "UTC", "TAI", "BDT", ... (%c line; "GPS" if blank)
  std::vector<SatId> satellites;  // the '+' satellite list
};

struct Sp3Sample {
  GpsTime t;                          // GPST
  Eigen::Vector3d p_ecef_m{0, 0, 0};  // centre of mass, ECEF
  double clock_s = 0.0;               // NaN when missing (999999.999999)
  bool has_velocity = false;
  Eigen::Vector3d v_ecef_mps{0, 0, 0};
  double clock_rate = 0.0;            // [s/s], NaN when missing
  bool clock_event = false;           // 'E' flag (discontinuity)
  bool maneuver = false;              // 'M' flag
  bool predicted = false;             // orbit 'P' flag
};

struct Sp3Data {
  Sp3Header header;                   // header of the first file read
  std::vector<std::string> files;     // paths read, in order
  // Per satellite, samples sorted by time, unique epochs. A satellite whose position is missing at
  // an epoch has no sample there (its clock at that epoch is then lost as well).
  std::map<SatId, std::vector<Sp3Sample>> samples;
  std::vector<std::string> warnings;  // "file:line: what"

  bool has(SatId sat) const { return samples.count(sat) != 0; }
  std::vector<SatId> satellites() const;
  // The satellites of `wanted` that have no sample at all (for the pipeline's warning).
  std::vector<SatId> missing(const std::vector<SatId>& wanted) const;
};

// Reads one SP3 file (plain or gzip).
Sp3Data read_sp3(const std::string& path);

// Reads several SP3 files and joins them. Epochs present in two files (the seam) are kept once:
// the sample of the file listed later wins; a warning is added when the two positions differ by
// more than 1 m. All files must use the same sample interval, else a warning is added (the first
// file's header is kept).
Sp3Data read_sp3(const std::vector<std::string>& paths);

// Appends `more` into `into` with the rules of the multi-file read_sp3.
void merge_sp3(Sp3Data& into, const Sp3Data& more);

}  // namespace gilnav
