// The INS-driven error-state EKF (the GIL filter without the LiDAR): strapdown mechanization in ECEF
// propagates the nominal state at the IMU rate, one EkfState holds the covariance of the INS block
// (15 or 21 error states) and of whatever the updaters add (PPP clocks, wet delay, ambiguities; LiDAR
// clones next), and measurements correct it sequentially, each at its own time: a measurement whose
// time falls between two IMU samples waits for the next sample, whose increment is split at the
// measurement time (mechanize to it, update, mechanize the rest).
//
// Modes:
//   ppp_ins  tightly coupled PPP/INS: ionosphere-free code and phase of each epoch (PppUpdater) at the
//            antenna through the lever arm and the attitude (GIL eq. 11-13), then (doppler.enabled)
//            the first-band Doppler of the same epoch (DopplerUpdater, broadcast orbits; its clock
//            drift block folded after every update, restarted with the filter);
//   lc_ins   loosely coupled: position (and velocity) fixes of another GNSS solution (PositionUpdater);
//   ins_only GNSS only for the alignment, then free inertial navigation;
//   gil      ppp_ins plus the LiDAR (the GIL filter): each sweep de-skewed with the INS poses inside it,
//            its LOAM features cloned with the IMU pose at the sweep's reference time into a sliding
//            window and matched against the older clones (LidarUpdater, MSCKF);
//   lio      ins_only plus the LiDAR: GNSS only for the alignment, then INS + LiDAR.
// In every mode, from config: zero-velocity and zero-rate updates at rest, non-holonomic constraints
// while moving (VehicleConstraints).
//
// Alignment (InsOptions::align): at rest, levelling over the last align window (roll, pitch; heading
// by gyrocompassing where the gyro grade allows) at the first GNSS position; a MEMS heading stays
// unknown (large sigma) until the vehicle moves at align.min_speed with a GNSS velocity (the fix's, or
// a Doppler velocity), when heading and velocity are reset to the GNSS course; the INS path since the
// last rest is turned about the rest point by the heading change (keeping what GNSS estimated at
// rest), a start without rest takes the GNSS position. Until then, while moving, the GNSS fix is
// published (status Single) rather than the INS path, and no attitude is published while the heading
// is unknown. Moving at the start: in-motion alignment from the GNSS velocity. The gravity-norm check
// runs before levelling.
//
// Robustness: IMU records with a non-finite value, a non-positive or too long interval are skipped or
// bridged and counted; measurements older than the filter time are rejected and counted; a covariance
// that is no longer finite and positive restarts the alignment (reported). Nothing is allocated per
// IMU step once running; memory is bounded.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gilnav/filter/doppler_updater.hpp"
#include "gilnav/filter/ekf_state.hpp"
#include "gilnav/filter/estimator.hpp"
#include "gilnav/filter/lidar_updater.hpp"
#include "gilnav/filter/position_updater.hpp"
#include "gilnav/filter/ppp_updater.hpp"
#include "gilnav/filter/spp.hpp"
#include "gilnav/filter/vehicle_constraints.hpp"
#include "gilnav/gnss/doppler_velocity.hpp"
#include "gilnav/ins/ins_error_model.hpp"
#include "gilnav/ins/nav_state.hpp"
#include "gilnav/io/lidar_sweep.hpp"
#include "gilnav/io/rinex_obs.hpp"
#include "gilnav/lidar/feature_extraction.hpp"
#include "gilnav/lidar/sweep_preparation.hpp"

