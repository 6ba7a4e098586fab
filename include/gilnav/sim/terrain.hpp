// Terrain height field for the simulator's scene (replaces the flat ground plane when a scene has one).
//
// A regular grid of node heights over x/y (route frame enu0, z up, metres): node (i, j) at
// origin + (i, j) * cell_m, 0 <= i < nx, 0 <= j < ny. Inside cell (i, j), with u, v in [0, 1] the local
// coordinates, the surface is the bilinear patch
//   H = h00 + (h10 - h00) u + (h01 - h00) v + (h00 - h10 - h01 + h11) u v.
// Outside the grid the height continues the edge (the lookup clamps x and y into the grid), so the
// surface is defined and continuous everywhere; the solid is everything at or below it.
//
// Ray casting: along a ray u and v are linear in t, so inside a cell z_ray(t) - H(t) is a quadratic in t
// and its first root is solved in closed form (no step size, no missed grazing crossing). The walk visits
// blocks of 8 x 8 cells (Amanatides-Woo), skips a block when the ray stays above the block's highest node
// over it, and walks the cells of the other blocks; the ray's part below the lowest / above the highest
// node of the whole grid is not walked. Where the height along the ray is constant (past the grid, or a
// vertical ray) the crossing is solved directly.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

namespace gilnav {

struct TerrainHit {
  double t = 0.0;                                     // ray parameter (distance when dir is unit)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit upward normal from the bilinear gradient
};

class Terrain {
 public:
  // heights_m row-major, i + nx * j; nx, ny >= 2, cell_m > 0, finite heights. Throws Error otherwise.
  Terrain(const Eigen::Vector2d& origin_m, double cell_m, int nx, int ny, std::vector<double> heights_m);
  // Nodes covering [lo, hi] (the last node at or beyond hi) with heights f(x, y).
  static Terrain sample(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double cell_m,
                        const std::function<double(double, double)>& f);

  double height(double x, double y) const;
  double height(const Eigen::Vector2d& p) const { return height(p.x(), p.y()); }
  // dH/dx, dH/dy of the patch containing (x, y) (on a cell edge: the patch east/north of it).
  Eigen::Vector2d gradient(double x, double y) const;
  Eigen::Vector3d normal(double x, double y) const;  // unit, (-Hx, -Hy, 1) normalised
  // Exact minimum / maximum of the surface over the rectangle [lo, hi] (a bilinear patch takes its
  // extremes over an axis-aligned rectangle at the rectangle's corners: the rectangle corners, its edges'
  // crossings with grid lines and the nodes inside are evaluated).
  std::pair<double, double> height_range(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const;
  double min_height() const { return hmin_; }  // over all nodes (= over the whole surface)
  double max_height() const { return hmax_; }

  // First crossing of the ray origin + t dir (t > 0) into the terrain from above: the smallest t with
  // z(t) <= H(x(t), y(t)). Returned when 1e-9 < t <= t_max. An origin on or below the surface (inside the
  // solid) gives no hit, like the scene's other solids; so does a first crossing within 1e-9 of the origin.
  // The normal is normal(x, y) at the crossing; intersect_range gives the crossing alone (the scene asks
  // for the normal only when the ground is the nearest hit).
  std::optional<TerrainHit> intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max) const;
  std::optional<double> intersect_range(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max) const;
  // Reference for the tests: the same closed-form crossing per cell, but every cell along the ray
  // (grid-line crossings enumerated and sorted), no blocks, no skipping.
  std::optional<TerrainHit> intersect_brute_force(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                                  double t_max) const;
  // Distance from p to the surface: the nearest of the point vertically below/above p and the points
  // reached by projecting p onto the tangent plane repeatedly (converges to the foot point on smooth
  // terrain); always the distance to a point of the surface, never more than |p.z - H(p.x, p.y)|.
  double distance(const Eigen::Vector3d& p) const;

  const Eigen::Vector2d& origin() const { return origin_; }
  double cell_m() const { return cell_; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  const std::vector<double>& heights() const { return h_; }

 private:
  struct Patch {
    double h00, p, q, e, hmax;
  };
  double node(long i, long j) const;
  Patch patch(long i, long j) const;
  void cell_of(double x, double y, long& i, long& j) const;  // clamped to [-1, n - 1]
  // Ray interval that can hold the first crossing; false when none.
  bool ray_bounds(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& inv, double t_max,
                  double& t_lo, double& t_hi, double& t_fin) const;
  std::optional<double> finish(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, bool found,
                               double t, double t_hi, double t_fin, double t_lo) const;
  std::optional<TerrainHit> with_normal(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                        const std::optional<double>& t) const;
  std::optional<double> range_brute_force(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max) const;
  bool walk_block(long bi, long bj, const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& inv,
                  double t0, double t1, double& t) const;

  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  double cell_ = 1.0, inv_cell_ = 1.0;
  int nx_ = 0, ny_ = 0;
  std::vector<double> h_;
  double hmin_ = 0.0, hmax_ = 0.0;
  int nbx_ = 0, nby_ = 0;
  std::vector<double> cell_max_;   // highest corner per cell, i + (nx - 1) * j
  std::vector<double> block_max_;  // highest node per block of kBlock x kBlock cells
};

// A terrain that follows a road: road_centre_enu_m is the road's centre line (E, N) with the road surface
// height u (route frame z of the vehicle reference point; z = 0 at the start) at increasing arc length,
// joined by straight pieces (u linear along each). Each node gets ground_z_m + u at the nearest point of
// that polyline, so the ground under the road is ground_z_m + u(s) and beside it the terrain continues
// the road's height sideways (a plateau per street; where two streets of different heights are equally
// near, the step between them is one cell wide). The grid covers the centre line's bounding box plus
// margin_m; beyond it the edge continues. Throws Error for fewer than two points.
Terrain road_following_terrain(const std::vector<Eigen::Vector3d>& road_centre_enu_m, double ground_z_m,
                               double cell_m = 2.0, double margin_m = 150.0);

}  // namespace gilnav
