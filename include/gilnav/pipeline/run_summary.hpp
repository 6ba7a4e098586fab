// What a replay did (summary.json): epochs read and solved, observations and input records rejected by
// reason, per updater the applied and rejected updates and the NIS, outages, timing, warnings, and the
// error that stopped the run early if one did.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gilnav/filter/estimator.hpp"
#include "gilnav/io/byte_output.hpp"

namespace gilnav {

// One output of a run (pipeline/solution_outputs.hpp): a file with the records written to it, or an
// NMEA stream with its counters (summary.json "outputs").
struct OutputReport {
  std::string output;  // path or URI
  std::string format;  // csv, tum, kitti, pos, kml, nmea
  long long records = 0;  // rows (files), track epochs (kml), sentences written (nmea)
  std::optional<ByteOutputStats> stream;  // nmea outputs
};

struct RunSummary {
  std::string mode;
  int epochs_read = 0;     // observation epochs in the span (data epochs)
  int epochs_solved = 0;   // with a position written
  int epochs_skipped = 0;  // outside the span / interval, events, duplicates, backwards
  std::map<std::string, double> mean_sats_per_system;  // "G": mean satellites used per solved epoch
  std::map<std::string, double> timing_ms;             // the estimator's step timings (EstimatorStats::timing_ms)
  std::map<std::string, int> rejections;               // reason -> count (observations)
  std::map<std::string, int> epoch_failures;           // reason -> count (epochs without a solution)
  std::vector<std::string> warnings;                   // reader and product warnings (first 200)
  int warnings_total = 0;
  double wall_time_s = 0.0;
  double read_time_s = 0.0;  // products + observation parsing share (measured separately)
  // Every mode (the streaming replay):
  int solutions = 0;          // trajectory rows written
  int imu_records = 0;        // fed to the estimator
  int position_fixes = 0;     // fed to the estimator
  std::map<std::string, UpdaterStats> updates;      // per updater: applied, rejected by reason, NIS
  std::map<std::string, int> input_rejections;      // input records not used, by reason
  std::vector<std::pair<double, double>> outages;   // run.outages (GPST tow windows)
  std::map<std::string, int> outage_dropped;        // GNSS epochs / fixes cut by them
  double data_duration_s = 0.0;  // span of the solutions
  double realtime_factor = 0.0;  // data_duration_s / wall_time_s
  std::vector<OutputReport> outputs;  // every output written (summary.json "outputs")
  std::string error;             // what stopped the run early (empty: it ran to the end)
};

// Writes summary.json ("error": null for a run that ran to the end). Text that is not valid UTF-8 (a byte
// of a damaged input file quoted in a warning, a path) is written with U+FFFD in its place. Throws
// Error naming the file and the reason when it cannot be written.
void write_run_summary(const std::string& path, const RunSummary& s);

}  // namespace gilnav
