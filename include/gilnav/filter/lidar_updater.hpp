// The LiDAR part of the GIL filter: a sliding window of cloned poses (MSCKF, GIL eq. 5-7) and the
// update with point-to-line / point-to-plane residuals between the newest frame and every older frame
// of the window (GIL eq. 14-19), in the shape of OpenVINS' MSCKF updater.
//
// Clones: at each LiDAR frame the IMU pose at the frame's reference time (attitude and position errors
// of the INS block, GIL order) is cloned into the EkfState through augment (J selects the two 3x3
// blocks, no noise: the cross-correlations with everything are kept); its nominal pose (R_e_b, p_ecef)
// is kept here beside its features. When the window holds more than window_size clones the oldest is
// marginalised (its rows and columns removed). The filter folds every update's dx into the clones
// (fold()), whichever updater made it.
//
// Update of frame j (the newest clone) against each older clone i:
// 1. each edge feature of j carried into i (point_in_frame) and matched to a line of i's edges, each
//    plane feature to a plane of i's plane points (FeatureFrame);
// 2. outliers out: per pair and kind, residuals beyond robust_k times their robust spread (median
//    absolute residual) are dropped (a car driving beside the vehicle moves by decimetres between
//    frames: within the configured 0.2 m noise, far outside the static scene's centimetres); then a
//    chi-square gate per correspondence on its own innovation (rows against H P H' + R over the two
//    clones), noise sigma_line_m (each of the 2 rows) / sigma_plane_m;
// 3. compression: the rows of a pair depend on the relative pose only (H_i = -H_j M exactly), so the
//    whitened rows are replaced without loss by at most 6 rows along the eigenvectors of H_j' H_j
//    (attitude columns scaled by lidar.update.degeneracy_length_m to make the directions comparable);
// 4. degeneracy: a direction whose information gives a sigma above degeneracy_sigma_m, or less than
//    degeneracy_ratio of the best direction's (a corridor along its axis, an open field) is dropped: only the constrained directions are
//    updated, and the frame is reported as degenerate with the count of dropped directions;
// 5. the compressed rows of all pairs stacked over the clone blocks, one joint chi-square gate on the
//    frame, one Joseph-form update.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "gilnav/core/chi_square.hpp"
#include "gilnav/core/time.hpp"
#include "gilnav/filter/ekf_state.hpp"
#include "gilnav/lidar/feature_frame.hpp"
#include "gilnav/lidar/feature_residuals.hpp"

namespace gilnav {

class Config;

struct LidarUpdateOptions {
  bool enabled = true;             // lidar.update.enabled: false = clones kept, no update (ablation)
  // lidar.update.use_lines: off by default. On the simulated streets the edge features (corners of
  // parked and moving vehicles, poles) bias the relative motion: with lines, gil was worse than ppp_ins
  // on partly_blocked / difficult seed 1 (E RMSE 0.87 vs 0.39 m, 5.4 vs 1.2 m) and on a 40 s test
  // drive; without, neutral (README, GIL section). Kept for ablations and scenes with good corners.
  bool use_lines = false;
  bool use_planes = true;          // lidar.update.use_planes
  int window_size = 4;             // lidar.update.window_size: clones in the window (GIL Table 2)
  double sigma_line_m = 0.1;       // lidar.update.sigma_line_m: per row of the point-to-line residual
  double sigma_plane_m = 0.2;      // lidar.update.sigma_plane_m
  // lidar.update.robust_k: a correspondence whose residual exceeds robust_k times the frame's robust
  // spread (1.4826 x the median absolute residual of its kind, per pair) is an outlier (moving vehicles
  // and people, wrong matches), whatever the configured noise says; 0 = off.
  double robust_k = 3.0;
  double correspondence_probability = 0.99;  // lidar.update.correspondence_gate_probability
  double frame_probability = 0.999;          // lidar.update.frame_gate_probability
  int min_correspondences = 20;    // lidar.update.min_correspondences: per pair
  double degeneracy_length_m = 10.0;  // lidar.update.degeneracy_length_m: attitude-to-metres scale
  double degeneracy_sigma_m = 0.5;    // lidar.update.degeneracy_sigma_m
  // lidar.update.degeneracy_ratio: a direction with less than this share of the best direction's
  // information is degenerate too (the noise of fitted normals lends every direction a little
  // information: open ground "constrains" x and y to centimetres through normals tilted by the noise).
  double degeneracy_ratio = 0.005;
  MatchOptions match;              // lidar.match.*
  void load(Config& cfg);
};

// What one frame's update did (for the run summary and updates.csv).
struct LidarFrameResult {
  enum class Outcome { Applied, FirstFrame, NoCorrespondences, Rejected, NoRoom, Disabled } outcome = Outcome::FirstFrame;
  int correspondences = 0;          // matched and inside the per-correspondence gate
  int gated = 0;                    // matched but outside the chi-square gate
  int outliers = 0;                 // matched but beyond the robust spread
  int unmatched = 0;
  int rows = 0;                     // compressed rows of the update
  int degenerate_directions = 0;    // dropped directions over the pairs
  int pairs = 0, degenerate_pairs = 0;
  double nis = 0.0;
  UpdateOutcome update = UpdateOutcome::Applied;
};
const char* lidar_outcome_name(LidarFrameResult::Outcome o);

class LidarUpdater {
 public:
  LidarUpdater(const LidarUpdateOptions& opt, const Extrinsic& ext);
  ~LidarUpdater();

