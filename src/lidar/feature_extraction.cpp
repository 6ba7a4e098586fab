// LOAM-style edge / plane features per ring (see feature_extraction.hpp).
//
// Curvature of point i of a ring (in firing order, in-window points only), as LIO-SAM defines it:
//   c_i = (sum_{j=-w..w} r_{i+j} - (2w+1) r_i)^2   [m^2],  w = curvature_half_window, r = range,
// so a flat surface gives ~0 and a depth corner or edge a large value. Unselectable points:
// the far side of a depth jump > 0.3 m between neighbours (occluded: the w points up to the jump),
// both sides of an angular gap > 1 deg (missing returns: the window straddles it), and points whose
// range differs from both neighbours by > 2 % (surface nearly parallel to the beam).
#include "gilnav/lidar/feature_extraction.hpp"

#include <algorithm>
#include <cmath>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"

namespace gilnav {

void FeatureOptions::load(Config& cfg) {
  cfg.get("lidar.features.min_range_m", min_range_m, 0.0);
  cfg.get_positive("lidar.features.max_range_m", max_range_m);
  if (max_range_m <= min_range_m)
    throw ConfigError(cfg.origin(), "lidar.features.max_range_m", "must exceed lidar.features.min_range_m");
  cfg.get("lidar.features.curvature_half_window", curvature_half_window, 1, 20);
  cfg.get("lidar.features.sectors_per_ring", sectors_per_ring, 1, 360);
  cfg.get("lidar.features.max_edges_per_sector", max_edges_per_sector, 0, 1000);
  cfg.get("lidar.features.max_planes_per_sector", max_planes_per_sector, 0, 1000);
  cfg.get("lidar.features.edge_curvature_min_m2", edge_curvature_min, 0.0);
  cfg.get("lidar.features.plane_curvature_max_m2", plane_curvature_max, 0.0);
  cfg.get("lidar.features.max_edges", max_edges, 0);
  cfg.get("lidar.features.silhouette_edges", silhouette_edges);
  cfg.get("lidar.features.max_planes", max_planes, 0);
  cfg.get("lidar.features.dense_edges_per_sector", dense_edges_per_sector, 0, 10000);
  cfg.get("lidar.features.dense_voxel_m", dense_voxel_m, 0.0);
}

void FeatureCloud::clear() {
  edges.clear();
  planes.clear();
  edges_dense.clear();
  planes_dense.clear();
  candidates = rejected_occluded = rejected_parallel = 0;
}

namespace {

constexpr double kOcclusionJumpM = 0.3;
constexpr double kParallelRatio = 0.02;
const double kGapCos = std::cos(1.0 * 3.14159265358979323846 / 180.0);

// Keeps `max` of v spread evenly over it (features are in ring order: a plain truncation would keep the
// lowest rings only).
void thin(std::vector<Eigen::Vector3d>& v, int max) {
  const std::size_t n = v.size(), m = static_cast<std::size_t>(std::max(0, max));
  if (n <= m) return;
  for (std::size_t k = 0; k < m; ++k) v[k] = v[k * n / m];
  v.resize(m);
}

struct Scratch {
  std::vector<int> count, start, order;
  std::vector<float> range, curv;
  std::vector<Eigen::Vector3f> xyz;
  std::vector<unsigned char> flag;  // bit 0 occluded/gap, 1 parallel, 2 edge-suppressed, 3 plane-suppressed
  std::vector<int> sorted;
  std::vector<int> pos, cand;  // counting-sort cursors, a sector's edge candidates
  // Open-addressing set of voxel keys (linear probing; cleared per sweep).
  struct VoxelSet {
    std::vector<std::uint64_t> slot;
    std::size_t mask = 0;
    int shift = 54;
    void reset(std::size_t expected) {
      std::size_t cap = 1024;
      shift = 54;
      while (cap < 2 * expected) cap <<= 1, --shift;
      slot.assign(cap, kEmpty);
      mask = cap - 1;
    }
    bool insert(std::uint64_t key) {  // true when new
      // Fibonacci hashing: the product's top bits depend on every bit of the key (its low bits would
      // ignore x, the key's top bits, and put a whole row of voxels on one chain).
      std::size_t h = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift);
      while (slot[h] != kEmpty) {
        if (slot[h] == key) return false;
        h = (h + 1) & mask;
      }
      slot[h] = key;
      return true;
    }
    static constexpr std::uint64_t kEmpty = ~0ull;
  } voxels;
};

std::uint64_t voxel_key(const Eigen::Vector3f& p, float inv) {
  const auto c = [&](float v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv)) + (1 << 20)) & 0x1fffff; };
  return (c(p.x()) << 42) | (c(p.y()) << 21) | c(p.z());
}

}  // namespace

