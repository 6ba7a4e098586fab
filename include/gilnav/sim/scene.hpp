// Ray-castable urban scene for the simulator (issue 4): axis-aligned boxes (buildings, overpass decks,
// tunnel walls and roof), vertical cylinders (poles, trees) and the ground: a flat plane z = ground_z_m,
// or, when the scene has one, a terrain height field (include/gilnav/sim/terrain.hpp) in its place.
//
// Frame: the route frame "enu0" of include/gilnav/sim/trajectory_generator.hpp (x east, y north, z up,
// metres, origin = the route origin). generate_scene given the road's height profile builds a terrain
// that follows the route's hills (the road surface stays ground_z_m below the vehicle reference point)
// and stands every object on it; without a profile (or on a route without hills) the ground is flat.
//
// Acceleration: a uniform 2D grid over x/y (cell size grid_cell_m); each cell lists the objects whose
// x/y footprint overlaps it; a ray walks the cells in order (Amanatides-Woo DDA) and stops as soon as the
// best hit lies before the exit of the current cell. The ground is tested separately, first (its hit
// bounds the walk).
// A ray whose origin is inside (or on the surface of) a solid does not hit that solid; the ground is the
// solid below its surface.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gilnav/sim/terrain.hpp"

namespace gilnav {

// Vehicle, Pedestrian, Furniture (railings, signs, bins, bollards), Frontage (low shop fronts filling
// the gaps of a dense building line) and Canopy (tree crowns) come from add_street_life (LiDAR only).
enum class SurfaceKind { Ground, Building, Overpass, Tunnel, Pole, Tree, Vehicle, Pedestrian, Furniture, Frontage, Canopy };
std::string to_string(SurfaceKind k);

struct SceneBox {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();  // min corner [m]
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();  // max corner [m]
  SurfaceKind kind = SurfaceKind::Building;
};

struct SceneCylinder {  // vertical, closed on top
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  double radius_m = 0.1;
  double z0_m = 0.0, z1_m = 1.0;  // bottom and top
  SurfaceKind kind = SurfaceKind::Pole;
};

// A box moving at constant speed along a straight stretch of street (a vehicle in its lane, a
// pedestrian on the sidewalk): its footprint centre at time t [s since the drive start] is
// a_m + mod(s0_m + speed_m_s t, L) (b_m - a_m) / L, L = |b_m - a_m| (it leaves the stretch at one end
// and comes back in at the other: a steady flow of copies at constant velocity); its bottom stands on
// the ground under that centre (minus 0.05 m), its top height_m above it.
struct MovingBox {
  Eigen::Vector2d a_m = Eigen::Vector2d::Zero(), b_m = Eigen::Vector2d::UnitX();  // the stretch (E, N)
  Eigen::Vector2d half_size_m = Eigen::Vector2d::Constant(0.5);  // footprint half extents (E, N) [m]
  double height_m = 1.5;
  double s0_m = 0.0;       // position along the stretch at t = 0, in [0, L)
  double speed_m_s = 0.0;  // signed: > 0 from a_m towards b_m
  SurfaceKind kind = SurfaceKind::Vehicle;
  // Keyframed instead (traffic ahead of / behind the ego vehicle) when track_t_s is not empty: the
  // centre interpolated linearly between track_en_m at increasing times track_t_s [s]; absent outside
  // [track_t_s.front(), track_t_s.back()]. a_m, b_m, s0_m and speed_m_s are then unused.
  std::vector<double> track_t_s;
  std::vector<Eigen::Vector2d> track_en_m;
};

struct Hit {
  double range_m = 0.0;                               // distance along the unit direction
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    // enu0 [m]
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();   // unit outward normal of the surface hit
  // kGroundId, box index b, cylinder index c as kCylinderIdBase + c, moving box m as kMovingIdBase + m
  int object_id = -1;
  SurfaceKind kind = SurfaceKind::Ground;
};

class Scene {
 public:
  static constexpr int kGroundId = -1;
  static constexpr int kCylinderIdBase = 1000000;
  static constexpr int kMovingIdBase = 2000000;

