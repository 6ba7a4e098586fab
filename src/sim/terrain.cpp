// Terrain height field: bilinear cells, closed-form ray crossing per cell, block skipping (see terrain.hpp).
#include "gilnav/sim/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gilnav/core/error.hpp"

namespace gilnav {
namespace {

constexpr double kTMin = 1e-9;  // crossings closer than this to the origin are ignored (as in Scene)
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr long kBlock = 8;  // cells per block side

long clampl(long v, long lo, long hi) { return std::min(std::max(v, lo), hi); }

// Smallest tau in (0, L] with a + b tau + c tau^2 <= 0, given a > 0; false when none.
bool first_root(double a, double b, double c, double L, double& tau) {
  tau = kInf;
  if (c == 0.0) {
    if (b >= 0.0) return false;
    tau = -a / b;
  } else {
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) return false;
    const double sq = std::sqrt(disc);
    const double q = -0.5 * (b + (b >= 0.0 ? sq : -sq));  // != 0: a > 0 and c != 0
    for (const double r : {q / c, a / q})
      if (r > 0.0 && r < tau) tau = r;
  }
  return tau <= L;
}

}  // namespace

Terrain::Terrain(const Eigen::Vector2d& origin_m, double cell_m, int nx, int ny, std::vector<double> heights_m)
    : origin_(origin_m), cell_(cell_m), nx_(nx), ny_(ny), h_(std::move(heights_m)) {
  if (!(cell_m > 0.0) || !std::isfinite(cell_m)) throw Error("Terrain: cell_m must be > 0");
  inv_cell_ = 1.0 / cell_m;
  if (nx < 2 || ny < 2) throw Error("Terrain: need at least 2 x 2 nodes");
  if (!origin_m.allFinite()) throw Error("Terrain: origin must be finite");
  if (h_.size() != static_cast<size_t>(nx) * static_cast<size_t>(ny))
    throw Error("Terrain: heights_m must hold nx * ny values");
  for (const double v : h_)
    if (!std::isfinite(v)) throw Error("Terrain: heights must be finite");
  hmin_ = *std::min_element(h_.begin(), h_.end());
  hmax_ = *std::max_element(h_.begin(), h_.end());
  nbx_ = static_cast<int>((nx_ - 1 + kBlock - 1) / kBlock);
  nby_ = static_cast<int>((ny_ - 1 + kBlock - 1) / kBlock);
  cell_max_.resize(static_cast<size_t>(nx_ - 1) * (ny_ - 1));
  for (long j = 0; j + 1 < ny_; ++j)
    for (long i = 0; i + 1 < nx_; ++i) cell_max_[i + static_cast<size_t>(nx_ - 1) * j] = patch(i, j).hmax;
  block_max_.assign(static_cast<size_t>(nbx_) * nby_, -kInf);
  for (int bj = 0; bj < nby_; ++bj)
    for (int bi = 0; bi < nbx_; ++bi) {
      double m = -kInf;
      for (long j = bj * kBlock; j <= std::min<long>((bj + 1) * kBlock, ny_ - 1); ++j)
        for (long i = bi * kBlock; i <= std::min<long>((bi + 1) * kBlock, nx_ - 1); ++i)
          m = std::max(m, h_[i + static_cast<size_t>(nx_) * j]);
      block_max_[bi + static_cast<size_t>(nbx_) * bj] = m;
    }
}

Terrain Terrain::sample(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double cell_m,
                        const std::function<double(double, double)>& f) {
  if (!(cell_m > 0.0)) throw Error("Terrain: cell_m must be > 0");
  if (!(hi.x() > lo.x()) || !(hi.y() > lo.y())) throw Error("Terrain::sample: need hi > lo");
  const int nx = std::max(2, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell_m - 1e-9)) + 1);
  const int ny = std::max(2, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell_m - 1e-9)) + 1);
  std::vector<double> h(static_cast<size_t>(nx) * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) h[i + static_cast<size_t>(nx) * j] = f(lo.x() + i * cell_m, lo.y() + j * cell_m);
  return Terrain(lo, cell_m, nx, ny, std::move(h));
}

double Terrain::node(long i, long j) const {
  return h_[clampl(i, 0, nx_ - 1) + static_cast<size_t>(nx_) * clampl(j, 0, ny_ - 1)];
}

