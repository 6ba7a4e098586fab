// The replay's input streams: each turns a file into time-stamped measurements, one at a time, and
// pushes the next one into an estimator. The replay merges them by time (the same loop a real-time
// source will drive). GNSS sources drop what falls into an outage window (run.outages).
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gilnav/core/time.hpp"
#include "gilnav/io/imu_file.hpp"
#include "gilnav/io/imu_reader.hpp"
#include "gilnav/io/lidar_sweep.hpp"
#include "gilnav/io/point_cloud.hpp"
#include "gilnav/io/position_fix.hpp"
#include "gilnav/io/rinex_obs.hpp"

namespace gilnav {

class Estimator;
struct RunOptions;

// GPST windows [from, to] in which GNSS input is cut (time of week compared, seconds).
struct OutageWindows {
  std::vector<std::pair<double, double>> tow;
  bool contains(const GpsTime& t) const;
};

class MeasurementSource {
 public:
  virtual ~MeasurementSource() = default;
  // Time of the next measurement; nullopt at the end.
  virtual std::optional<GpsTime> peek() = 0;
  // Feeds the next measurement (the one peek() announced) to the estimator.
  virtual void feed_next(Estimator& est) = 0;
  // Ties between sources are broken by this (lower first): IMU, then fixes, then GNSS epochs, so that a
  // measurement at an IMU stamp finds the state propagated to it.
  virtual int priority() const = 0;
  const std::vector<std::string>& warnings() const { return warnings_; }
  const std::map<std::string, int>& counts() const { return counts_; }

 protected:
  std::vector<std::string> warnings_;
  std::map<std::string, int> counts_;  // records read / skipped by reason
};

// RINEX observations: data epochs inside the run's span and interval; events, duplicates and
// backward epochs skipped (warnings name file:line), outages cut.
class GnssObsSource final : public MeasurementSource {
 public:
  GnssObsSource(RinexObsReader& reader, const RunOptions& run, const OutageWindows& outages);
  std::optional<GpsTime> peek() override;
  void feed_next(Estimator& est) override;
  int priority() const override { return 2; }
  int epochs_read() const { return epochs_read_; }
  int epochs_skipped() const { return epochs_skipped_; }

 private:
  RinexObsReader& reader_;
  const RunOptions& run_;
  const OutageWindows& outages_;
  ObsEpoch ep_;
  bool have_ = false, done_ = false;
  GpsTime last_;
  bool have_last_ = false;
  int epochs_read_ = 0, epochs_skipped_ = 0;
};

// IMU records streamed by ImuReader (imu.*: the project's format or a configured layout).
class ImuSource final : public MeasurementSource {
 public:
  explicit ImuSource(const ImuInputOptions& opt);
  ~ImuSource() override;
  std::optional<GpsTime> peek() override;
  void feed_next(Estimator& est) override;
  int priority() const override { return 0; }
  const ImuReader& reader() const { return *reader_; }
  // Copies the reader's warnings and counters (call at the end).
  void collect();

 private:
  std::unique_ptr<ImuReader> reader_;
  ImuRecord rec_;
  bool have_ = false, done_ = false;
};

// Position fixes of another solution (RTKLIB .pos, trajectory CSV), outages cut.
class PositionFixSource final : public MeasurementSource {
 public:
  PositionFixSource(const std::string& path, const OutageWindows& outages, double default_sigma_m, double default_velocity_sigma_m_s);
  std::optional<GpsTime> peek() override;
  void feed_next(Estimator& est) override;
  int priority() const override { return 1; }

 private:
  const OutageWindows& outages_;
  Trajectory traj_;
  size_t next_ = 0;
  double sigma_, vsigma_;
};

// LiDAR sweeps listed in an index CSV (scan,gps_week,tow_s,file; files relative to the index): each file
// read when it is next (one sweep in memory), announced at its end time t_start + 1 / rotation_hz (the
// de-skew reference), inside the run's span. An unreadable file, a time that does not increase, an
// empty sweep: skipped with a warning naming the file, counted.
class LidarSweepSource final : public MeasurementSource {
 public:
  LidarSweepSource(const std::string& index_path, const RunOptions& run, double rotation_hz);
  std::optional<GpsTime> peek() override;
  void feed_next(Estimator& est) override;
  int priority() const override { return 3; }

 private:
  std::string dir_, index_path_;
  const RunOptions& run_;
  double period_s_;
  std::vector<ScanIndexEntry> entries_;
  size_t next_ = 0;
  LidarSweep sweep_;
  bool have_ = false;
  GpsTime last_;
  bool have_last_ = false;
};

}  // namespace gilnav
