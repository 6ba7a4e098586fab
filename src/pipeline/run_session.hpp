// One run's inputs, estimator and outputs, shared by the batch replay (replay.cpp) and the real-time
// loop (realtime_loop.cpp), so that the two differ only in how measurements reach the estimator. The
// members hold everything computed so far: a failure at any point still writes the trajectory rows
// made and the summary with the failure (finish_summary, then write_run_summary).
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gilnav/filter/estimator.hpp"
#include "gilnav/io/rinex_obs.hpp"
#include "gilnav/pipeline/gnss_products.hpp"
#include "gilnav/pipeline/measurement_sources.hpp"
#include "gilnav/pipeline/run_summary.hpp"
#include "gilnav/pipeline/solution_outputs.hpp"

namespace gilnav {

struct RunConfig;
class UpdateLog;
class BaseObsBuffer;

struct RunSession {
  using Clock = std::chrono::steady_clock;
  RunSession(const RunConfig& c, const std::string& dir);
  ~RunSession();

  // Opens the input files of the mode (throws Error when one is missing or unreadable).
  void open_inputs();
  void make_estimator();
  // Every output (SolutionOutputs: trajectory files, NMEA streams); updates.csv when output.update_log.
  void open_writers();
  // Closes the writers (throws Error when a file could not be written).
  void close_outputs();
  // Collects what the sources and the estimator counted into sum.
  void finish_summary();

  const RunConfig& cfg;
  const std::string& out_dir;
  const Clock::time_point t_start = Clock::now();
  RunSummary sum;
  OutageWindows outages;
  std::optional<GnssProducts> products;
  std::unique_ptr<RinexObsReader> reader;
  std::unique_ptr<BaseObsBuffer> base_obs;  // fgo.factors.gnss dd
  std::vector<std::unique_ptr<MeasurementSource>> sources;
  GnssObsSource* obs_source = nullptr;
  ImuSource* imu_source = nullptr;
  std::unique_ptr<Estimator> est;
  std::unique_ptr<SolutionOutputs> sink;
  std::unique_ptr<UpdateLog> update_log;
  std::vector<std::string> loop_warnings;  // the run's own events (a sensor silent, a time jump, outputs not complete)
};

// Runs body(session) between the common start (output folder, config_used.yaml, inputs, estimator,
// writers) and end (outputs closed, summary.json): a failure inside keeps what was computed and
// rethrows after writing the summary with the error.
RunSummary run_session(const RunConfig& cfg, const std::string& config_yaml, const std::string& out_dir,
                       const std::function<void(RunSession&)>& body);

}  // namespace gilnav