namespace gilnav {

class Config;
class ImuWindow;

struct InsFilterOptions {
  double align_window_s = 1.0;      // IMU window for levelling and the rest detector [s]
  double unknown_heading_sigma_deg = 90.0;  // heading sigma of a static start without gyrocompassing
  double max_imu_gap_s = 0.05;      // longer IMU intervals are reported as gaps (and bridged)
  double max_imu_dt_s = 1.0;        // longer: the record is skipped and the filter restarts its alignment
  int max_ambiguities = 60;         // room for ambiguities in the state (more satellites: rejected)
  double output_interval_s = 0.0;   // trajectory decimation (0: every IMU sample)
  double status_hold_s = 1.5;       // a solution counts as GNSS-aided this long after the last GNSS update
  // Keys filter.align_window_s, filter.unknown_heading_sigma_deg, filter.max_imu_gap_s,
  // filter.max_imu_dt_s, filter.max_ambiguities, output.interval_s, output.status_hold_s.
  void load(Config& cfg);
};

struct InsEstimatorOptions {
  std::string mode = "ppp_ins";  // ppp_ins | lc_ins | ins_only | gil | lio
  InsOptions ins;
  InsFilterOptions filter;
  SignalPriorities signals;
  SppOptions spp;
  PppOptions ppp;
  DopplerVelocityOptions doppler;       // least-squares Doppler velocity (alignment, heading)
  DopplerUpdateOptions doppler_update;  // the Doppler update of ppp_ins (elevation mask: ppp's)
  PositionUpdateOptions lc;
  VehicleConstraintOptions vehicle;
  Eigen::Vector3d p_b_antenna_m = Eigen::Vector3d::Zero();  // IMU -> antenna reference point, body FRD
  // LiDAR (modes gil, lio): extrinsic T_imu_lidar, sensor geometry, features, window and update.
  Extrinsic T_b_l;
  LidarGeometry lidar_geometry;
  FeatureOptions features;
  LidarUpdateOptions lidar_update;
  int min_features = 30;  // lidar.min_features: a sweep with fewer (edges + planes) is skipped as featureless
};

// What the GNSS side needs (ppp_ins; the GNSS alignment of the other modes when they get observations).
struct InsGnssInputs {
  const SatelliteSource* broadcast = nullptr;  // SPP, Doppler velocity
  const KlobucharCoefficients* klobuchar = nullptr;
  const SatelliteSource* precise = nullptr;    // PPP
  const AntennaSet* antennas = nullptr;
  const BiasSet* biases = nullptr;
  const RinexObsHeader* header = nullptr;
};

class InsEstimator final : public Estimator {
 public:
  // Throws Error for an unknown mode, or ppp_ins without observations' header and precise products.
  InsEstimator(const InsEstimatorOptions& opt, const InsGnssInputs& gnss);
  ~InsEstimator() override;

  void feed(const ImuRecord& imu) override;
  void feed(const ObsEpoch& epoch) override;
  void feed(const PositionFix& fix) override;
  void feed(const LidarSweep& sweep) override;
  void finish() override;
  EstimatorStats stats() const override;
  bool publishes_velocity() const override { return true; }
  bool publishes_attitude() const override { return true; }

  bool aligned() const { return aligned_; }
  // Aligned with a heading (a MEMS static start: once the GNSS course gave it).
  bool heading_known() const { return aligned_ && !heading_unknown_; }
  const NavState& nav() const { return nav_; }
  const EkfState& state() const { return state_; }
  int ins_dim() const { return n_; }

 private:
  struct Pending;
  // Propagation over one (part of a) compensated record.
  void propagate(const ImuRecord& raw_part);
  void apply(const Pending& m);
  void apply_gnss(const ObsEpoch& ep);
  void apply_doppler(const ObsEpoch& ep);
  void apply_fix(const PositionFix& fix);
  void apply_lidar(const LidarSweep& sweep);
  // The sensor's motion inside the sweep from the pose history; false when the history does not cover it.
  bool sweep_motion(const LidarSweep& sweep);
  void push_pose_history();
  void vehicle_updates(const ImuRecord& raw);
  // Folds the INS part of dx into the nominal state (the updaters fold their own), checks P.
  void fold(const char* updater);
  void record(const char* updater, UpdateOutcome o, double nis, int dof);
  void record_skip(const char* updater, const char* why);
  // Alignment attempts with a GNSS position (antenna) and optional velocity at time t.
  void try_align(const GpsTime& t, const Eigen::Vector3d& p_ant, double p_sigma, const std::optional<Eigen::Vector3d>& v,
                 double v_sigma);
  // Heading from a GNSS course (when the vehicle is fast enough; false otherwise), with the position
  // (and, for an instantaneous velocity such as a Doppler or receiver velocity, the velocity) taken
  // from the GNSS solution: they drifted while the heading was unknown.
  bool heading_from_velocity(const Eigen::Vector3d& v_ecef, double v_sigma, const Eigen::Vector3d& p_ant, const Eigen::Matrix3d& cov_p,
                             bool instantaneous);
  // Replaces position, velocity (the given one, or the INS velocity turned with the heading change, with
  // covariance cov_v) and optionally the heading by a GNSS solution's, the other error states kept.
  void reset_from_gnss(const Eigen::Vector3d& p_ant, const Eigen::Matrix3d& cov_p, const std::optional<Eigen::Vector3d>& v,
                       const Eigen::Matrix3d& cov_v, std::optional<double> heading, double heading_sigma);
  void restart(const std::string& why);
  void output(const ImuRecord& raw);
  // While moving with the heading unknown the INS path is not a solution: the GNSS fix (antenna
  // point, moved to the IMU with the levelled attitude) is published instead, status Single.
  void publish_gnss_fix(const Eigen::Vector3d& p_ant, const Eigen::Matrix3d& cov_ecef, const std::optional<Eigen::Vector3d>& v_ecef,
                        int num_sats);
  // A slot for a measurement to queue (the oldest queued one dropped, counted, when all are taken), and
  // the queueing of the filled slot in time order.
  Pending& free_slot(int kind);  // kind: Pending::Kind
  void queue(const Pending& p);
  // ++m[key] (+= n) without allocating: counted in a fixed table (key: a string with static storage, as
  // every reason is) and folded into the maps by stats(); a map only once the table is full. counted():
  // the count so far.
  void bump(std::map<std::string, int>& m, const char* key, int n = 1);
  int counted(const std::map<std::string, int>& m, const char* key) const;
  UpdaterStats& updater_stats(const char* updater);

