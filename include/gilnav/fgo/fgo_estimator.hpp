// The factor-graph estimator (GLIO, ../shared/seeds/000: "GLIO-SS" sliding window, "GLIO-DS" with a
// batch stage), on Ceres Solver, fed by the same measurement models as the EKF:
//   - IMU preintegration between keyframes in ECEF (ins/preintegration.hpp), bias random walk inside it;
//   - GNSS: the EKF's own ionosphere-free code and phase factors (gnss/ppp_prediction.hpp, the function the
//     PPP updater calls; one ambiguity per satellite arc, a clock per system and a wet delay per GNSS
//     keyframe, the wet delay a random walk), or position fixes of another solution (lc);
//   - LiDAR: point-to-plane / point-to-line factors between keyframes (lidar/feature_residuals.hpp, the
//     functions the LiDAR updater calls), correspondences found as the LiDAR updater finds them;
//   - robust losses, a prior at the start, the marginalisation prior of the window.
// A keyframe is made at every GNSS epoch and every LiDAR sweep (its reference time); a measurement
// between two IMU samples splits the increment there, as in the EKF.
//
// Modes:
//   fgo_ss  the window (fgo.window_size keyframes) is solved at each new keyframe; the oldest keyframe is
//           marginalised into a prior (Schur complement; first-estimate Jacobians for what the prior
//           touches). The published solution at each IMU sample is the newest keyframe's estimate carried
//           forward by the preintegration.
//   fgo_ds  stage 1 as fgo_ss; stage 2 at finish(): one batch over all keyframes with the stage-1
//           factors plus scan-to-multiscan factors (each LiDAR keyframe's features against the merged
//           features of its neighbours), three rounds of outlier exclusion (residuals beyond 3 sigma out,
//           re-solved), bounded by an iteration and a time budget; the keyframe trajectory is published then.
//
// Initialisation: the graph starts from the INS filter's alignment (the same InsEstimator, in the
// matching GNSS-aided mode, fed until it is aligned with a known heading and fgo.init_after_s has
// passed), its state and INS covariance becoming the first keyframe's prior; until then the filter's
// solution is published (status as the filter's). The filter is then dropped: from there on the graph
// estimates alone.
//
// Robustness: a solve that does not converge is reported (counted) and the window goes on; a keyframe
// whose solution is not finite restarts the graph from the filter (reported); NaN never reaches the
// output. Memory of fgo_ss is bounded by the window; fgo_ds keeps every keyframe (a batch).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "gilnav/filter/estimator.hpp"
#include "gilnav/filter/ins_estimator.hpp"

