// A static 3-D kd-tree for the LiDAR front end's nearest-neighbour searches (feature frames, scan
// registration): median split on the widest axis, small leaves scanned linearly, points stored in float
// in tree order for cache locality. Built once per frame; queries are const and thread-safe.
// bench/lidar_bench.cpp compares it with PCL's KdTreeFLANN on the same points and queries.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace gilnav {

class KdTree3 {
 public:
  // Copies the points (reusing this object's memory).
  void build(const std::vector<Eigen::Vector3d>& points);
  void build(const std::vector<Eigen::Vector3f>& points);
  std::size_t size() const { return pts_.size(); }
  // Room for n points without allocating in build (grows with headroom; never shrinks).
  void reserve(std::size_t n);

  // The k nearest points within sqrt(max_d2) of q, nearest first: their indices (into the vector given
  // to build) in idx[0..n), squared distances in d2[0..n); returns n (<= k). k <= 64.
  int knn(const Eigen::Vector3f& q, int k, float max_d2, int* idx, float* d2) const;
  // The nearest point within sqrt(max_d2): its index, or -1.
  int nearest(const Eigen::Vector3f& q, float max_d2, float* d2 = nullptr) const;

 private:
  struct Node {
    float split = 0.0f;
    std::int32_t dim = -1;             // -1: leaf [begin, end)
    std::int32_t left = 0, right = 0;  // child nodes (inner), or begin / end (leaf)
  };
  int build_node(int begin, int end);
  template <class Visit>
  void search(int node, const Eigen::Vector3f& q, float rd, float* off, float& worst, Visit& visit) const;
  void finish_build();

  std::vector<Node> nodes_;
  std::vector<Eigen::Vector3f> pts_;  // tree order
  std::vector<std::int32_t> index_;   // tree order -> input index
  struct Item {
    Eigen::Vector3f p;
    std::int32_t index;
  };
  std::vector<Item> items_;  // the build's working copy
};

}  // namespace gilnav
