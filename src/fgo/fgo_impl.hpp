// FgoEstimator's private state (src/fgo/fgo_*.cpp share it).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gilnav/fgo/fgo_estimator.hpp"
#include "gilnav/gnss/ppp_model.hpp"
#include "gilnav/gnss/ppp_observations.hpp"
#include "gilnav/ins/preintegration.hpp"
#include "gilnav/io/lidar_sweep.hpp"
#include "gilnav/io/rinex_obs.hpp"
#include "gilnav/lidar/feature_extraction.hpp"
#include "gilnav/lidar/sweep_preparation.hpp"
#include "window_graph.hpp"

namespace gilnav {

struct FgoEstimator::Impl {
  Impl(FgoEstimator& owner, const FgoOptions& o, const InsEstimatorOptions& ins, const InsGnssInputs& gnss, BaseObsBuffer* base);

  // --- intake (fgo_estimator.cpp)
  void feed_imu(const ImuRecord& raw);
  void start_graph();
  void publish_now();
  void emit(const NavState& s, int num_sats, bool aided);
  void process_measurement(int kind);  // the front of the queue, at the current time
  fgo::Keyframe& keyframe_now();       // a keyframe at the current time (the newest if it is there)
  void after_keyframe(fgo::Keyframe& kf);  // kf: the new keyframe (the window is solved as a whole)
  void vehicle_factors(fgo::Keyframe& kf, const ImuPreintegration& p);  // solve, outliers, re-integration, marginalisation
  void count(std::map<std::string, int>& m, const std::string& k, int n = 1) { m[k] += n; }
  void warn(const std::string& w);
  // The mode of the initialising filter: GNSS-aided as the graph's GNSS factors are (dd: GNSS only for the alignment).
  std::string init_mode() const {
    return opt.gnss_factors == "ppp" ? "ppp_ins" : opt.gnss_factors == "position" ? "lc_ins" : "ins_only";
  }
  std::unique_ptr<ImuPreintegration> new_preintegration(const GpsTime& t, const NavState& s) const;
  NavState predicted() const;  // the newest keyframe carried to the current time

  // --- GNSS (fgo_gnss.cpp)
  void gnss_keyframe(const ObsEpoch& ep);
  void position_keyframe(const PositionFix& fix);
  void dd_keyframe(const ObsEpoch& ep);  // fgo_dd.cpp
  int gnss_outliers(fgo::Keyframe& kf);  // post-fit test of the keyframe's PPP factors; count removed

  // --- LiDAR (fgo_lidar.cpp)
  void lidar_keyframe(const LidarSweep& sweep);
  bool sweep_motion(const LidarSweep& sweep);

  // --- batch (fgo_batch.cpp)
  void batch_stage();
  void publish_keyframes_dense(const std::vector<fgo::Keyframe*>& kfs);

  FgoEstimator& owner;
  FgoOptions opt;
  InsEstimatorOptions ins;
  InsGnssInputs gnss;
  PreintegrationNoise noise;

  // Initialising filter (until the graph starts).
  std::unique_ptr<InsEstimator> init;
  EstimatorStats init_stats;  // of the initialising filter(s), kept when it is dropped
  int reintegrations = 0;
  class Forward;
  std::unique_ptr<SolutionSink> forward;
  bool started = false;
  std::optional<GpsTime> aligned_since;

  // Graph.
  std::unique_ptr<fgo::WindowGraph> graph;
  std::unique_ptr<ImuPreintegration> pre;  // newest keyframe -> now
  ImuRecord last_raw;
  bool have_raw = false;
  GpsTime now;        // time of the last IMU sample integrated
  double imu_dt = 0.005;
  std::size_t pre_capacity = 2000;

  // Measurements waiting for the IMU to reach them.
  struct Pending {
    int kind = 0;  // 0 GNSS epoch, 1 position fix, 2 LiDAR sweep
    GpsTime t;
    ObsEpoch epoch;
    PositionFix fix;
    LidarSweep sweep;
  };
  std::deque<Pending> queue;

  // PPP front end.
  std::unique_ptr<PppObservationBuilder> builder;
  std::unique_ptr<PppModel> model;
  std::vector<IfObservation> collected;
  struct Arc {
    double* amb = nullptr;
    GpsTime last_seen;
    double wind_up = 0.0;
    bool have_wind_up = false;
    bool reset = false;  // an outlier phase: the next observation starts a new ambiguity
  };
  std::vector<Arc> arcs;  // by SatId::index()
  double* latest_zwd = nullptr;
  GpsTime latest_zwd_t;
  double zwd_value = 0.0;
  GpsTime last_gnss_t;
  bool have_gnss = false;
  SolutionStatus aided_status = SolutionStatus::Ppp;

  // DD / Doppler front end (fgo.factors.gnss dd).
  BaseObsBuffer* base = nullptr;
  Eigen::Vector3d p_base = Eigen::Vector3d::Zero();
  double* latest_drift = nullptr;
  GpsTime latest_drift_t;
  int dd_epochs_without_base = 0;

  // LiDAR front end.
  struct PoseSample {
    GpsTime t;
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
  };
  std::deque<PoseSample> history;
  LidarSweep work;
  SweepMotion motion;
  FeatureCloud features;
  GpsTime last_lidar_t;
  bool have_lidar_t = false;

  // Stats.
  std::map<std::string, UpdaterStats> updaters;
  std::map<std::string, int> rejections, input_rejections, epoch_failures;
  std::vector<std::string> warnings;
  std::map<std::string, int> warned;
  int solutions = 0;
  std::optional<GpsTime> last_published;  // the sink sees increasing stamps only
  int keyframes = 0;
  // Step times in 0.1 ms bins (bounded memory): the window solve per keyframe, and a LiDAR keyframe as a
  // whole (de-skew, features, correspondences, solve, marginalisation).
  struct TimeHistogram {
    std::array<int, 10001> bins{};
    double sum_ms = 0.0;
    int count = 0;
    void add(double ms) {
      sum_ms += ms;
      ++count;
      ++bins[static_cast<size_t>(std::min(10000.0, std::floor(std::max(ms, 0.0) * 10.0)))];
    }
    double mean() const { return count ? sum_ms / count : 0.0; }
    double p99() const {
      int acc = 0;
      const int target = static_cast<int>(std::ceil(0.99 * count));
      for (size_t i = 0; i < bins.size(); ++i)
        if ((acc += bins[i]) >= target) return (static_cast<double>(i) + 1.0) / 10.0;
      return 1000.0;
    }
  };
  TimeHistogram solve_time, lidar_time, covariance_time;
  // The newest keyframe's marginal covariance (fgo.output_covariance), for the sd of what is published.
  bool have_cov = false;
  std::optional<GpsTime> cov_t;  // keyframe time of the last computed covariance
  Eigen::Matrix<double, 6, 6> cov_pose = Eigen::Matrix<double, 6, 6>::Zero();  // [dtheta, dp], ECEF
  Eigen::Matrix3d cov_vel = Eigen::Matrix3d::Zero();                           // ECEF
  double batch_ms = 0.0;
  int batch_keyframes = 0;
};

}  // namespace gilnav