namespace gilnav {

class Config;
class BaseObsBuffer;

struct FgoOptions {
  std::string mode = "fgo_ss";  // fgo_ss | fgo_ds (run.mode)
  // fgo.motion: ins (INS-driven keyframes, the IMU required) | static (GNSS only, one static position:
  // FgoStaticEstimator, include/gilnav/fgo/fgo_static_estimator.hpp; no IMU needed)
  std::string motion = "ins";
  int window_size = 10;           // fgo.window_size: keyframes in the sliding window
  // fgo.factors.gnss: ppp (the EKF's ionosphere-free code and phase) | dd (GLIO's: double-differenced
  // pseudorange against the base station input.base_obs, position fixed, and Doppler) | position | none
  std::string gnss_factors = "ppp";
  bool lidar_factors = true;         // fgo.factors.lidar (the sweeps of the dataset; off: GNSS + IMU only)
  int lidar_pairs = 3;               // fgo.lidar_pairs: older LiDAR keyframes each new one is matched against
  // fgo.lidar_max_correspondences: per pair, evenly spread over the matched features (the graph evaluates a
  // pair some hundred times while it is in the window; the EKF once).
  int lidar_max_correspondences = 200;
  // fgo.output_covariance: fgo_ss publishes the sd of the newest keyframe's marginal (position, velocity,
  // attitude; ceres::Covariance after each window solve), held until the next keyframe. fgo_ds: none.
  bool output_covariance = true;
  // fgo.covariance_interval_s: computed at most this often (keyframe time), held between (0: every keyframe).
  double covariance_interval_s = 0.5;
  double max_keyframe_interval_s = 0.5;  // fgo.max_keyframe_interval_s: an IMU-only keyframe after this long without one
  double lidar_keyframe_min_interval_s = 0.0;  // fgo.lidar_keyframe_min_interval_s: sweeps closer are skipped
  std::string loss = "huber";        // fgo.loss: huber | cauchy | none (GNSS factors; LiDAR: Huber inside)
  double gnss_loss_sigmas = 3.0;     // fgo.gnss_loss_sigmas: where the loss starts [sigma]
  double lidar_loss_sigmas = 2.0;    // fgo.lidar_loss_sigmas
  int max_iterations = 8;            // fgo.solver.max_iterations (per window solve)
  // fgo.solver.max_time_s: a guard, not a budget (a budget makes the result depend on the machine's load).
  double max_solver_time_s = 1.0;    // fgo.solver.max_time_s
  double init_after_s = 5.0;         // fgo.init_after_s: filter time after its alignment before the graph starts
  double reintegrate_accel_bias_m_s2 = 0.02;  // fgo.reintegrate_accel_bias_m_s2: bias moved this far: re-integrate
  double reintegrate_gyro_bias_rad_s = 20.0 / 3600.0 * 3.14159265358979323846 / 180.0;  // fgo.reintegrate_gyro_bias_deg_h (20)
  double gnss_outlier_sigmas = 4.0;  // fgo.gnss_outlier_sigmas: post-fit |r| beyond this (newest epoch) removed, re-solved
  int gnss_outlier_rounds = 6;       // fgo.gnss_outlier_rounds: at most this many removed per epoch (the largest first)
  // dd factors (fgo.dd.*): undifferenced code sigma b / sin(el) [m], Doppler sigma b / sin(el) [m/s],
  // the receiver clock drift's random walk [m/s/sqrt(s)], the base position (empty: the base file's header).
  double dd_code_sigma_m = 0.3;
  double dd_doppler_sigma_m_s = 0.03;
  bool dd_doppler = true;
  double dd_clock_drift_noise_m_s_per_sqrt_s = 0.5;
  std::vector<double> dd_base_position_ecef_m;
  // fgo_ds stage 2.
  int batch_max_iterations = 30;     // fgo.batch.max_iterations (per round)
  double batch_max_time_s = 300.0;   // fgo.batch.max_time_s (all rounds)
  int batch_outlier_rounds = 3;      // fgo.batch.outlier_rounds
  double batch_outlier_sigmas = 3.0; // fgo.batch.outlier_sigmas
  int multiscan_neighbours = 2;      // fgo.batch.multiscan_neighbours: LiDAR keyframes each side merged
  void load(Config& cfg);
};

class FgoEstimator final : public Estimator {
 public:
  // ins: the INS estimator's options (sensor noise, lever arms, PPP / LiDAR options, the initialising
  // filter); gnss: as for InsEstimator. Throws Error for an unknown mode or missing inputs.
  // base: the base station's observations (fgo.factors.gnss dd; not owned, read forward as rover epochs come).
  FgoEstimator(const FgoOptions& opt, const InsEstimatorOptions& ins, const InsGnssInputs& gnss, BaseObsBuffer* base = nullptr);
  ~FgoEstimator() override;

  void feed(const ImuRecord& imu) override;
  void feed(const ObsEpoch& epoch) override;
  void feed(const PositionFix& fix) override;
  void feed(const LidarSweep& sweep) override;
  void finish() override;
  EstimatorStats stats() const override;
  bool publishes_velocity() const override { return true; }
  bool publishes_attitude() const override { return true; }

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace gilnav
