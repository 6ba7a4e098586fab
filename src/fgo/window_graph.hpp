// The graph's store: keyframes (pose, speed/biases, GNSS clocks and wet delay), the auxiliary blocks
// that outlive a keyframe (ambiguities of satellite arcs, the latest wet delay), the factors, the Ceres
// problem over them, and the marginalisation of the oldest keyframe into a prior (marginalization.hpp).
// With keep_history (fgo_ds) nothing marginalised is destroyed: keyframes, blocks and factors move to an
// archive that the batch stage solves again.
#pragma once

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <array>
#include <deque>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "factors.hpp"
#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"
#include "gilnav/lidar/feature_extraction.hpp"
#include "gilnav/lidar/feature_frame.hpp"
#include "marginalization.hpp"
#include "pose_manifold.hpp"

namespace gilnav::fgo {

enum class FactorKind { Imu, NavPrior, Ppp, Position, ZwdWalk, ZwdPrior, Lidar, Marginal, Multiscan, Vehicle, Dd };

struct FactorRec {
  FactorKind kind = FactorKind::Imu;
  std::unique_ptr<ceres::CostFunction> cost;
  std::unique_ptr<ceres::LossFunction> loss;  // may be null
  std::vector<double*> blocks;
  ceres::ResidualBlockId id = nullptr;
  int keyframe = -1;      // id of the keyframe it was made at
  bool excluded = false;  // removed as an outlier (kept in the archive, not solved)
};

struct Keyframe {
  int id = 0;
  GpsTime t;
  double pose[kPoseAmbient] = {0, 0, 0, 1, 0, 0, 0};
  double sb[kSpeedBias] = {0};
  std::unique_ptr<ImuPreintegration> pre;  // from the previous keyframe to this one (null for the first)
  bool gnss = false;
  std::array<double, kNumGnssSystems> clock{};
  std::array<bool, kNumGnssSystems> has_clock{};
  double* zwd = nullptr;  // the wet delay made at this keyframe (an auxiliary block), if any
  int num_sats = 0;
  bool lidar = false;
  std::unique_ptr<FeatureFrame> frame;  // LiDAR keyframes: the features and their search trees
  FeatureCloud sparse;                  // its sparse features (kept in the archive, the trees are not)
  NavState nav() const;
};

class WindowGraph {
 public:
  explicit WindowGraph(bool keep_history);
  ~WindowGraph();

  // A new keyframe at the back of the window with initial values (pre: from the previous keyframe).
  Keyframe& add_keyframe(const GpsTime& t, const NavState& init, std::unique_ptr<ImuPreintegration> pre);
  // A block that outlives keyframes (live: kept in the prior when its factors are marginalised; an
  // ambiguity of an arc that goes on, the latest wet delay). The pointer stays valid until it is dropped.
  double* add_aux(double value, bool live);
  void set_live(double* aux, bool live);
  void add_clock_block(Keyframe& kf, int sys, double value);
  // Adds a factor (the graph owns cost and loss).
  FactorRec& add_factor(FactorKind kind, std::unique_ptr<ceres::CostFunction> cost, std::unique_ptr<ceres::LossFunction> loss,
                        std::vector<double*> blocks, int keyframe);
  void exclude(FactorRec& f);  // out of the problem (an outlier), kept in the records

  ceres::Solver::Summary solve(int max_iterations, double max_time_s);
  // Marginalises the oldest keyframe (and auxiliary blocks no longer live whose factors all go with it).
  // False with a reason when the Schur step failed: the keyframe is then dropped with its factors and no
  // prior is kept for them (information lost, reported by the caller).
  bool marginalize_oldest(std::string* why);
  // The marginal covariance of the newest keyframe at the current estimate (ceres::Covariance, sparse QR
  // of the window's Jacobian with the robust losses applied): pose in its tangent [dtheta ECEF, dp ECEF],
  // velocity (ECEF). False when the window's information is singular or the computation fails.
  bool newest_covariance(Eigen::Matrix<double, 6, 6>* pose_cov, Eigen::Matrix3d* vel_cov);

  std::deque<std::unique_ptr<Keyframe>>& keyframes() { return kfs_; }
  const std::deque<std::unique_ptr<Keyframe>>& keyframes() const { return kfs_; }
  std::vector<std::unique_ptr<FactorRec>>& factors() { return factors_; }
  // fgo_ds: the marginalised keyframes and factors, oldest first.
  std::vector<std::unique_ptr<Keyframe>>& archived_keyframes() { return archive_kfs_; }
  std::vector<std::unique_ptr<FactorRec>>& archived_factors() { return archive_factors_; }
  const PoseManifold* pose_manifold() const { return &pose_manifold_; }
  bool is_pose(const double* b) const;
  int block_tangent(const double* b) const;  // tangent size of a known block
  void clear();
  // Counts for diagnostics: auxiliary blocks (live ones), factors by kind.
  std::string census() const;

 private:
  BlockInfo info(double* b) const;
  void remove_factor_from_problem(FactorRec& f);

  bool keep_history_;
  PoseManifold pose_manifold_;
  std::unique_ptr<ceres::Problem> problem_;
  std::deque<std::unique_ptr<Keyframe>> kfs_;
  std::vector<std::unique_ptr<FactorRec>> factors_;
  struct Aux {
    std::unique_ptr<double> v;
    bool live = true;
  };
  std::unordered_map<const double*, Aux> aux_;
  std::unordered_map<const double*, int> sizes_;  // every block in the problem: its ambient size
  std::vector<std::unique_ptr<Keyframe>> archive_kfs_;
  std::vector<std::unique_ptr<FactorRec>> archive_factors_;
  std::vector<std::unique_ptr<double>> archive_aux_;
  int next_id_ = 0;
};

}  // namespace gilnav::fgo