Terrain::Patch Terrain::patch(long i, long j) const {
  const double h00 = node(i, j), h10 = node(i + 1, j), h01 = node(i, j + 1), h11 = node(i + 1, j + 1);
  // e exactly 0 where the clamp makes two corners equal (beyond the grid, far from the cell).
  return {h00, h10 - h00, h01 - h00, (h11 - h01) - (h10 - h00), std::max(std::max(h00, h10), std::max(h01, h11))};
}

void Terrain::cell_of(double x, double y, long& i, long& j) const {
  // Beyond the grid the clamped cells -1 and n - 1 are constant across, whatever their local coordinate.
  const double fx = std::clamp((x - origin_.x()) * inv_cell_, -2.0, static_cast<double>(nx_) + 1.0);
  const double fy = std::clamp((y - origin_.y()) * inv_cell_, -2.0, static_cast<double>(ny_) + 1.0);
  i = clampl(static_cast<long>(std::floor(fx)), -1, nx_ - 1);
  j = clampl(static_cast<long>(std::floor(fy)), -1, ny_ - 1);
}

double Terrain::height(double x, double y) const {
  long i, j;
  cell_of(x, y, i, j);
  const Patch P = patch(i, j);
  const double u = (x - origin_.x()) * inv_cell_ - static_cast<double>(i);
  const double v = (y - origin_.y()) * inv_cell_ - static_cast<double>(j);
  return P.h00 + P.p * u + P.q * v + P.e * u * v;
}

Eigen::Vector2d Terrain::gradient(double x, double y) const {
  long i, j;
  cell_of(x, y, i, j);
  const Patch P = patch(i, j);
  const double u = (x - origin_.x()) * inv_cell_ - static_cast<double>(i);
  const double v = (y - origin_.y()) * inv_cell_ - static_cast<double>(j);
  return Eigen::Vector2d(P.p + P.e * v, P.q + P.e * u) * inv_cell_;
}

Eigen::Vector3d Terrain::normal(double x, double y) const {
  const Eigen::Vector2d g = gradient(x, y);
  return Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
}

