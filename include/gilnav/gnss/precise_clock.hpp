// Precise satellite clocks: RINEX clock samples (typically 30 s) interpolated linearly, with the SP3
// clock as fallback for satellites absent from the clock file.
//
// Units: clock bias [s] (satellite clock minus GPST; the relativistic periodic term is NOT
// included, the caller adds it), rate [s/s]. Times GPST.
//
// Availability (never an exception): exact at a sample; linear between two samples no more than
// max_gap_factor * interval apart (interval = the satellite's most common sample spacing); beyond the
// first/last sample only up to max_extrapolation_s (default 1 s, enough for the signal travel time
// before the first epoch of a day) with the rate of the nearest two samples; otherwise nullopt.
// A satellite present in the clock file is served only from it (no mixing of clock sources within a
// satellite); the SP3 fallback applies to satellites that the clock file lacks.
#pragma once

#include <optional>
#include <unordered_map>
#include <vector>

#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"
#include "gilnav/io/rinex_clock.hpp"

namespace gilnav {

class PreciseOrbit;

struct PreciseClockOptions {
  double max_gap_factor = 1.5;
  double max_extrapolation_s = 1.0;
};

class PreciseClock {
 public:
  PreciseClock() = default;
  // `sp3_fallback` may be null; if given it must outlive this object.
  explicit PreciseClock(const RinexClockData& clk, const PreciseOrbit* sp3_fallback = nullptr,
                        const PreciseClockOptions& opt = {});
  // SP3 clocks only.
  explicit PreciseClock(const PreciseOrbit* sp3, const PreciseClockOptions& opt = {});

  std::optional<double> dt_s(SatId sat, const GpsTime& t) const;
  // Clock rate [s/s] of the bracketing samples; nullopt where dt_s is.
  std::optional<double> rate(SatId sat, const GpsTime& t) const;

  bool has(SatId sat) const;  // in the clock file or (with fallback) in the SP3
  std::vector<SatId> missing(const std::vector<SatId>& wanted) const;
  std::vector<SatId> satellites() const;

 private:
  struct Series {
    std::vector<GpsTime> t;
    std::vector<double> bias_s;
    double interval_s = 30.0;
  };
  // Bracketing sample index pair (i, j) with weights for t, or false.
  bool locate(const Series& s, const GpsTime& t, size_t* i, size_t* j) const;

  std::unordered_map<SatId, Series> series_;
  const PreciseOrbit* sp3_ = nullptr;
  PreciseClockOptions opt_;
};

}  // namespace gilnav
