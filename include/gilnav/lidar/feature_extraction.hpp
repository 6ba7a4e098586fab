// LOAM-style features of one sweep (Zhang & Singh 2014): per ring, in firing order, the curvature of
// each point over its neighbours along the ring; the sharpest points are edges, the flattest planes,
// taken per sector so they spread around the sweep, with a bounded total. Points outside the range
// window, occluded points (the near side of a depth jump keeps, the far side is dropped) and points
// on surfaces nearly parallel to the beam are not selected.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "gilnav/io/point_cloud.hpp"

namespace gilnav {

class Config;

struct FeatureOptions {
  double min_range_m = 5.0, max_range_m = 100.0;
  int curvature_half_window = 5;      // neighbours each side along the ring
  int sectors_per_ring = 6;
  int max_edges_per_sector = 2, max_planes_per_sector = 10;
  // c = (sum_{j=-w..w} r_{i+j} - (2w+1) r_i)^2 [m^2] (LIO-SAM's form of LOAM's curvature; r = range,
  // w = curvature_half_window): a 90 deg corner facing the sensor at 10 m with 0.2 deg steps gives ~1.1,
  // a flat surface with 1 cm range noise ~0.01.
  double edge_curvature_min = 1.0;    // [m^2]
  double plane_curvature_max = 0.1;   // [m^2]
  int max_edges = 400, max_planes = 1200;  // per sweep
  // The frame's side of the matching (LOAM's "less sharp" / "less flat" points, FeatureCloud::*_dense):
  // per sector up to dense_edges_per_sector points with c > edge_curvature_min, and every selectable
  // point with c < plane_curvature_max thinned to one per dense_voxel_m voxel. 0 = none.
  // Edges on the near side of a depth jump (the outline of a pole, a trunk, a car against what lies
  // behind) are where the beam grazes a curved surface: the points slide round it as the sensor moves,
  // and the lines they give are off by a fraction of its radius in the direction of motion, which biased
  // the heading of the LiDAR odometry by tenths of a degree per minute. Off: only creases (corners,
  // where both sides are surfaces) are edges.
  bool silhouette_edges = false;
  int dense_edges_per_sector = 10;
  double dense_voxel_m = 0.3;
  // Keys lidar.features.<field> (config/default.yaml); the curvature thresholds as
  // lidar.features.edge_curvature_min_m2 / plane_curvature_max_m2.
  void load(Config& cfg);
};

struct FeatureCloud {
  std::vector<Eigen::Vector3d> edges, planes;  // in the LiDAR frame (de-skewed)
  // Denser sets for the frame the features of another frame are matched in (FeatureFrame::build
  // searches these when not empty, else edges / planes).
  std::vector<Eigen::Vector3d> edges_dense, planes_dense;
  int candidates = 0;          // points inside the range window
  int rejected_occluded = 0, rejected_parallel = 0;
  void clear();
};

// points: one sweep with ring and time filled (sweep_preparation.hpp), any order; rings = laser count.
// `out` keeps its capacity across sweeps.
void extract_features(const std::vector<PointXYZIRT>& points, int rings, const FeatureOptions& opt, FeatureCloud* out);

}  // namespace gilnav