std::pair<double, double> Terrain::height_range(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const {
  auto coords = [&](int k) {
    std::vector<double> c{lo[k], hi[k]};
    const int n = k == 0 ? nx_ : ny_;
    const double a = (lo[k] - origin_[k]) * inv_cell_, b = (hi[k] - origin_[k]) * inv_cell_;
    for (long i = std::max<long>(0, static_cast<long>(std::ceil(a))); i <= std::min<long>(n - 1, static_cast<long>(std::floor(b))); ++i)
      c.push_back(origin_[k] + i * cell_);
    return c;
  };
  const std::vector<double> xs = coords(0), ys = coords(1);
  double mn = kInf, mx = -kInf;
  for (const double y : ys)
    for (const double x : xs) {
      const double h = height(x, y);
      mn = std::min(mn, h);
      mx = std::max(mx, h);
    }
  return {mn, mx};
}

bool Terrain::ray_bounds(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& inv,
                         double t_max, double& t_lo, double& t_hi, double& t_fin) const {
  if (d.z() > 0.0 && o.z() >= hmax_) return false;  // above everything, going up
  if (!(o.z() > hmax_) && !(o.z() > height(o.x(), o.y()))) return false;  // inside the solid (or on its surface)
  t_lo = 0.0;
  t_hi = t_max;
  // Only the part of the ray between the lowest and the highest node can cross. Below the lowest the
  // ray is surely inside, so the crossing is before it (a little slack for the rounding of t).
  if (d.z() > 0.0) {
    t_hi = std::min(t_hi, (hmax_ - o.z()) * inv.z());
  } else if (d.z() < 0.0) {
    if (o.z() > hmax_) t_lo = (hmax_ - o.z()) * inv.z();
    const double tb = (hmin_ - o.z()) * inv.z();
    t_hi = std::min(t_hi, tb + 1e-9 + 1e-12 * tb);
  }
  if (!(t_hi >= t_lo)) return false;
  // Past t_fin both coordinates are beyond the grid (or constant): the height along the ray is constant.
  t_fin = 0.0;
  for (int k = 0; k < 2; ++k) {
    const double lo = origin_[k], hi = origin_[k] + ((k == 0 ? nx_ : ny_) - 1) * cell_;
    if (d[k] > 0.0) t_fin = std::max(t_fin, (hi - o[k]) * inv[k]);
    if (d[k] < 0.0) t_fin = std::max(t_fin, (lo - o[k]) * inv[k]);
  }
  return true;
}

std::optional<double> Terrain::finish(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, bool found,
                                      double t, double t_hi, double t_fin, double t_lo) const {
  if (!found) {
    // The constant tail: past the grid (or a vertical ray).
    if (!(t_hi > t_fin) || !(d.z() < 0.0)) return std::nullopt;
    const Eigen::Vector3d pf = o + std::max(t_fin, t_lo) * d;
    t = (height(pf.x(), pf.y()) - o.z()) / d.z();
  }
  if (t <= kTMin || t > t_max) return std::nullopt;
  return t;
}

std::optional<TerrainHit> Terrain::with_normal(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                               const std::optional<double>& t) const {
  if (!t) return std::nullopt;
  const Eigen::Vector3d p = o + *t * d;
  return TerrainHit{*t, normal(p.x(), p.y())};
}

bool Terrain::walk_block(long bi, long bj, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                         const Eigen::Vector3d& inv, double t0, double t1, double& t) const {
  const Eigen::Vector3d p = o + t0 * d;
  long i = clampl(static_cast<long>(std::floor((p.x() - origin_.x()) * inv_cell_)), bi * kBlock, bi * kBlock + kBlock - 1);
  long j = clampl(static_cast<long>(std::floor((p.y() - origin_.y()) * inv_cell_)), bj * kBlock, bj * kBlock + kBlock - 1);
  const long sx = d.x() > 0.0 ? 1 : -1, sy = d.y() > 0.0 ? 1 : -1;
  const double dtx = d.x() != 0.0 ? cell_ * std::abs(inv.x()) : kInf;
  const double dty = d.y() != 0.0 ? cell_ * std::abs(inv.y()) : kInf;
  double tnx = d.x() != 0.0 ? (origin_.x() + (i + (sx > 0 ? 1 : 0)) * cell_ - o.x()) * inv.x() : kInf;
  double tny = d.y() != 0.0 ? (origin_.y() + (j + (sy > 0 ? 1 : 0)) * cell_ - o.y()) * inv.y() : kInf;
  const double du = d.x() * inv_cell_, dv = d.y() * inv_cell_;
  double ta = t0;
  while (true) {
    const double tb = std::max(ta, std::min(std::min(tnx, tny), t1));
    const bool inside = i >= 0 && i + 1 < nx_ && j >= 0 && j + 1 < ny_;
    const double cmax = inside ? cell_max_[i + static_cast<size_t>(nx_ - 1) * j] : patch(i, j).hmax;
    if (o.z() + d.z() * (d.z() > 0.0 ? ta : tb) <= cmax) {
      const Patch P = patch(i, j);
      const Eigen::Vector3d q = o + ta * d;
      const double u0 = (q.x() - origin_.x()) * inv_cell_ - static_cast<double>(i);
      const double v0 = (q.y() - origin_.y()) * inv_cell_ - static_cast<double>(j);
      const double a = q.z() - (P.h00 + P.p * u0 + P.q * v0 + P.e * u0 * v0);
      double tau = 0.0;
      if (a <= 0.0 || first_root(a, d.z() - (P.p * du + P.q * dv + P.e * (u0 * dv + v0 * du)), -P.e * du * dv,
                                 tb - ta, tau)) {
        t = ta + (a <= 0.0 ? 0.0 : tau);
        return true;
      }
    }
    if (tb >= t1) return false;
    ta = tb;
    if (tnx < tny) {
      i += sx;
      tnx += dtx;
      if (i < bi * kBlock || i >= bi * kBlock + kBlock) return false;
    } else {
      j += sy;
      tny += dty;
      if (j < bj * kBlock || j >= bj * kBlock + kBlock) return false;
    }
  }
}

std::optional<TerrainHit> Terrain::intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max) const {
  return with_normal(o, d, intersect_range(o, d, t_max));
}

