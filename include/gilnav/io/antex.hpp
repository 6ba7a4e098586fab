// Antenna phase-centre calibrations: ANTEX 1.4 (IGS, satellite and receiver antennas) and the NGS
// absolute .pcv format (receiver antennas, as in RTKLIB's ngs_abs.pcv).
//
// Units on output: offsets and variations in metres (files give millimetres); angles in degrees.
// Receiver PCO components are north, east, up (local frame at the ARP); satellite PCO components are
// x, y, z of the IGS satellite body frame (centre of mass -> phase centre). PCV grids: zenith (receiver)
// or nadir (satellite) angle from zen1 to zen2 step dzen; azimuth-dependent rows from 0 to 360 step
// dazi (absent when dazi == 0). Sign convention as in both formats: phase centre = reference point +
// PCO; PCV is the additional, direction-dependent part of the phase-centre correction.
//
// Errors: ParseError for a bad header or an antenna block whose grid definition is unusable (then the
// whole file is suspect); a single bad record inside an antenna (bad number, wrong value count) drops
// that antenna and adds a warning "file:line: ...".
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"

namespace gilnav {

// One frequency of one antenna. `code` is the ANTEX frequency code, e.g. "G01", "G02", "E05", "R01".
struct AntennaFrequency {
  std::string code;
  Eigen::Vector3d pco_m{0, 0, 0};      // receiver: N, E, U; satellite: body x, y, z
  std::vector<double> noazi_m;         // PCV vs zenith/nadir angle (zen1..zen2 step dzen)
  // Azimuth-dependent PCV, row-major: rows = azimuths 0, dazi, ..., 360; columns as noazi_m.
  // Empty when the antenna has only NOAZI values.
  std::vector<double> grid_m;
};

struct AntennaCalibration {
  std::string type;     // antenna type (ANTEX columns 1-16, trimmed), e.g. "ASH701945E_M", "BLOCK IIF"
  std::string radome;   // columns 17-20 trimmed, "NONE" when blank; empty for satellites
  std::string serial;   // receiver serial number (blank = type calibration) or satellite "G01"
  std::optional<SatId> sat;  // satellites: PRN from the serial field
  std::string svn;      // satellites: e.g. "G063"
  std::string cospar;
  double dazi_deg = 0.0;
  double zen1_deg = 0.0;
  double zen2_deg = 90.0;
  double dzen_deg = 5.0;
  std::optional<GpsTime> valid_from;   // GPST; none = since ever
  std::optional<GpsTime> valid_until;  // GPST; none = still valid
  std::vector<AntennaFrequency> frequencies;

  bool is_satellite() const { return sat.has_value(); }
  int num_zenith() const;   // columns of the grid
  int num_azimuth() const;  // rows of the grid (0 when NOAZI only)
  bool valid_at(const GpsTime& t) const;
  const AntennaFrequency* frequency(const std::string& code) const;  // nullptr when absent
};

class AntennaSet {
 public:
  std::vector<AntennaCalibration> antennas;
  std::vector<std::string> files;
  std::vector<std::string> warnings;  // "file:line: what"
  char pcv_type = 'A';                // 'A' absolute, 'R' relative (ANTEX header)

  // Satellite antenna valid at t for the PRN; nullptr when none ("not available").
  const AntennaCalibration* find_satellite(SatId sat, const GpsTime& t) const;
  // Receiver antenna by type and radome (blank radome = "NONE"), exact match, type calibrations
  // (blank serial) preferred over individual ones; nullptr when none.
  const AntennaCalibration* find_receiver(const std::string& type, const std::string& radome = "NONE") const;
  // As above from a 20-character IGS antenna name "TYPE(16)RADOME(4)" (RINEX ANT # / TYPE field) or
  // "TYPE RADOME" separated by blanks.
  const AntennaCalibration* find_receiver_name(const std::string& name20) const;

  // The satellites of `wanted` without a satellite antenna valid at t (for the pipeline's warning).
  std::vector<SatId> missing_satellites(const std::vector<SatId>& wanted, const GpsTime& t) const;

  // Appends the antennas of another set (e.g. ANTEX + NGS). Earlier entries win in find_receiver.
  void append(const AntennaSet& other);
};

AntennaSet read_antex(const std::string& path);
AntennaSet read_ngs_pcv(const std::string& path);

}  // namespace gilnav
