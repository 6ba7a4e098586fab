// Quality statistics of GNSS observations (in the spirit of teqc / RTKLIB qc, own definitions): epochs,
// epoch interval and gaps, satellites tracked, code observations without a carrier phase, loss-of-lock
// flags, the C/N0 distribution and dual-frequency code availability, per system and over a selection of
// systems. Used by `gilnav obsstats` and to calibrate the urban-canyon simulator against real drives
// (the accumulator takes ObsEpoch records, so simulated epochs are scored without writing RINEX).
//
//   ObservationStatistics s = observation_statistics("rover.obs", opt);   // streams the file
//   ObservationStatisticsAccumulator acc(opt);                            // or epoch by epoch
//   for (const ObsEpoch& ep : epochs) acc.add(ep);
//   ObservationStatistics s = acc.result();
//
// Definitions (one epoch = one data record, flag 0 or 1, inside the window; event records, flags 2-5,
// and cycle-slip records, flag 6, are not epochs; satellites of unselected systems are ignored):
//   - bands. With ObsStatsBands::Primary (the default) only the observations of the primary band of each
//     system count: G 1 (L1), R 1 (G1), E 1 (E1), C 2 and 1 (B1I, B1C), J 1 (L1), S 1 (L1), I 5 (L5);
//     that is RTKLIB's first frequency. With ObsStatsBands::All every band counts.
//   - tracked: a satellite is tracked at an epoch when it has at least one code (C) observation on a
//     counted band. sats_tracked_mean = (satellite-epochs tracked) / epochs, per system and in total
//     (epochs where a system is absent count as 0 for it).
//   - code_without_phase: a counted code observation (each code, e.g. C2L and C2S separately) of band b
//     for which the same satellite has no carrier-phase (L) value of band b, any attribute, at that
//     epoch. code_without_phase_share = code_without_phase / code_obs.
//   - phase_lli: a counted phase observation whose loss-of-lock indicator has bit 0 set (LLI 1, 3, 5, 7).
//     phase_lli_share = phase_lli / phase_obs.
//   - C/N0: the values of the counted S observations that are > 0 (0 means "no value" for several
//     receivers), in dB-Hz, at a resolution of 0.001 dB-Hz. Percentiles interpolate linearly between
//     order statistics (p at rank p (n - 1), numpy's default; the median is p = 0.5). RINEX 3 defines S in
//     dB-Hz; a file whose SIGNAL STRENGTH UNIT is present and not DBHZ gets no C/N0 figures
//     (cn0_unit_ok = false). RINEX 2 S values are receiver dependent and are taken as dB-Hz. The SSI digit
//     is not used (RTKLIB demo5 writes the code/phase standard deviation there).
//   - dual-frequency code: a satellite with code observations on at least two different band digits at an
//     epoch (always over all bands, whatever the band option). sats_dual_freq_code_mean =
//     (satellite-epochs with dual-frequency code) / epochs.
//   - interval_s: the most frequent difference between consecutive epochs (rounded to 1 ms; on a tie the
//     smaller); epoch_gaps: differences > 1.5 interval; missing_epochs: sum over the gaps of
//     round(dt / interval) - 1. span_s = last - first epoch.
//
// JSON (format_observation_statistics_json), stable snake_case keys; shares in [0, 1], null when the
// denominator is 0; C/N0 figures null when there is no value:
//   file, systems ("GREC..."), bands ("primary" | "all"), epochs, first_epoch_gpst, last_epoch_gpst
//   ("YYYY-MM-DD hh:mm:ss.sss", null without epochs), span_s, interval_s, epoch_gaps, missing_epochs,
//   satellites (distinct satellites tracked), sats_tracked_mean, sats_tracked_mean_by_system {"G": ...},
//   sats_dual_freq_code_mean, code_obs, code_without_phase, code_without_phase_share, phase_obs,
//   phase_lli, phase_lli_share, cn0_obs, cn0_median_dbhz, cn0_p10_dbhz, cn0_p90_dbhz, cn0_unit_ok,
//   signal_strength_unit, warnings (number of reader warnings),
//   by_system {"G": {satellites, sats_tracked_mean, sats_dual_freq_code_mean, code_obs,
//   code_without_phase, code_without_phase_share, phase_obs, phase_lli, phase_lli_share, cn0_obs,
//   cn0_median_dbhz, cn0_p10_dbhz, cn0_p90_dbhz}}.
// Systems are listed in the order G R E C J S I: those of the selection declared in the header or seen in
// the data.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"
#include "gilnav/io/rinex_obs.hpp"