  InsEstimatorOptions opt_;
  InsGnssInputs gnss_;
  int n_ = 15;  // INS error states
  EkfState state_;
  NavState nav_;
  bool aligned_ = false;
  bool heading_unknown_ = false;
  bool at_rest_ = false;  // the rest detector's last answer
  bool have_rest_anchor_ = false;  // last position at rest while the heading was unknown
  Eigen::Vector3d rest_anchor_p_ = Eigen::Vector3d::Zero();
  bool have_course_ref_ = false;  // a fix to take the course from (position-only fixes, heading unknown)
  GpsTime course_ref_t_;
  Eigen::Vector3d course_ref_p_ = Eigen::Vector3d::Zero();
  std::unique_ptr<ImuWindow> window_;        // filter.align_window_s: levelling, rest detector
  std::unique_ptr<ImuWindow> short_window_;  // zupt.accel_window_s: the acceleration test of the rest detector
  std::unique_ptr<SppSolver> spp_;
  std::unique_ptr<PppUpdater> ppp_;
  bool ppp_started_ = false;
  GpsTime last_gnss_t_;
  // LiDAR (gil, lio).
  bool use_lidar_ = false;
  std::unique_ptr<LidarUpdater> lidar_;
  bool have_lidar_t_ = false;
  GpsTime last_lidar_t_;
  struct PoseSample {
    GpsTime t;
    Eigen::Matrix3d R_e_b;
    Eigen::Vector3d p_ecef;
  };
  std::vector<PoseSample> history_;  // ring buffer of the last IMU poses (de-skew)
  size_t history_next_ = 0, history_size_ = 0;
  LidarSweep work_sweep_;  // work buffers (capacity kept): the sweep being de-skewed, its motion, features
  // Time per LiDAR frame: a histogram of 0.1 ms bins up to 100 ms (memory fixed), the sum and count.
  std::vector<int> frame_ms_hist_ = std::vector<int>(1001, 0);
  double frame_ms_sum_ = 0.0;
  // Stage sums of the frames that reached them [ms]: preparation (copy, ring/time, de-skew), features,
  // the window's matching and update; and how many frames reached each.
  double stage_ms_sum_[3] = {0.0, 0.0, 0.0};
  int stage_count_[3] = {0, 0, 0};
  int frame_count_ = 0;
  SweepMotion motion_;
  FeatureCloud features_;
  std::unique_ptr<DopplerUpdater> doppler_;  // ppp_ins with doppler.enabled
  bool have_doppler_t_ = false;
  GpsTime last_doppler_t_;
  PositionUpdater lc_;
  VehicleConstraints vehicle_;
  SppSolution spp_sol_;
  // Last IMU record (raw and compensated, for coning/sculling) and the time of the last record seen.
  ImuRecord prev_comp_;
  bool have_prev_ = false;
  bool have_last_imu_ = false;
  GpsTime last_imu_t_;
  Eigen::Vector3d w_ib_b_ = Eigen::Vector3d::Zero();  // compensated rate of the last record
  InsMatrix Phi_, Qd_;
  // Measurements waiting for the IMU to reach their time: fixed slots (their buffers kept) and the
  // indices of the queued ones in time order.
  std::vector<Pending> pending_slots_;
  std::vector<int> pending_;
  double next_zupt_t_ = 0.0, next_nhc_t_ = 0.0, next_zaru_t_ = 0.0;  // seconds since the GPS epoch
  int lc_rejected_in_a_row_ = 0;
  double last_output_t_ = -1.0;
  GpsTime last_aided_t_;
  bool ever_aided_ = false;
  SolutionStatus aided_status_ = SolutionStatus::None;
  int last_num_sats_ = -1;
  // Report.
  std::map<std::string, UpdaterStats> updaters_;
  std::map<std::string, int> input_rejections_, epoch_failures_, rejections_;
  std::map<std::string, double> sat_sum_;
  int gnss_solutions_ = 0;
  int solutions_ = 0;
  std::vector<std::string> warnings_;
  std::string key_;  // work buffer of updater_stats()
  struct ReasonCount {
    const std::map<std::string, int>* map = nullptr;
    const char* key = nullptr;
    int n = 0;
  };
  std::array<ReasonCount, 128> reason_counts_{};
  int reason_used_ = 0;
  void warn(const std::string& w);
};

}  // namespace gilnav