std::optional<double> Terrain::intersect_range(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max) const {
  double t_lo, t_hi, t_fin;
  const Eigen::Vector3d inv = d.cwiseInverse();  // inf where d is 0 (never used there)
  if (!ray_bounds(o, d, inv, t_max, t_lo, t_hi, t_fin)) return std::nullopt;
  const double t_end = std::min(t_hi, t_fin);
  double t = 0.0;
  bool found = false;
  if (t_end >= t_lo) {
    const double B = kBlock * cell_;
    const Eigen::Vector3d p = o + t_lo * d;
    const double inv_b = inv_cell_ / static_cast<double>(kBlock);
    long bi = static_cast<long>(std::floor((p.x() - origin_.x()) * inv_b));
    long bj = static_cast<long>(std::floor((p.y() - origin_.y()) * inv_b));
    const long sx = d.x() > 0.0 ? 1 : -1, sy = d.y() > 0.0 ? 1 : -1;
    const double dtx = d.x() != 0.0 ? B * std::abs(inv.x()) : kInf;
    const double dty = d.y() != 0.0 ? B * std::abs(inv.y()) : kInf;
    double tnx = d.x() != 0.0 ? (origin_.x() + (bi + (sx > 0 ? 1 : 0)) * B - o.x()) * inv.x() : kInf;
    double tny = d.y() != 0.0 ? (origin_.y() + (bj + (sy > 0 ? 1 : 0)) * B - o.y()) * inv.y() : kInf;
    double ta = t_lo;
    while (true) {
      const double tb = std::max(ta, std::min(std::min(tnx, tny), t_end));
      const double bmax = block_max_[clampl(bi, 0, nbx_ - 1) + static_cast<size_t>(nbx_) * clampl(bj, 0, nby_ - 1)];
      if (o.z() + d.z() * (d.z() > 0.0 ? ta : tb) <= bmax && walk_block(bi, bj, o, d, inv, ta, tb, t)) {
        found = true;
        break;
      }
      if (tb >= t_end) break;
      ta = tb;
      if (tnx < tny) {
        bi += sx;
        tnx += dtx;
      } else {
        bj += sy;
        tny += dty;
      }
    }
  }
  return finish(o, d, t_max, found, t, t_hi, t_fin, t_lo);
}

std::optional<TerrainHit> Terrain::intersect_brute_force(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                                         double t_max) const {
  return with_normal(o, d, range_brute_force(o, d, t_max));
}

std::optional<double> Terrain::range_brute_force(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max) const {
  double t_lo, t_hi, t_fin;
  const Eigen::Vector3d inv = d.cwiseInverse();  // inf where d is 0 (never used there)
  if (!ray_bounds(o, d, inv, t_max, t_lo, t_hi, t_fin)) return std::nullopt;
  const double t_end = std::min(t_hi, t_fin);
  double t = 0.0;
  bool found = false;
  if (t_end >= t_lo) {
    std::vector<double> ts{t_lo, t_end};
    for (int k = 0; k < 2; ++k) {
      if (d[k] == 0.0) continue;
      const int n = k == 0 ? nx_ : ny_;
      for (int i = 0; i < n; ++i) {
        const double tl = (origin_[k] + i * cell_ - o[k]) / d[k];
        if (tl > t_lo && tl < t_end) ts.push_back(tl);
      }
    }
    std::sort(ts.begin(), ts.end());
    for (size_t k = 1; k < ts.size() && !found; ++k) {
      const double ta = ts[k - 1], tb = ts[k];
      const Eigen::Vector3d m = o + 0.5 * (ta + tb) * d, q = o + ta * d;
      long i, j;
      cell_of(m.x(), m.y(), i, j);
      const Patch P = patch(i, j);
      const double u0 = (q.x() - origin_.x()) * inv_cell_ - static_cast<double>(i);
      const double v0 = (q.y() - origin_.y()) * inv_cell_ - static_cast<double>(j);
      const double du = d.x() * inv_cell_, dv = d.y() * inv_cell_;
      const double a = q.z() - (P.h00 + P.p * u0 + P.q * v0 + P.e * u0 * v0);
      double tau = 0.0;
      if (a <= 0.0 ||
          first_root(a, d.z() - (P.p * du + P.q * dv + P.e * (u0 * dv + v0 * du)), -P.e * du * dv, tb - ta, tau)) {
        found = true;
        t = ta + (a <= 0.0 ? 0.0 : tau);
      }
    }
  }
  return finish(o, d, t_max, found, t, t_hi, t_fin, t_lo);
}

double Terrain::distance(const Eigen::Vector3d& p) const {
  double best = std::abs(p.z() - height(p.x(), p.y()));
  if (best == 0.0) return 0.0;
  Eigen::Vector2d q = p.head<2>();
  for (int it = 0; it < 6; ++it) {
    const Eigen::Vector3d Q(q.x(), q.y(), height(q.x(), q.y()));
    const Eigen::Vector3d n = normal(q.x(), q.y());
    q = (p - (p - Q).dot(n) * n).head<2>();
    best = std::min(best, (p - Eigen::Vector3d(q.x(), q.y(), height(q.x(), q.y()))).norm());
  }
  return best;
}

// ---- the road-following terrain ----

