// FeatureFrame: the features of one frame with a kd-tree per kind (own KdTree3, kd_tree.hpp; faster than
// PCL's KdTreeFLANN on these sizes, bench/lidar_bench.cpp), and the line / plane fits of the matching.
#include "gilnav/lidar/feature_frame.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "gilnav/core/buffers.hpp"
#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/lidar/kd_tree.hpp"

namespace gilnav {

void MatchOptions::load(Config& cfg) {
  cfg.get("lidar.match.line_neighbours", line_neighbours, 2, 64);
  cfg.get("lidar.match.plane_neighbours", plane_neighbours, 3, 64);
  cfg.get_positive("lidar.match.max_neighbour_distance_m", max_neighbour_distance_m);
  cfg.get("lidar.match.line_min_eigen_ratio", line_min_eigen_ratio, 1.0);
  cfg.get_positive("lidar.match.plane_max_rms_m", plane_max_rms_m);
  cfg.get("lidar.match.plane_min_spread_m", plane_min_spread_m, 0.0);
  cfg.get("lidar.match.line_min_spread_m", line_min_spread_m, 0.0);
}

struct FeatureFrame::Impl {
  FeatureCloud features;
  KdTree3 edges, planes;
  const std::vector<Eigen::Vector3d>* edge_pts = &features.edges;  // what the trees hold
  const std::vector<Eigen::Vector3d>* plane_pts = &features.planes;
};

FeatureFrame::FeatureFrame() : impl_(std::make_unique<Impl>()) {}
FeatureFrame::~FeatureFrame() = default;
FeatureFrame::FeatureFrame(FeatureFrame&&) noexcept = default;  // Impl lives on the heap: its pointers stay valid
FeatureFrame& FeatureFrame::operator=(FeatureFrame&&) noexcept = default;

void FeatureFrame::build(const FeatureCloud& features) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  assign_with_headroom(impl_->features.edges, features.edges);
  assign_with_headroom(impl_->features.planes, features.planes);
  assign_with_headroom(impl_->features.edges_dense, features.edges_dense);
  assign_with_headroom(impl_->features.planes_dense, features.planes_dense);
  impl_->features.candidates = features.candidates;
  impl_->features.rejected_occluded = features.rejected_occluded;
  impl_->features.rejected_parallel = features.rejected_parallel;
  const auto& fc = impl_->features;
  impl_->edge_pts = fc.edges_dense.empty() ? &fc.edges : &fc.edges_dense;
  impl_->plane_pts = fc.planes_dense.empty() ? &fc.planes : &fc.planes_dense;
  impl_->edges.build(*impl_->edge_pts);
  impl_->planes.build(*impl_->plane_pts);
}

void FeatureFrame::reserve(std::size_t edges, std::size_t planes, std::size_t edges_dense, std::size_t planes_dense) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  reserve_with_headroom(impl_->features.edges, edges);
  reserve_with_headroom(impl_->features.planes, planes);
  reserve_with_headroom(impl_->features.edges_dense, edges_dense);
  reserve_with_headroom(impl_->features.planes_dense, planes_dense);
  impl_->edges.reserve(std::max(edges, edges_dense));
  impl_->planes.reserve(std::max(planes, planes_dense));
}

const FeatureCloud& FeatureFrame::features() const {
  if (!impl_) throw Error("FeatureFrame used after it was moved from");
  return impl_->features;
}

namespace {

// Mean and scatter (covariance / n) of the points idx[0..n) of pts; eigenvalues ascending.
void scatter(const std::vector<Eigen::Vector3d>& pts, const int* idx, int n, Eigen::Vector3d* mean,
             Eigen::Vector3d* eval, Eigen::Matrix3d* evec) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) m += pts[idx[i]];
  m /= n;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = pts[idx[i]] - m;
    C.noalias() += d * d.transpose();
  }
  C /= n;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);
  *mean = m;
  *eval = es.eigenvalues();
  *evec = es.eigenvectors();
}

}  // namespace

// The k nearest edges, all within the distance; accepted when the largest eigenvalue of their scatter is
// at least line_min_eigen_ratio times the middle one.
bool FeatureFrame::match_line(const Eigen::Vector3d& q, const MatchOptions& opt, LineFeature* line) const {
  if (!impl_) return false;
  const int k = std::clamp(opt.line_neighbours, 2, 64);
  int idx[64];
  float d2[64];
  const float r = static_cast<float>(opt.max_neighbour_distance_m);
  const int n = impl_->edges.knn(q.cast<float>(), k, r * r, idx, d2);
  if (n < k) return false;
  Eigen::Vector3d mean, eval;
  Eigen::Matrix3d evec;
  scatter(*impl_->edge_pts, idx, n, &mean, &eval, &evec);
  if (!(eval(2) > 1e-12) || eval(2) < opt.line_min_eigen_ratio * eval(1) || std::sqrt(eval(2)) < opt.line_min_spread_m) return false;
  line->a = mean;
  line->u = evec.col(2).normalized();
  return true;
}

// The k nearest planes, all within the distance; accepted when their RMS distance from the fitted plane
// (sqrt of the smallest eigenvalue) is at most plane_max_rms_m and they are not (nearly) on one line
// (middle eigenvalue at least 3 times the smallest).
bool FeatureFrame::match_plane(const Eigen::Vector3d& q, const MatchOptions& opt, PlaneFeature* plane) const {
  if (!impl_) return false;
  const int k = std::clamp(opt.plane_neighbours, 3, 64);
  int idx[64];
  float d2[64];
  const float r = static_cast<float>(opt.max_neighbour_distance_m);
  const int n = impl_->planes.knn(q.cast<float>(), k, r * r, idx, d2);
  if (n < k) return false;
  Eigen::Vector3d mean, eval;
  Eigen::Matrix3d evec;
  scatter(*impl_->plane_pts, idx, n, &mean, &eval, &evec);
  const double rms = std::sqrt(std::max(0.0, eval(0)));
  if (rms > opt.plane_max_rms_m || !(eval(1) > 3.0 * eval(0)) || !(eval(1) > 1e-12) ||
      std::sqrt(eval(1)) < opt.plane_min_spread_m)
    return false;
  plane->a = mean;
  plane->n = evec.col(0).normalized();
  return true;
}

}  // namespace gilnav
