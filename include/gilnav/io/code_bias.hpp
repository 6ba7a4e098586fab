// Code (and phase) signal biases: CODE monthly DCB files (P1-C1, P1-P2, P2-C2 in ns) and Bias-SINEX 1.00
// (OSB/DSB/ISB records of +BIAS/SOLUTION).
//
// Units on output: code biases [s] (files give ns), phase biases [cycles] (unit "cyc"); epochs GPST.
// Observation codes are RINEX 3 codes. CODE DCB legacy names are mapped: GPS P1 -> C1W, C1 -> C1C,
// P2 -> C2W, C2 -> C2L (L2C; for cross-correlation receivers the caller may also want C2D); GLONASS
// P1 -> C1P, C1 -> C1C, P2 -> C2P, C2 -> C2C. A DSB value is bias(obs1) - bias(obs2).
//
// Errors: ParseError when the file is not of the expected kind; single bad records become warnings.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"

namespace gilnav {

enum class BiasKind { DSB, ISB, OSB };

struct SignalBias {
  BiasKind kind = BiasKind::DSB;
  GnssSystem system = GnssSystem::Unknown;
  std::optional<SatId> sat;   // satellite bias; empty for a receiver (station) bias
  std::string station;        // receiver bias: station name (4 or 9 characters, trimmed)
  std::string svn;            // Bias-SINEX SVN field (may be empty)
  std::string obs1, obs2;     // obs2 empty for OSB
  std::optional<GpsTime> start, end;  // validity [start, end); none = open
  bool phase = false;         // unit "cyc"
  double value_s = 0.0;       // code bias [s] (when !phase)
  double value_cyc = 0.0;     // phase bias [cycles] (when phase)
  double sigma = 0.0;         // same unit as the value ([s] or [cycles])

  bool valid_at(const GpsTime& t) const { return (!start || *start <= t) && (!end || t < *end); }
};

class BiasSet {
 public:
  std::vector<SignalBias> biases;
  std::vector<std::string> files;
  std::vector<std::string> warnings;  // "file:line: what"

  // Satellite code DSB bias(obs1) - bias(obs2) [s]; a stored (obs2, obs1) record is negated. With
  // t, only records valid at t count; without, the validity period is ignored (e.g. a monthly DCB
  // used for another month). nullopt when not available.
  std::optional<double> satellite_dsb_s(SatId sat, const std::string& obs1, const std::string& obs2,
                                        const std::optional<GpsTime>& t = std::nullopt) const;
  // Satellite code OSB [s].
  std::optional<double> satellite_osb_s(SatId sat, const std::string& obs,
                                        const std::optional<GpsTime>& t = std::nullopt) const;
  // Receiver code DSB [s] for one system.
  std::optional<double> receiver_dsb_s(const std::string& station, GnssSystem system, const std::string& obs1,
                                       const std::string& obs2, const std::optional<GpsTime>& t = std::nullopt) const;

  bool has(SatId sat) const;
  std::vector<SatId> missing(const std::vector<SatId>& wanted) const;
  void append(const BiasSet& other);
};

// CODE DCB (e.g. P1C12011.DCB). The validity is the month named in the title line when present.
BiasSet read_code_dcb(const std::string& path);
// Bias-SINEX 1.00 (.BIA / .BSX).
BiasSet read_bias_sinex(const std::string& path);

}  // namespace gilnav