Terrain road_following_terrain(const std::vector<Eigen::Vector3d>& road, double ground_z_m, double cell_m,
                               double margin_m) {
  if (road.size() < 2) throw Error("road_following_terrain: the centre line needs at least two points");
  if (!(cell_m > 0.0) || !(margin_m >= 0.0)) throw Error("road_following_terrain: need cell_m > 0, margin_m >= 0");
  Eigen::Vector2d lo = road[0].head<2>(), hi = lo;
  for (const auto& p : road) {
    if (!p.allFinite()) throw Error("road_following_terrain: centre line point is not finite");
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  }
  lo.array() -= margin_m + cell_m;
  hi.array() += margin_m + cell_m;
  // Arc length along the centre line, and the line simplified for the nearest-point search: consecutive
  // pieces merged while every point between stays within 1 mm of the merged piece (a straight becomes
  // one piece). A nearest point on a merged piece maps to an arc length by its position along it, and
  // the height comes from the full profile at that arc length.
  const size_t n = road.size();
  std::vector<double> S(n, 0.0);
  for (size_t k = 1; k < n; ++k) S[k] = S[k - 1] + (road[k] - road[k - 1]).head<2>().norm();
  auto off_chord = [&](size_t i0, size_t i1) {
    const Eigen::Vector2d a = road[i0].head<2>(), ab = road[i1].head<2>() - a;
    const double l2 = ab.squaredNorm();
    double worst = 0.0;
    for (size_t k = i0 + 1; k < i1; ++k) {
      const Eigen::Vector2d q = road[k].head<2>();
      const double w = l2 > 0.0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
      worst = std::max(worst, (a + w * ab - q).norm());
    }
    return worst;
  };
  std::vector<size_t> keep{0};
  while (keep.back() + 1 < n) {
    size_t e = keep.back() + 1;
    while (e + 1 < n && off_chord(keep.back(), e + 1) <= 1e-3) ++e;
    keep.push_back(e);
  }
  auto height_at_s = [&](double s) {
    const size_t k = std::min<size_t>(std::max<size_t>(std::upper_bound(S.begin(), S.end(), s) - S.begin(), 1), n - 1);
    const double len = S[k] - S[k - 1];
    const double w = len > 0.0 ? std::clamp((s - S[k - 1]) / len, 0.0, 1.0) : 0.0;
    return road[k - 1].z() + w * (road[k].z() - road[k - 1].z());
  };
  // Nearest piece: for each square bin of bin_m, the candidates are the pieces whose distance to the bin
  // does not exceed the smallest farthest-corner distance of any piece (the nearest piece of any point
  // in the bin is among them; distance to a segment is convex, so its maximum over the bin is at a corner).
  const double bin_m = std::max(20.0, 4.0 * cell_m);
  const int nbx = static_cast<int>(std::ceil((hi.x() - lo.x()) / bin_m)) + 1;
  const int nby = static_cast<int>(std::ceil((hi.y() - lo.y()) / bin_m)) + 1;
  const size_t np = keep.size() - 1;
  auto seg_point = [&](size_t k, const Eigen::Vector2d& q, double& w) {
    const Eigen::Vector2d a = road[keep[k]].head<2>(), ab = road[keep[k + 1]].head<2>() - a;
    const double l2 = ab.squaredNorm();
    w = l2 > 0.0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
    return (a + w * ab - q).norm();
  };
  auto seg_rect = [&](size_t k, const Eigen::Vector2d& rl, const Eigen::Vector2d& rh) {
    const Eigen::Vector2d a = road[keep[k]].head<2>(), d = road[keep[k + 1]].head<2>() - a;
    double t0 = 0.0, t1 = 1.0;  // Liang-Barsky clip: 0 when the piece crosses the bin
    bool in = true;
    for (int c = 0; c < 2 && in; ++c) {
      if (d[c] == 0.0) {
        in = a[c] >= rl[c] && a[c] <= rh[c];
        continue;
      }
      double ta = (rl[c] - a[c]) / d[c], tb = (rh[c] - a[c]) / d[c];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      in = t0 <= t1;
    }
    if (in) return 0.0;
    auto rect_dist = [&](const Eigen::Vector2d& q) { return (rl - q).cwiseMax(q - rh).cwiseMax(0.0).norm(); };
    double best = std::min(rect_dist(a), rect_dist(a + d)), w;
    const Eigen::Vector2d corners[4] = {rl, {rh.x(), rl.y()}, rh, {rl.x(), rh.y()}};
    for (const auto& c : corners) best = std::min(best, seg_point(k, c, w));
    return best;
  };
  // The pieces bucketed by the bins their bounding boxes overlap. A bin's search goes out ring by ring
  // (Chebyshev distance in bins): every piece within R bins of the bin's edge is found after ring R, so
  // once R * bin_m exceeds the bound no farther piece can lower it or be a candidate. Same bound and same
  // candidates (in piece order) as a scan of every piece, without its cost (bins x pieces: a minute for
  // a 2 h drive).
  auto bin_of = [&](double v, double o, int nb) {
    return static_cast<int>(clampl(static_cast<long>(std::floor((v - o) / bin_m)), 0, nb - 1));
  };
  std::vector<std::vector<int>> in_bin(static_cast<size_t>(nbx) * nby);
  for (size_t k = 0; k < np; ++k) {
    const Eigen::Vector2d a = road[keep[k]].head<2>(), b = road[keep[k + 1]].head<2>();
    const Eigen::Vector2d plo = a.cwiseMin(b), phi = a.cwiseMax(b);
    for (int y = bin_of(plo.y(), lo.y(), nby); y <= bin_of(phi.y(), lo.y(), nby); ++y)
      for (int x = bin_of(plo.x(), lo.x(), nbx); x <= bin_of(phi.x(), lo.x(), nbx); ++x)
        in_bin[x + static_cast<size_t>(nbx) * y].push_back(static_cast<int>(k));
  }
  std::vector<std::vector<int>> cand(static_cast<size_t>(nbx) * nby);
  std::vector<double> dmin(np, kInf);
  std::vector<char> seen(np, 0);
  std::vector<int> found;
  for (int by = 0; by < nby; ++by)
    for (int bx = 0; bx < nbx; ++bx) {
      const Eigen::Vector2d rl = lo + bin_m * Eigen::Vector2d(bx, by), rh = rl + Eigen::Vector2d::Constant(bin_m);
      const Eigen::Vector2d corners[4] = {rl, {rh.x(), rl.y()}, rh, {rl.x(), rh.y()}};
      double bound = kInf, w;
      found.clear();
      const int max_ring = std::max(nbx, nby);
      for (int ring = 0; ring <= max_ring; ++ring) {
        if (ring >= 1 && (ring - 1) * bin_m > bound + 1e-9) break;  // nothing farther can matter
        for (int y = by - ring; y <= by + ring; ++y) {
          if (y < 0 || y >= nby) continue;
          const bool edge_row = y == by - ring || y == by + ring;
          for (int x = bx - ring; x <= bx + ring; x += (edge_row || ring == 0) ? 1 : 2 * ring) {
            if (x < 0 || x >= nbx) continue;
            for (const int k : in_bin[x + static_cast<size_t>(nbx) * y]) {
              if (seen[static_cast<size_t>(k)]) continue;
              seen[static_cast<size_t>(k)] = 1;
              found.push_back(k);
              double far = 0.0;
              for (const auto& c : corners) far = std::max(far, seg_point(static_cast<size_t>(k), c, w));
              bound = std::min(bound, far);
              dmin[static_cast<size_t>(k)] = seg_rect(static_cast<size_t>(k), rl, rh);
            }
          }
        }
      }
      std::sort(found.begin(), found.end());
      auto& list = cand[bx + static_cast<size_t>(nbx) * by];
      for (const int k : found) {
        if (dmin[static_cast<size_t>(k)] <= bound + 1e-9) list.push_back(k);
        seen[static_cast<size_t>(k)] = 0;
      }
    }
  auto road_height = [&](double x, double y) {
    const Eigen::Vector2d q(x, y);
    const int bx = static_cast<int>(clampl(static_cast<long>(std::floor((x - lo.x()) / bin_m)), 0, nbx - 1));
    const int by = static_cast<int>(clampl(static_cast<long>(std::floor((y - lo.y()) / bin_m)), 0, nby - 1));
    double best = kInf, s_best = 0.0, w = 0.0;
    for (const int k : cand[bx + static_cast<size_t>(nbx) * by]) {
      const double dk = seg_point(static_cast<size_t>(k), q, w);
      if (dk < best) {
        best = dk;
        s_best = S[keep[k]] + w * (S[keep[k + 1]] - S[keep[k]]);
      }
    }
    return ground_z_m + height_at_s(s_best);
  };
  return Terrain::sample(lo, hi, cell_m, road_height);
}

}  // namespace gilnav