  explicit Scene(double ground_z_m = 0.0, double grid_cell_m = 10.0);

  // Adding objects invalidates the grid; cast() then falls back to brute force until build_index().
  int add_box(const SceneBox& b);  // throws Error for an empty/inverted box
  int add_cylinder(const SceneCylinder& c);
  void build_index();
  // The ground becomes this terrain instead of the plane z = ground_z_m (ground_z_m() stays the
  // reference the terrain was built from).
  void set_terrain(Terrain t);

  // First hit along origin + t dir, 1e-9 m < t <= max_range_m (dir need not be unit; it is normalised).
  std::optional<Hit> cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m) const;
  std::optional<Hit> cast_brute_force(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                      double max_range_m) const;
  // Moving boxes are seen only by cast_at (the LiDAR): cast, line_of_sight and the GNSS paths below
  // ignore them.
  int add_moving_box(const MovingBox& m);  // throws Error for a degenerate box or stretch
  // The moving box m at time t_s [s since the drive start]; nullopt when a keyframed one is absent then.
  std::optional<SceneBox> moving_box_at(int m, double t_s) const;
  // Moving boxes whose footprint may come within radius_m of p (E, N) during [t0_s, t1_s].
  std::vector<int> moving_near(const Eigen::Vector2d& p, double radius_m, double t0_s, double t1_s) const;
  // cast() plus the moving boxes listed (indices into moving_boxes(); every one when null) at time t_s.
  std::optional<Hit> cast_at(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m, double t_s,
                             const std::vector<int>* moving = nullptr) const;
  // The same in two steps (the LiDAR places the movers once per column): the listed moving boxes where
  // they are at t_s (absent ones left out), and cast() plus boxes so placed.
  struct PlacedBox {
    int moving_index = 0;
    SceneBox box;
  };
  std::vector<PlacedBox> place_moving(const std::vector<int>& moving, double t_s) const;
  std::optional<Hit> cast_with(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m,
                               const std::vector<PlacedBox>& placed) const;
  // True when the open segment a -> b (minus 1e-6 m at each end) hits nothing.
  bool line_of_sight(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  // Specular reflection of a far source in direction sat_dir (unit, receiver -> satellite) off a vertical
  // box facade (image method): for each facade plane, mirror the receiver, intersect the line from the
  // image towards sat_dir with the facade rectangle; keep the reflection points with both legs
  // (receiver -> point, point -> sky along sat_dir) unobstructed; the shortest extra path wins.
  struct Reflection {
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    int object_id = -1;
    double extra_path_m = 0.0;  // reflected minus direct path length
  };
  std::optional<Reflection> reflection(const Eigen::Vector3d& receiver, const Eigen::Vector3d& sat_dir,
                                       double max_distance_m = 300.0) const;
  // Every such reflection (one per facade at most), shortest extra path first.
  std::vector<Reflection> reflections(const Eigen::Vector3d& receiver, const Eigen::Vector3d& sat_dir,
                                      double max_distance_m = 300.0) const;
  // Single-edge diffraction of a far source in direction sat_dir (unit) whose direct ray is blocked: the
  // edges (4 roof edges, 4 vertical corners) of the first box the direct ray hits; on each the point E
  // of the shortest path receiver -> E -> sky along sat_dir (Keller's law: the path makes equal angles
  // with the edge on both sides; closed form, clamped to the edge's ends); kept when both legs are
  // unobstructed (E nudged 0.1 mm off the box). Empty when the direct ray is free, hits the ground or a
  // cylinder first, or no edge path is clear. extra_path_m = |E - R| - (E - R) . s; along_m =
  // (E - R) . s (d1 of the knife edge); clearance_m = the distance of E from the direct ray (h).
  struct Diffraction {
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    int object_id = -1;
    double extra_path_m = 0.0, along_m = 0.0, clearance_m = 0.0;
  };
  std::vector<Diffraction> diffractions(const Eigen::Vector3d& receiver, const Eigen::Vector3d& sat_dir,
                                        double sky_ray_length_m = 5000.0) const;
  // The lit side of the same knife edges, for a free direct ray: on every box edge, the same shortest
  // path point E, kept when it lies ahead (0 < along_m <= max_along_m), closer than max_clearance_m to
  // the direct ray and in view of the receiver (not behind its own box). Every box is tested (a slab
  // test of the ray against the box grown by max_clearance_m first).
  std::vector<Diffraction> edges_near_ray(const Eigen::Vector3d& receiver, const Eigen::Vector3d& sat_dir,
                                          double max_clearance_m, double max_along_m) const;
  // Distance from p to the nearest surface (ground, box faces, cylinder sides/top) [m] (to the terrain:
  // Terrain::distance).
  double distance_to_surface(const Eigen::Vector3d& p) const;

  double ground_z_m() const { return ground_z_; }
  // Ground height under (x, y): the terrain's, or ground_z_m on the flat plane.
  double ground_height_m(double x, double y) const { return terrain_ ? terrain_->height(x, y) : ground_z_; }
  const Terrain* terrain() const { return terrain_.get(); }
  const std::vector<SceneBox>& boxes() const { return boxes_; }
  const std::vector<SceneCylinder>& cylinders() const { return cylinders_; }
  const std::vector<MovingBox>& moving_boxes() const { return moving_; }
  bool indexed() const { return indexed_; }

 private:
  bool hit_object(int id, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, Hit& h) const;
  bool hit_ground(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, bool brute_force, Hit& h) const;
  double ground_z_, cell_;
  std::shared_ptr<const Terrain> terrain_;  // null: the flat plane (shared: a Scene copies cheaply)
  std::vector<SceneBox> boxes_;
  std::vector<SceneCylinder> cylinders_;
  std::vector<MovingBox> moving_;
  bool indexed_ = false;
  Eigen::Vector2d grid_lo_ = Eigen::Vector2d::Zero();
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<int>> cells_;  // object ids per cell, row-major (ix + nx * iy)
};

// ---- generation (src/sim/scene_generator.cpp, src/sim/street_life.cpp) ----

enum class CityDensity { OpenSky, Suburban, DenseHighRise };

struct SceneOptions {
  CityDensity density = CityDensity::Suburban;
  std::uint64_t seed = 1;
  double ground_z_m = -0.5;         // route z = 0 is the vehicle reference (IMU) height at the start
  double street_width_m = 20.0;     // facade to facade; buildings set back street_width_m / 2
  double building_length_min_m = 10.0, building_length_max_m = 40.0;  // along the street
  double building_depth_min_m = 10.0, building_depth_max_m = 30.0;    // away from the street
  double gap_min_m = 2.0, gap_max_m = 12.0;                           // between buildings
  // Negative: the density preset (open sky 3-8 m with probability 0.15, suburban 6-15 m with 0.8,
  // dense high-rise 30-150 m with 0.95).
  double height_min_m = -1.0, height_max_m = -1.0, building_probability = -1.0;
  // Correlated street depth: the route is cut into pieces of street_segment_length_m of arc length (a
  // street, or a stretch of one); every lot whose centre lies along a piece has its height
  // uniform(height_min_m, height_max_m) multiplied by that piece's factor, drawn once per piece uniform in
  // [street_height_factor_min, street_height_factor_max] (dimensionless) from its own counter-based stream
  // (the lots' draws are unchanged). Both sides of the street share the factor, so deep pieces give
  // blocks of tens of seconds of poor sky instead of scattered ones. 0 = off: every lot independent
  // (the scene, and every dataset, exactly as without this option).
  double street_segment_length_m = 0.0;
  double street_height_factor_min = 1.0, street_height_factor_max = 1.0;
  double pole_spacing_m = 25.0;    // street lights on both sides (0 = none)
  double pole_radius_m = 0.15, pole_height_m = 8.0;
  double tree_probability = 0.3;   // a tree (cylinder, radius 0.3-0.6 m, 4-10 m) between two poles
  double kerb_offset_m = 1.5;      // poles/trees stand this far in from the facade line
  bool tunnel = false;
  double tunnel_s0_m = 0.0, tunnel_s1_m = 0.0;  // route arc length of the tunnel [s0, s1]
  double tunnel_height_m = 6.0, tunnel_wall_m = 1.0;
  bool overpass = false;
  double overpass_s_m = 0.0, overpass_width_m = 12.0, overpass_clearance_m = 6.0, overpass_deck_m = 1.5;
  double grid_cell_m = 10.0;
  // Terrain (only with a road profile, see generate_scene): cell of the height field, its margin around
  // the route, and how far below the lowest ground under its footprint an object's bottom goes.
  double terrain_cell_m = 2.0, terrain_margin_m = 150.0, terrain_footing_m = 0.05;