namespace gilnav {

enum class ObsStatsBands : uint8_t { Primary, All };

struct ObsStatsOptions {
  std::vector<GnssSystem> systems;  // empty: every system
  std::optional<GpsTime> from;      // window start (inclusive)
  std::optional<GpsTime> to;        // window end (inclusive)
  ObsStatsBands bands = ObsStatsBands::Primary;
};

// "GEC" -> {GPS, Galileo, BeiDou} (duplicates dropped, order kept). Throws Error naming the letter for
// anything that is not one of G R E C J S I; an empty string gives an empty list (every system).
std::vector<GnssSystem> parse_system_letters(const std::string& letters);

// True when `band` (the RINEX band digit, '1'..'9') is a primary band of the system (list above).
bool is_primary_band(GnssSystem system, char band);

// Figures of one system or of the whole selection.
struct ObsStatsGroup {
  int satellites = 0;                  // distinct satellites tracked
  int64_t tracked_sat_epochs = 0;
  int64_t dual_freq_code_sat_epochs = 0;
  int64_t code_obs = 0, code_without_phase = 0;
  int64_t phase_obs = 0, phase_lli = 0;
  int64_t cn0_obs = 0;
  double sats_tracked_mean = 0.0;      // tracked_sat_epochs / epochs (0 without epochs)
  double sats_dual_freq_code_mean = 0.0;
  std::optional<double> code_without_phase_share, phase_lli_share;
  std::optional<double> cn0_median_dbhz, cn0_p10_dbhz, cn0_p90_dbhz;
};

struct ObservationStatistics {
  std::string file;                      // empty when accumulated from epochs
  std::vector<GnssSystem> systems;       // listed systems, order G R E C J S I
  ObsStatsBands bands = ObsStatsBands::Primary;
  int epochs = 0;
  std::optional<GpsTime> first_epoch, last_epoch;
  double span_s = 0.0;
  std::optional<double> interval_s;      // nullopt with fewer than 2 epochs
  int epoch_gaps = 0, missing_epochs = 0;
  ObsStatsGroup total;
  std::array<ObsStatsGroup, kNumGnssSystems> by_system;  // index = GnssSystem
  std::string signal_strength_unit;      // as in the header
  bool cn0_unit_ok = true;               // false: S values not in dB-Hz, no C/N0 figures
  std::vector<std::string> warnings;     // of the reader

  const ObsStatsGroup& system(GnssSystem s) const { return by_system[static_cast<int>(s)]; }
};

class ObservationStatisticsAccumulator {
 public:
  explicit ObservationStatisticsAccumulator(ObsStatsOptions opt = {});
  // Lists the selected systems of the header's observation types (even when they never appear) and
  // takes the SIGNAL STRENGTH UNIT (C/N0 figures only for blank or DBHZ).
  void add_header(const RinexObsHeader& header);
  // One record; event and cycle-slip records (flags 2-6) and epochs outside the window are ignored.
  // Epochs are expected in time order (a difference <= 0 does not enter the interval figures).
  void add(const ObsEpoch& epoch);
  ObservationStatistics result() const;

 private:
  struct Counts {
    int64_t tracked = 0, dual = 0, code = 0, code_nophase = 0, phase = 0, lli = 0;
    std::map<int32_t, int64_t> cn0_mdb;  // C/N0 in 0.001 dB-Hz -> count
    std::array<bool, 100> seen{};        // tracked PRN
  };
  ObsStatsOptions opt_;
  std::array<bool, kNumGnssSystems> selected_{};
  std::array<bool, kNumGnssSystems> listed_{};
  std::array<Counts, kNumGnssSystems> counts_;
  int epochs_ = 0;
  std::optional<GpsTime> first_, last_;
  std::map<int64_t, int> intervals_ms_;  // epoch difference [ms] -> count
  std::vector<double> diffs_s_;
  std::string unit_;
  bool unit_ok_ = true;
};

// Streams the file (plain, gzip, CRINEX; RINEX 2-4). Throws Error when the file cannot be opened and
// ParseError when its header cannot be parsed (both name the file); data warnings go to warnings.
ObservationStatistics observation_statistics(const std::string& path, const ObsStatsOptions& opt = {});
ObservationStatistics observation_statistics(const std::vector<ObsEpoch>& epochs, const ObsStatsOptions& opt = {});

std::string format_observation_statistics_table(const ObservationStatistics& s);
std::string format_observation_statistics_json(const ObservationStatistics& s);  // one line

}  // namespace gilnav
