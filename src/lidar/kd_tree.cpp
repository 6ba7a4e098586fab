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
  reserve_with_headroom(items_, n);
  reserve_with_headroom(index_, n);
  reserve_with_headroom(nodes_, max_nodes(n));
}

void KdTree3::build(const std::vector<Eigen::Vector3d>& points) {
  reserve_with_headroom(items_, points.size());
  items_.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) items_[i] = Item{points[i].cast<float>(), static_cast<std::int32_t>(i)};
  finish_build();
}

void KdTree3::build(const std::vector<Eigen::Vector3f>& points) {
  reserve_with_headroom(items_, points.size());
  items_.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) items_[i] = Item{points[i], static_cast<std::int32_t>(i)};
  finish_build();
}

// The points are partitioned in place with their input indices beside them (contiguous, not through an
// index array: the build's nth_element then reads memory in order), and copied out in tree order.
void KdTree3::finish_build() {
  const int n = static_cast<int>(items_.size());
  nodes_.clear();
  reserve_with_headroom(nodes_, max_nodes(items_.size()));
  if (n > 0) build_node(0, n);
  reserve_with_headroom(pts_, items_.size());
  reserve_with_headroom(index_, items_.size());
  pts_.resize(items_.size());
  index_.resize(items_.size());
  for (int i = 0; i < n; ++i) {
    pts_[i] = items_[i].p;
    index_[i] = items_[i].index;
  }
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
  Eigen::Vector3f lo = items_[begin].p, hi = lo;
  for (int i = begin + 1; i < end; ++i) {
    lo = lo.cwiseMin(items_[i].p);
    hi = hi.cwiseMax(items_[i].p);
  }
  int dim = 0;
  (hi - lo).maxCoeff(&dim);
  const int mid = begin + (end - begin) / 2;
  std::nth_element(items_.begin() + begin, items_.begin() + mid, items_.begin() + end,
                   [dim](const Item& a, const Item& b) { return a.p[dim] < b.p[dim]; });
  const float split = items_[mid].p[dim];
  const int left = build_node(begin, mid);
  const int right = build_node(mid, end);
  nodes_[id].dim = dim;
  nodes_[id].split = split;
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

// Arya and Mount's incremental distance: rd is the squared distance from q to the node's cell, off[d]
// q's offset from the cell along d. A far child is entered only when its cell, not just its splitting
// plane, is nearer than the current k-th best.
template <class Visit>
void KdTree3::search(int node, const Eigen::Vector3f& q, float rd, float* off, float& worst, Visit& visit) const {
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
  search(near, q, rd, off, worst, visit);
  const float old = off[nd.dim];
  const float rd_far = rd - old * old + diff * diff;
  if (rd_far < worst) {
    off[nd.dim] = diff;
    search(far, q, rd_far, off, worst, visit);
    off[nd.dim] = old;
  }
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
  float off[3] = {0.0f, 0.0f, 0.0f};
  search(0, q, 0.0f, off, worst, visit);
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
  float off[3] = {0.0f, 0.0f, 0.0f};
  search(0, q, 0.0f, off, worst, visit);
  if (d2) *d2 = worst;
  return best < 0 ? -1 : index_[best];
}

}  // namespace gilnav