  // Clones the INS pose (block {kBlockIns, 0}, attitude at att_col, position at pos_col of the block)
  // at time t with its features, then updates against the older clones and marginalises the oldest
  // beyond the window. R_e_b / p_ecef: the nominal IMU pose at t. The caller folds dx afterwards.
  LidarFrameResult process(EkfState& state, const GpsTime& t, const Eigen::Matrix3d& R_e_b, const Eigen::Vector3d& p_ecef,
                           int att_col, int pos_col, const FeatureCloud& features);
  // Folds dx of the clone blocks into the clones' nominal poses (call before EkfState::clear_dx).
  void fold(const EkfState& state);
  // Drops every clone (a filter restart: the state was cleared).
  void reset();
  // Removes every clone from the state too (the INS pose jumped: a heading reset).
  void drop_all(EkfState& state);
  int clones() const { return static_cast<int>(window_.size()); }

 private:
  struct Clone {
    int id = 0;
    GpsTime t;
    Pose3d pose;
    FeatureFrame frame;
  };
  // Accumulates one pair's whitened normal matrices; false when too few correspondences.
  bool accumulate_pair(const EkfState& state, const Clone& ci, const Clone& cj, const FeatureCloud& f, LidarFrameResult& res);
  // Compresses the accumulated pair (older clone window_[pair], the newest) into rows_*; returns their count.
  int append_pair_rows(int pair, LidarFrameResult& res);

  LidarUpdateOptions opt_;
  Extrinsic ext_;
  std::vector<Clone> window_;        // oldest first (capacity window_size + 1 kept)
  std::vector<FeatureFrame> spare_;  // frames of marginalised clones, reused
  std::vector<BlockKey> clone_from_;  // {INS block}: what a clone is augmented from
  std::size_t max_sizes_[4] = {0, 0, 0, 0};  // largest edges, planes, edges_dense, planes_dense of a frame so far
  int next_id_ = 0;
  // Work: per-pair accumulations, stacked rows.
  Eigen::Matrix<double, 6, 6> A_, B_;
  Eigen::Matrix<double, 6, 1> c_;
  std::vector<Eigen::Matrix<double, 1, 12>> rows_H_;  // [H_i | H_j] per compressed row
  std::vector<double> rows_r_;
  std::vector<int> rows_pair_;                        // index of the older clone in window_
  struct Candidate {
    Eigen::Vector2d r;                  // innovation (rows: 2 for a line, 1 for a plane)
    Eigen::Matrix<double, 2, 6> Hi, Hj;
    int rows = 1;
  };
  std::vector<Candidate> cand_;
  std::vector<double> abs_r_;
  std::vector<std::pair<BlockKey, int>> blocks_;  // the update's blocks (capacity kept)
  std::vector<int> block_of_pair_;
  Measurement meas_;
  Eigen::MatrixXd J_clone_, Q_clone_;
  ChiSquareGate gate_corr_, gate_frame_;
};

}  // namespace gilnav
