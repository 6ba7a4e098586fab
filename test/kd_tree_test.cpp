// The LiDAR front end's kd-tree against brute force: the k nearest within a radius, nearest first, and
// the single nearest, on clustered points (ground, walls: many equal coordinates) and random ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <utility>
#include <vector>

#include "gilnav/lidar/kd_tree.hpp"

namespace gilnav {
namespace {

std::vector<Eigen::Vector3f> scene(int n, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-30.0f, 30.0f);
  std::vector<Eigen::Vector3f> p;
  for (int i = 0; i < n; ++i) {
    const int kind = i % 3;
    if (kind == 0) p.emplace_back(u(rng), u(rng), -1.8f);                          // ground
    else if (kind == 1) p.emplace_back(12.0f, u(rng), 0.1f * std::round(10 * u(rng)));  // a wall
    else p.emplace_back(u(rng), u(rng), 0.2f * u(rng));
  }
  return p;
}

TEST(KdTree3, KnnAndNearestEqualBruteForce) {
  std::mt19937 rng(7);
  const auto pts = scene(6000, rng);
  KdTree3 tree;
  tree.build(pts);
  ASSERT_EQ(tree.size(), pts.size());
  std::uniform_real_distribution<float> u(-32.0f, 32.0f);
  int idx[64];
  float d2[64];
  for (int q = 0; q < 500; ++q) {
    const Eigen::Vector3f x(u(rng), u(rng), 0.1f * u(rng));
    const int k = 1 + q % 12;
    const float max_d2 = q % 2 ? 2.25f : 1e6f;
    std::vector<std::pair<float, int>> all;
    for (size_t i = 0; i < pts.size(); ++i) {
      const float d = (pts[i] - x).squaredNorm();
      if (d < max_d2) all.emplace_back(d, static_cast<int>(i));
    }
    std::sort(all.begin(), all.end());
    const int n = tree.knn(x, k, max_d2, idx, d2);
    ASSERT_EQ(n, std::min<int>(k, static_cast<int>(all.size()))) << q;
    for (int j = 0; j < n; ++j) {
      EXPECT_FLOAT_EQ(d2[j], all[static_cast<size_t>(j)].first) << q << " " << j;  // equal distances may swap indices
      EXPECT_FLOAT_EQ((pts[static_cast<size_t>(idx[j])] - x).squaredNorm(), d2[j]);
    }
    float dn = 0.0f;
    const int best = tree.nearest(x, max_d2, &dn);
    if (all.empty()) {
      EXPECT_EQ(best, -1);
    } else {
      ASSERT_GE(best, 0);
      EXPECT_FLOAT_EQ(dn, all.front().first);
    }
  }
}

}  // namespace
}  // namespace gilnav
