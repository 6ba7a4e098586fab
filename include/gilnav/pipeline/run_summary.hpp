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

// What the real-time loop (`gilnav rt`) saw, per sensor.
struct RtSensorReport {
  long received = 0;         // measurements that reached the loop's buffer
  long fed = 0;              // given to the estimator
  long dropped = 0;          // LiDAR frames dropped when the buffer was full (oldest first)
  long late = 0;             // older than the filter time when taken (rejected)
  long time_back = 0;        // stamps that went back against the sensor's previous one
  long gaps = 0;             // steps beyond rt.gap_report_s
  long deadline_misses = 0;  // arrival -> processed beyond the sensor's deadline
  long producer_waits = 0;   // a full buffer made the sensor wait (IMU, GNSS: never dropped)
  int buffer_capacity = 0, buffer_max_fill = 0;
  double deadline_ms = 0.0;
  double latency_p50_ms = 0.0, latency_p99_ms = 0.0, latency_max_ms = 0.0;  // arrival -> processed
  bool silent_at_end = false;  // no data for rt.silent_after_s before the run ended
};
struct RtReport {
  double speed = 0.0;  // 0: as fast as possible
  bool stopped_by_signal = false;
  long estimator_errors = 0;  // exceptions caught around a feed (the loop went on)
  long health_lines = 0;
  double peak_rss_mb = 0.0;
  std::map<std::string, RtSensorReport> sensors;
};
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
  std::optional<RtReport> realtime;  // `gilnav rt` only
};

// Writes summary.json ("error": null for a run that ran to the end). Text that is not valid UTF-8 (a byte
// of a damaged input file quoted in a warning, a path) is written with U+FFFD in its place. Throws
// Error naming the file and the reason when it cannot be written.
void write_run_summary(const std::string& path, const RunSummary& s);

}  // namespace gilnav
