// Static 3-D kd-tree (see kd_tree.hpp).
#include "gilnav/lidar/kd_tree.hpp"

#include <algorithm>
#include <numeric>

#include "gilnav/core/buffers.hpp"

namespace gilnav {
namespace {
constexpr int kLeafSize = 12;

std::size_t max_nodes(std::size_t n) {
  // A node of more than kLeafSize points splits into halves of at least kLeafSize / 2: at most
  // 2 n / (kLeafSize / 2) nodes.
  return 2 * (n / (kLeafSize / 2) + 1);
}

}  // namespace

void KdTree3::reserve(std::size_t n) {
  reserve_with_headroom(pts_, n);
  reserve_with_headroom(sorted_, n);
  reserve_with_headroom(index_, n);
  reserve_with_headroom(nodes_, max_nodes(n));
}

void KdTree3::build(const std::vector<Eigen::Vector3d>& points) {
  reserve_with_headroom(pts_, points.size());
  pts_.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) pts_[i] = points[i].cast<float>();
  finish_build();
}

void KdTree3::build(const std::vector<Eigen::Vector3f>& points) {
  assign_with_headroom(pts_, points);
  finish_build();
}

void KdTree3::finish_build() {
  const int n = static_cast<int>(pts_.size());
  reserve_with_headroom(index_, pts_.size());
  index_.resize(pts_.size());
  std::iota(index_.begin(), index_.end(), 0);
  nodes_.clear();
  reserve_with_headroom(nodes_, max_nodes(pts_.size()));
  if (n > 0) build_node(0, n);
  // Points into tree order (through the kept second buffer: both keep their capacity).
  reserve_with_headroom(sorted_, pts_.size());
  sorted_.resize(pts_.size());
  for (int i = 0; i < n; ++i) sorted_[i] = pts_[index_[i]];
  pts_.swap(sorted_);
}

int KdTree3::build_node(int begin, int end) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  if (end - begin <= kLeafSize) {
    nodes_[id].dim = -1;
    nodes_[id].left = begin;
    nodes_[id].right = end;
    return id;
  }
  Eigen::Vector3f lo = pts_[index_[begin]], hi = lo;
  for (int i = begin + 1; i < end; ++i) {
    lo = lo.cwiseMin(pts_[index_[i]]);
    hi = hi.cwiseMax(pts_[index_[i]]);
  }
  int dim = 0;
  (hi - lo).maxCoeff(&dim);
  const int mid = begin + (end - begin) / 2;
  std::nth_element(index_.begin() + begin, index_.begin() + mid, index_.begin() + end,
                   [&](std::int32_t a, std::int32_t b) { return pts_[a][dim] < pts_[b][dim]; });
  const float split = pts_[index_[mid]][dim];
  const int left = build_node(begin, mid);
  const int right = build_node(mid, end);
  nodes_[id].dim = dim;
  nodes_[id].split = split;
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

template <class Visit>
void KdTree3::search(int node, const Eigen::Vector3f& q, float& worst, Visit& visit) const {
  const Node& nd = nodes_[node];
  if (nd.dim < 0) {
    for (int i = nd.left; i < nd.right; ++i) {
      const float d2 = (pts_[i] - q).squaredNorm();
      if (d2 < worst) worst = visit(i, d2);
    }
    return;
  }
  const float diff = q[nd.dim] - nd.split;
  const int near = diff < 0 ? nd.left : nd.right;
  const int far = diff < 0 ? nd.right : nd.left;
  search(near, q, worst, visit);
  if (diff * diff < worst) search(far, q, worst, visit);
}

int KdTree3::knn(const Eigen::Vector3f& q, int k, float max_d2, int* idx, float* d2) const {
  if (pts_.empty() || k <= 0) return 0;
  k = std::min(k, 64);
  int n = 0;
  float worst = max_d2;
  // Sorted insertion into the k best (tree positions in idx while searching).
  auto visit = [&](int i, float dd) {
    int j = n < k ? n++ : k - 1;
    while (j > 0 && d2[j - 1] > dd) {
      d2[j] = d2[j - 1];
      idx[j] = idx[j - 1];
      --j;
    }
    d2[j] = dd;
    idx[j] = i;
    return n < k ? max_d2 : d2[k - 1];
  };
  search(0, q, worst, visit);
  for (int i = 0; i < n; ++i) idx[i] = index_[idx[i]];
  return n;
}

int KdTree3::nearest(const Eigen::Vector3f& q, float max_d2, float* d2) const {
  if (pts_.empty()) return -1;
  int best = -1;
  float worst = max_d2;
  auto visit = [&](int i, float dd) {
    best = i;
    return dd;
  };
  search(0, q, worst, visit);
  if (d2) *d2 = worst;
  return best < 0 ? -1 : index_[best];
}

}  // namespace gilnav