void extract_features(const std::vector<PointXYZIRT>& points, int rings, const FeatureOptions& opt, FeatureCloud* out) {
  out->clear();
  if (points.empty()) return;
  if (rings <= 0)
    for (const auto& p : points) rings = std::max(rings, p.ring + 1);
  thread_local Scratch s;
  const bool dense_planes = opt.dense_voxel_m > 0;
  const float inv_voxel = dense_planes ? static_cast<float>(1.0 / opt.dense_voxel_m) : 0.0f;
  const int w = std::max(1, opt.curvature_half_window);
  const double rmin2 = opt.min_range_m * opt.min_range_m, rmax2 = opt.max_range_m * opt.max_range_m;
  // Bucket the in-window points by ring (counting sort keeps the input order inside a ring).
  s.count.assign(static_cast<std::size_t>(rings) + 1, 0);
  s.order.resize(points.size());
  int kept = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    const double r2 = double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z;
    if (p.ring >= rings || !(r2 >= rmin2 && r2 <= rmax2)) continue;
    ++s.count[p.ring + 1];
    s.order[kept++] = static_cast<int>(i);
  }
  out->candidates = kept;
  s.voxels.reset(static_cast<std::size_t>(kept));
  s.start.assign(s.count.begin(), s.count.end());
  for (int r = 0; r < rings; ++r) s.start[r + 1] += s.start[r];
  s.sorted.resize(static_cast<std::size_t>(kept));
  {
    std::vector<int>& pos = s.pos;
    pos.assign(s.start.begin(), s.start.end() - 1);
    for (int k = 0; k < kept; ++k) s.sorted[pos[points[s.order[k]].ring]++] = s.order[k];
  }
  std::vector<int>& cand = s.cand;
  for (int r = 0; r < rings; ++r) {
    const auto b = s.sorted.begin() + s.start[r], e = s.sorted.begin() + s.start[r + 1];
    const int n = static_cast<int>(e - b);
    if (n < 2 * w + 3) continue;
    auto by_time = [&](int a, int c) { return points[a].time < points[c].time; };
    // A ring holds its points in input order: sorting by (time, index) is the stable sort by time,
    // without stable_sort's temporary buffer.
    if (!std::is_sorted(b, e, by_time))
      std::sort(b, e, [&](int a, int c) { return points[a].time < points[c].time || (points[a].time == points[c].time && a < c); });
    s.range.resize(n);
    s.xyz.resize(n);
    s.curv.assign(n, 0.0f);
    s.flag.assign(n, 0);
    for (int i = 0; i < n; ++i) {
      const auto& p = points[b[i]];
      s.xyz[i] = Eigen::Vector3f(p.x, p.y, p.z);
      s.range[i] = s.xyz[i].norm();
    }
    // The ends of the ring have no full window.
    for (int i = 0; i < w; ++i) s.flag[i] = s.flag[n - 1 - i] = 1;
    for (int i = 0; i + 1 < n; ++i) {
      const float d1 = s.range[i], d2 = s.range[i + 1];
      const float cosang = s.xyz[i].dot(s.xyz[i + 1]) / (d1 * d2);
      if (cosang < kGapCos) {
        for (int j = std::max(0, i - w + 1); j <= std::min(n - 1, i + w); ++j) s.flag[j] |= 1;
      } else if (d1 - d2 > kOcclusionJumpM) {
        for (int j = std::max(0, i - w); j <= i; ++j) s.flag[j] |= 1;
        for (int j = i + 1; j <= std::min(n - 1, i + 1 + w); ++j) s.flag[j] |= 16;  // near side: a silhouette
      } else if (d2 - d1 > kOcclusionJumpM) {
        for (int j = i + 1; j <= std::min(n - 1, i + 1 + w); ++j) s.flag[j] |= 1;
        for (int j = std::max(0, i - w); j <= i; ++j) s.flag[j] |= 16;
      }
    }
    for (int i = 1; i + 1 < n; ++i) {
      const float lim = static_cast<float>(kParallelRatio) * s.range[i];
      if (std::fabs(s.range[i - 1] - s.range[i]) > lim && std::fabs(s.range[i + 1] - s.range[i]) > lim) s.flag[i] |= 2;
    }
    // Curvature by a sliding window sum.
    double sum = 0.0;
    for (int j = 0; j < 2 * w + 1; ++j) sum += s.range[j];
    for (int i = w; i < n - w; ++i) {
      if (i > w) sum += s.range[i + w] - s.range[i - w - 1];
      const double d = sum - (2 * w + 1) * double(s.range[i]);
      s.curv[i] = static_cast<float>(d * d);
    }
    for (int i = 0; i < n; ++i) {
      if (s.flag[i] & 1)
        ++out->rejected_occluded;
      else if (s.flag[i] & 2)
        ++out->rejected_parallel;
    }
    const int sectors = std::max(1, opt.sectors_per_ring);
    const int span = n - 2 * w;
    for (int sec = 0; sec < sectors; ++sec) {
      const int sb = w + span * sec / sectors, se = w + span * (sec + 1) / sectors;
      if (se <= sb) continue;
      // Edges: the sharpest candidates above the threshold, suppressing the window around each.
      cand.clear();
      for (int i = sb; i < se; ++i)
        if (!(s.flag[i] & 3) && (opt.silhouette_edges || !(s.flag[i] & 16)) && s.curv[i] > opt.edge_curvature_min) cand.push_back(i);
      std::sort(cand.begin(), cand.end(), [&](int a, int c) { return s.curv[a] > s.curv[c] || (s.curv[a] == s.curv[c] && a < c); });
      const int n_dense = std::min<int>(static_cast<int>(cand.size()), opt.dense_edges_per_sector);
      for (int k = 0; k < n_dense; ++k) out->edges_dense.push_back(s.xyz[cand[k]].cast<double>());
      int taken = 0;
      for (int i : cand) {
        if (taken >= opt.max_edges_per_sector) break;
        if (s.flag[i] & 4) continue;
        out->edges.push_back(s.xyz[i].cast<double>());
        ++taken;
        for (int j = std::max(0, i - w); j <= std::min(n - 1, i + w); ++j) s.flag[j] |= 4;
      }
      // Planes: the flattest candidate of each of max_planes_per_sector equal parts of the sector (spread
      // along it without a sort; the edges' windows excluded); the dense set every flat candidate, one
      // per voxel.
      const int parts = std::max(0, opt.max_planes_per_sector);
      for (int part = 0; part < parts; ++part) {
        const int pb = sb + (se - sb) * part / parts, pe = sb + (se - sb) * (part + 1) / parts;
        int best = -1;
        for (int i = pb; i < pe; ++i)
          if (!(s.flag[i] & 7) && s.curv[i] < opt.plane_curvature_max && (best < 0 || s.curv[i] < s.curv[best])) best = i;
        if (best >= 0) out->planes.push_back(s.xyz[best].cast<double>());
      }
      if (dense_planes)
        for (int i = sb; i < se; ++i)
          if (!(s.flag[i] & 3) && s.curv[i] < opt.plane_curvature_max && s.voxels.insert(voxel_key(s.xyz[i], inv_voxel)))
            out->planes_dense.push_back(s.xyz[i].cast<double>());
    }
  }
  thin(out->edges, opt.max_edges);
  thin(out->planes, opt.max_planes);
}

}  // namespace gilnav
