// One LiDAR frame's features with their search structures, built once per frame (GIL eq. 18: the
// features of a newer frame are carried into this frame and matched here): the nearest edge points
// give a line (principal direction of >= 2 points, with a linearity check), the nearest plane points
// a plane (>= 3 points, with a flatness check). An own static kd-tree (lidar/kd_tree.hpp; 2.5-4x
// faster than PCL's KdTreeFLANN in bench/lidar_bench.cpp) is behind the interface (pimpl).
#pragma once

#include <cstddef>
#include <memory>

#include "gilnav/lidar/feature_extraction.hpp"
#include "gilnav/lidar/feature_residuals.hpp"

namespace gilnav {

struct MatchOptions {
  int line_neighbours = 5;                 // nearest edge points for a line
  int plane_neighbours = 8;                // nearest plane points for a plane
  double max_neighbour_distance_m = 1.5;   // the farthest of them
  double line_min_eigen_ratio = 3.0;       // largest / middle eigenvalue of the edge points' scatter
  // Extent of the edge points along their line (sqrt of the largest eigenvalue): the sharp points of one
  // ring on a pole or corner lie within a few centimetres and give a line of any direction.
  double line_min_spread_m = 0.2;
  double plane_max_rms_m = 0.03;           // RMS distance of the plane points from their plane
  // Spread of the plane points along their second axis (sqrt of the middle eigenvalue of the scatter):
  // points along one ring (a line) give a plane of any tilt about it; below this they are no plane.
  double plane_min_spread_m = 0.3;
  // Keys lidar.match.* (config/default.yaml).
  void load(Config& cfg);
};

class FeatureFrame {
 public:
  FeatureFrame();
  ~FeatureFrame();
  FeatureFrame(FeatureFrame&&) noexcept;
  FeatureFrame& operator=(FeatureFrame&&) noexcept;

  // Copies the features and builds the trees (reusing this object's memory where it can). The trees
  // hold edges_dense / planes_dense where the cloud has them, else edges / planes.
  void build(const FeatureCloud& features);
  // Room for a cloud of these sizes (edges, planes, edges_dense, planes_dense) without allocating in
  // build: the frames of a window are sized for the largest cloud seen (grows with headroom).
  void reserve(std::size_t edges, std::size_t planes, std::size_t edges_dense, std::size_t planes_dense);
  const FeatureCloud& features() const;

  // q: a point in this frame's LiDAR frame. False when no line / plane passes the checks.
  bool match_line(const Eigen::Vector3d& q, const MatchOptions& opt, LineFeature* line) const;
  bool match_plane(const Eigen::Vector3d& q, const MatchOptions& opt, PlaneFeature* plane) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gilnav