  // ---- street life (add_street_life below; seen by the LiDAR only, see there) ----
  // Negative values: the density preset, open sky / suburban / dense, given in brackets.
  bool street_life = true;              // false: the LiDAR sees the bare city (as before issue 10)
  double sidewalk_width_m = -1.0;       // facade to kerb [3 / 4 / 5 m], at most 0.35 x half the street
  double lane_width_m = 3.5;            // traffic lanes at 1, 2 lane widths left/right of the centre line
  double ego_clearance_m = 1.5;         // lane and parked vehicles keep this far from the ego's driven path [m]
  double frontage_fill_probability = -1.0;  // a gap >= 2 m in the building line gets a low frontage [0 / 0.4 / 0.95]
  double frontage_height_min_m = 3.0, frontage_height_max_m = 9.0;  // shop fronts, podiums, hoardings
  double frontage_depth_m = 6.0;        // away from the facade line
  double parked_vehicles_per_100m = -1.0;  // per kerb with room for a parking lane [0.5 / 4 / 8]
  double moving_vehicles_per_100m = -1.0;  // per traffic lane, front to front [0.5 / 3 / 12]
  double bus_fraction = -1.0;           // of the vehicles, 12 m long, 3-4.4 m high [0.05 / 0.1 / 0.3]
  double vehicle_speed_min_m_s = 1.0, vehicle_speed_max_m_s = 10.0;  // one speed per lane and leg
  double pedestrians_per_100m = -1.0;   // per sidewalk, walking 0.8-1.6 m/s (a fifth standing) [0.2 / 5 / 25]
  double furniture_per_100m = -1.0;     // bins, kiosks, bollards, cabinets per sidewalk [0.5 / 3 / 8]
  double railing_fraction = -1.0;       // of the kerb length with a 1.1 m pedestrian railing [0 / 0.2 / 0.6]
  double signboards_per_100m = -1.0;    // signs 1-6 m out from the facade, bottom 4.6-12 m up, per side [0 / 0.5 / 8]
  double tree_canopy_radius_m = 2.5;    // crown of each tree (radius 0.6-1 x this; 0 = trunks only)
  double lead_vehicle_probability = -1.0;      // a vehicle ahead in the ego lane, per 15 s [0.1 / 0.4 / 0.8]
  double follower_vehicle_probability = -1.0;  // a vehicle behind in the ego lane, per 15 s [0.1 / 0.4 / 0.8]
};

// Throws Error naming the first bad parameter (e.g. "SceneOptions.street_width_m must be > 0").
void validate(const SceneOptions& opt);
// City along the route centre line (E, N) [m] (at least two points): buildings on both sides of every
// leg (axis-aligned footprints pushed out until no corner is nearer than street_width_m / 2 to the route;
// footprints that would intrude into the street anywhere are dropped), poles/trees, tunnel, overpass.
// Deterministic for a seed on any platform: std::mt19937_64 (fully specified by the standard) with an
// explicit mapping u = (x >> 11) * 2^-53 to [0, 1), no std:: distributions. Tunnel walls/roof on a
// diagonal leg are axis-aligned boxes over <= 2 m pieces (a staircase); on a terrain an axis-aligned leg
// is cut into pieces wherever the road height has changed by 5 cm (a staircase of <= 5 cm steps).
Scene generate_scene(const std::vector<Eigen::Vector2d>& route_en_m, const SceneOptions& opt);
// The same city on a terrain that follows the road: road_centre_enu_m is the centre line (E, N) with the
// road height u (route frame z of the vehicle reference point, 0 at the start) at increasing arc length,
// e.g. TrajectoryGenerator::road_centre_line(). The ground is road_following_terrain(road_centre_enu_m,
// ground_z_m, terrain_cell_m, terrain_margin_m): ground_z_m + u at the nearest centre-line point.
// Every object stands on it: its bottom at the lowest ground under its footprint minus
// terrain_footing_m, its height (building, pole, tree, tunnel, overpass clearance) measured from the
// ground at its centre (tunnel pieces: at the centre line). The random draws are those of the flat
// city, so the same seed gives the same buildings, only standing on the terrain. An empty profile, or
// one without height changes (|u| <= 1e-9 everywhere), gives the flat scene of the first overload.
Scene generate_scene(const std::vector<Eigen::Vector2d>& route_en_m, const SceneOptions& opt,
                     const std::vector<Eigen::Vector3d>& road_centre_enu_m);

// What a real street holds besides its buildings (issue 10), added to a copy of the city for the LiDAR:
// low frontage (Frontage boxes, 3-9 m) filling gaps of the building line (found by casting from the
// facade line: a stretch of >= 2 m without a Building there is a gap), parked vehicles in a kerb lane,
// moving vehicles (cars 3.8-5 x 1.8 x 1.4-1.9 m, buses 12 x 2.5 x 3-4.4 m) in the traffic lanes at
// lane_width_m, 2 lane_width_m each side of the route centre line, pedestrians walking along the
// sidewalks (MovingBox), street furniture, kerb railings, signboards out from the facades, tree crowns.
// Moving objects are MovingBox (cast by Scene::cast_at at each firing time); everything else static.
// Placement: every footprint stays out of the street of every other leg (its distance to the route
// centre line is not below the lateral offset it was placed at) and lane and parked vehicles keep
// ego_clearance_m from driven_path_en_m (the ego vehicle's path, lane changes and corner cuts included),
// so no object ever stands where the ego vehicle drives (pedestrians, furniture and frontage stay on or
// behind the sidewalks, signboards above 4.6 m); nothing but vehicles is placed in the tunnel. Lane
// flows: vehicles one behind the other, one speed per lane and stretch (1-10 m/s, direction by side),
// each a MovingBox wrapping round its stretch (the stretch ends where the ego's path or another street
// comes too near), so they never overlap one another. Deterministic: each kind draws from its own std::mt19937_64 seeded by
// sim_random::mix64(seed ^ a constant per kind), so the city's draws, and a city without street life,
// stay as they were. Not seen by the GNSS (the GNSS visibility is given the city without it): vehicles
// and pedestrians are low, the frontage at most a few storeys; see README "LiDAR realism".
void add_street_life(Scene& scene, const std::vector<Eigen::Vector2d>& route_en_m, const SceneOptions& opt,
                     const std::vector<Eigen::Vector2d>& driven_path_en_m);
// Traffic in the ego vehicle's own lane (keyframed MovingBox): the drive is cut into blocks of 15 s; in
// each a vehicle drives ahead with probability lead_vehicle_probability and one behind with
// follower_vehicle_probability (negative: the preset, open sky / suburban / dense 0.1 / 0.4 / 0.8),
// along the ego's own path at a gap (bumper to bumper, the ego 4.6 m long around its reference point)
// of U(1, 3) m + U(0.8, 1.6) s x the ego's speed: queued close at a stop, further back when driving.
// ego_t_s / ego_en_m: the ego reference point's path at increasing times (e.g. every 0.1 s).
// Deterministic (its own stream, as add_street_life). Nothing when opt.street_life is false.
void add_ego_lane_traffic(Scene& scene, const SceneOptions& opt, const std::vector<double>& ego_t_s,
                          const std::vector<Eigen::Vector2d>& ego_en_m);

}  // namespace gilnav
