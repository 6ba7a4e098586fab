// Scoring an estimated trajectory against a truth: time association (nearest epoch within a tolerance,
// never interpolated across gaps), ENU errors relative to the truth, accuracy statistics, availability
// and convergence times. Used by `gilnav eval` and by the benchmarks.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "gilnav/core/time.hpp"
#include "gilnav/eval/consistency.hpp"
#include "gilnav/eval/outages.hpp"
#include "gilnav/io/trajectory.hpp"

namespace gilnav {

class Config;

struct EvalOptions {
  double time_tolerance_s = 0.005;  // |t_est - t_truth| for two epochs to be the same
  std::optional<GpsTime> from;      // window start (inclusive); default: first truth epoch
  std::optional<GpsTime> to;        // window end (inclusive); default: last truth epoch
  double skip_s = 0.0;              // seconds after the window start left out of the accuracy figures
  std::vector<double> convergence_thresholds_m{0.2, 0.1};  // horizontal error thresholds
  // GNSS outage windows (gilnav eval --outage) and the seconds into each at which the horizontal error
  // is taken (--outage-marks). No configuration keys: windows belong to one run.
  std::vector<OutageWindow> outages;
  std::vector<double> outage_marks_s{10.0, 20.0, 30.0};

  // Keys: eval.time_tolerance_s, eval.skip_s, eval.convergence_thresholds_m
  void load(Config& cfg);
};

// The truth: a trajectory, or one static point (every estimate epoch is compared with it).
struct Truth {
  std::optional<Trajectory> trajectory;
  std::optional<Eigen::Vector3d> static_p_ecef;
  std::string name;
};

struct ScalarStats {
  double mean = 0.0, rms = 0.0, std = 0.0, max = 0.0, p95 = 0.0;
};

struct Convergence {
  double threshold_m = 0.0;
  std::optional<double> time_s;  // since the window start; nullopt: never stays below
};

struct EpochError {
  GpsTime t;
  Eigen::Vector3d enu;
  SolutionStatus status = SolutionStatus::None;
  std::optional<Eigen::Vector3d> sd_enu;  // the estimate's reported 1-sigma, where it has one
};

struct EvalResult {
  GpsTime window_start, window_end, score_start;
  int truth_epochs = 0;   // truth epochs in the scored part of the window
  int epochs = 0;         // of these, epochs with an estimate
  // Truth epochs the estimate could have matched: all of them, or, when the truth is denser than the
  // estimate (a 200 Hz simulator truth against 1 Hz GNSS), those on the estimate's grid (its median
  // interval). availability = epochs / expected_epochs.
  int expected_epochs = 0;
  double estimate_interval_s = 0.0;  // median interval of the estimate epochs (0: a single epoch)
  // Estimate epochs inside the window whose status is 0 ("no solution"): not used. An unknown status
  // (TUM, a CSV without the column) is used.
  int no_solution_epochs = 0;
  double availability = 0.0;
  Eigen::Vector3d rmse_enu = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_enu = Eigen::Vector3d::Zero();
  Eigen::Vector3d std_enu = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_enu = Eigen::Vector3d::Zero();  // max |error| per axis
  ScalarStats h, d3, u;                                // horizontal, 3D, |up|
  // Drift (a trajectory truth only): the truth's path length over the scored epochs and the horizontal
  // error at the last one; drift in percent of the distance travelled = end_error_h_m / path_length_m,
  // its worst case h.max / path_length_m (what LiDAR/inertial odometry papers report).
  double path_length_m = 0.0;
  double end_error_h_m = 0.0;
  double drift_end_percent() const { return path_length_m > 0.0 ? 100.0 * end_error_h_m / path_length_m : 0.0; }
  double drift_max_percent() const { return path_length_m > 0.0 ? 100.0 * h.max / path_length_m : 0.0; }
  std::vector<Convergence> convergence;
  // Velocity (m/s, ENU) and attitude (deg: roll, pitch, heading) errors where both sides have them.
  int vel_epochs = 0;
  Eigen::Vector3d vel_rmse_enu = Eigen::Vector3d::Zero();
  double vel_rms_3d = 0.0, vel_max_3d = 0.0;
  int att_epochs = 0;
  Eigen::Vector3d att_rmse_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d att_mean_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d att_max_deg = Eigen::Vector3d::Zero();
  // The attitude error as one angle: the rotation between the estimated and the true body attitude
  // (|so3_log(R_n_b_truth^T R_n_b_est)|), RMS and max over the att_epochs [deg].
  double att_rms_angle_deg = 0.0, att_max_angle_deg = 0.0;
  // Consistency over the scored epochs (consistency.hpp: diagonal ENU covariance from sd_e/sd_n/sd_u).
  NeesStats nees_pos;    // 3D position
  NeesStats nees_pos_h;  // horizontal position (E, N)
  NeesStats nees_vel;    // velocity, over the vel_epochs
  // Outage figures (outages.hpp), when EvalOptions::outages is not empty.
  std::vector<OutageResult> outages;
  OutageSummary outage_summary;
  std::vector<EpochError> errors;  // every associated epoch in the window (skip included), in time order
};

// Throws Error when nothing can be compared (no overlap in time, empty window, every epoch without a
// solution: the message says how many epochs were dropped and why), or when an error is not finite.
EvalResult evaluate(const Truth& truth, const Trajectory& est, const EvalOptions& opt);

// Paper-style table, and the JSON object (keys: epochs, truth_epochs, availability, rmse_enu, mean_enu,
// std_enu, max_enu, mean_2d, rms_2d, max_2d, std_2d, p95_2d, mean_3d, rms_3d, max_3d, std_3d, p95_u,
// max_u, conv_h_0p2_s, conv_h_0p1_s (null: never), window, no_solution_epochs, vel_*, att_*;
// att_rms_angle_deg, att_max_angle_deg;
// consistency, always: nees_covariance ("diagonal_enu"), nees_epochs, nees_no_sigma_epochs,
// nees_pos_mean, nees_pos_inside_95, nees_pos_below_95, nees_h_epochs, nees_h_mean, nees_h_inside_95,
// nees_h_below_95 (null when nees_epochs, nees_h_epochs is 0), nees_bounds_95 {dof2, dof3: {lower, upper,
// one_sided}}; with vel_epochs: nees_vel_epochs, nees_vel_no_sigma_epochs, nees_vel_mean,
// nees_vel_inside_95, nees_vel_below_95; with outage windows: outages [{start_week, start_tow,
// end_tow, marks [{mark_s, target_tow, found, tow, status, err_e, err_n, err_h, sd_h, err_over_sd_h}]}]
// and outage_summary {marks_s, pairs, found, with_sigma, within_2sigma, within_3sigma, per_mark
// [{mark_s, windows, missing, with_sigma, mean_err_h, max_err_h, mean_sd_h, within_2sigma,
// within_3sigma}]}).
std::string format_eval_table(const EvalResult& r, const std::string& truth_name, const std::string& est_name);
std::string format_eval_json(const EvalResult& r);
// Per-epoch errors as CSV: week,tow,e,n,u,h,status (empty: unknown). Throws Error naming the file and
// the system's reason when it cannot be written.
void write_eval_errors_csv(const std::string& path, const EvalResult& r);

// Threshold 0.2 -> "conv_h_0p2_s".
std::string convergence_key(double threshold_m);

}  // namespace gilnav
