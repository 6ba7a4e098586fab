// Scan-to-scan registration (`gilnav register`): point-to-plane ICP with the same residual functions the
// estimators use (feature_residuals.hpp; pose_i = identity = the target frame, pose_j = T_target_source,
// Extrinsic identity). The target is downsampled on a voxel grid (one centroid per voxel) and each of its
// points gets a plane from the PCA of its nearest neighbours (computed the first time it is matched); the
// source is downsampled on a coarser grid. Gauss-Newton with Cauchy weights, correspondences re-found every
// iteration (nearest target point with a plane, within a distance that shrinks over three stages).
//
// Covariance: the error of T_target_source in the left perturbation of the target frame,
//   R_true = so3_exp(dtheta) R_target_source, p_true = p_target_source + dp, order [dtheta (rad), dp (m)],
// = sigma^2 (H' W H)^-1 of the last iteration, sigma^2 = sum(w r^2) / (n - 6). Residuals of neighbouring
// points are correlated (shared planes, voxel structure), so this is a lower bound of the real error.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "gilnav/io/point_cloud.hpp"

namespace gilnav {

struct RegistrationOptions {
  double min_range_m = 2.0, max_range_m = 150.0;  // points of either scan used (range from its origin)
  double target_voxel_m = 0.5;    // target grid (planes fitted on it)
  double source_voxel_m = 0.8;    // source grid (residuals)
  int normal_neighbours = 10;     // target points in a plane fit
  double normal_radius_m = 1.5;   // farthest of them
  double normal_max_rms_m = 0.1;  // RMS distance of them from their plane
  int max_iterations = 60;        // all stages
  double converge_rotation_rad = 1e-5, converge_translation_m = 1e-5;  // last stage's step
  int min_correspondences = 30;
};

struct RegistrationResult {
  Eigen::Matrix4d T_target_source = Eigen::Matrix4d::Identity();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  int iterations = 0;
  int inliers = 0;           // correspondences of the last iteration with |r| < 3 Cauchy scales
  int source_points = 0, target_points = 0;  // after downsampling
  double rms_m = 0.0;        // RMS point-to-plane residual of the inliers
  bool converged = false;
  std::string message;
};

// Aligns source to target starting from init (T_target_source). Never throws for poor data: an empty or
// too small cloud, a degenerate geometry or no convergence give converged = false and a message.
RegistrationResult register_scans(const std::vector<PointXYZIRT>& source, const std::vector<PointXYZIRT>& target,
                                  const Eigen::Matrix4d& init, const RegistrationOptions& opt = {});

// Centroids of the occupied voxels (edge voxel_m) of the points with range in [min_range_m, max_range_m].
std::vector<Eigen::Vector3d> voxel_downsample(const std::vector<PointXYZIRT>& points, double voxel_m, double min_range_m,
                                              double max_range_m);

}  // namespace gilnav
