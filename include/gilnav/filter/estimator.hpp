// The push-style interface every estimator implements (GNSS-only SPP/PPP, the INS filters, later the
// LiDAR filter and the factor graph), so that one replay loop, and later the real-time loop, drives
// them all: measurements are fed one at a time in time order, solutions are published to a sink as
// they are made. Estimators never read files and keep their memory bounded however long the run.
//
// What an estimator did is reported in EstimatorStats: per updater the accepted and rejected updates
// (by reason) and the normalised innovation squared (NIS) against its chi-square bounds; rejected
// observations and input records by reason; epochs without a solution by reason; warnings.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "gilnav/io/imu_file.hpp"
#include "gilnav/io/position_fix.hpp"
#include "gilnav/io/trajectory.hpp"

namespace gilnav {

struct ObsEpoch;
struct LidarSweep;

// Receives each solution as it is made (the streaming trajectory writer, an NMEA output, a test).
class SolutionSink {
 public:
  virtual ~SolutionSink() = default;
  virtual void publish(const TrajectoryEpoch& e) = 0;
};

// Statistics of one updater (one measurement type).
struct UpdaterStats {
  int applied = 0;
  std::map<std::string, int> rejected;  // reason -> count
  // NIS of the applied updates: sum, count, and how many fell inside the two-sided 95 % chi-square
  // interval of their degrees of freedom (a consistent filter: about 95 %).
  double nis_sum = 0.0;
  double dof_sum = 0.0;
  int nis_count = 0;
  int nis_inside_95 = 0;
  void add_nis(double nis, int dof);
};

// Told about every update as it is made (the replay's updates.csv, for tuning and debugging): the
// time, the updater, its outcome, the NIS and its degrees of freedom (0 when not computed).
class UpdateListener {
 public:
  virtual ~UpdateListener() = default;
  virtual void on_update(const GpsTime& t, const std::string& updater, const std::string& outcome, double nis, int dof) = 0;
};

struct EstimatorStats {
  std::map<std::string, UpdaterStats> updaters;     // "ppp", "position", "zupt", "nhc", ...
  std::map<std::string, int> rejections;            // observations by reason
  std::map<std::string, int> input_rejections;      // measurement records not used, by reason
  std::map<std::string, int> epoch_failures;        // epochs without a solution, by reason
  std::map<std::string, double> mean_sats_per_system;  // satellites used per solved epoch
  // Processing times [ms] of the heavier steps, e.g. "lidar_frame_mean_ms", "lidar_frame_p99_ms" (one
  // LiDAR frame: preparation, de-skew, features, correspondences, update).
  std::map<std::string, double> timing_ms;
  int solutions = 0;                                // published
  std::vector<std::string> warnings;
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  // A measurement type the estimator does not use is ignored (counted in input_rejections).
  virtual void feed(const ImuRecord& imu);
  virtual void feed(const ObsEpoch& epoch);
  virtual void feed(const PositionFix& fix);
  virtual void feed(const LidarSweep& sweep);
  // End of the input: measurements waiting for the next IMU sample are processed or dropped (counted).
  virtual void finish() {}
  virtual EstimatorStats stats() const = 0;
  // Which optional trajectory columns the published solutions carry (for the writers' header).
  virtual bool publishes_velocity() const { return false; }
  virtual bool publishes_attitude() const { return false; }

  void set_sink(SolutionSink* sink) { sink_ = sink; }
  void set_update_listener(UpdateListener* l) { listener_ = l; }

 protected:
  void publish(const TrajectoryEpoch& e) {
    if (sink_) sink_->publish(e);
  }
  std::map<std::string, int> ignored_;  // input types not used by this estimator
  UpdateListener* listener_ = nullptr;

 private:
  SolutionSink* sink_ = nullptr;
};

}  // namespace gilnav
