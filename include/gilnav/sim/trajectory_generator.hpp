// Vehicle trajectory synthesis for the simulator: a smooth drive along a route of waypoints, sampled
// analytically at any time, continuous to the third derivative of position (so an IMU derived from it,
// and the angular rate, are continuous).
//
// Geometry (all in the route frame "enu0": east-north-up at the origin, a fixed tangent plane):
//   * waypoints (E, N) joined by straight legs; at each interior waypoint the heading change is made by a
//     symmetric curvature profile: curvature rises from 0 to 1/turn_radius over turn_transition_m with a
//     C3 smooth step S7(x) = 35x^4 - 84x^5 + 70x^6 - 20x^7, holds, and falls back the same way (a
//     clothoid-like transition, curvature and its first three derivatives continuous). The centre line
//     starts on the first waypoint along the first leg and ends on the last leg; it is tangent to the legs
//     and misses the corner itself (by the turn's set-back). The centre line arc length s [m] (horizontal)
//     parameterises the route.
//   * lane changes: lateral offset d(s) to the left of the centre line, sum of C4 ramps S9 (smoother than S7
//     because the coordinated-turn roll follows d'', and its angular acceleration d'''');
//   * hills: height above the origin u(s), sum of S7 ramps.
//   Position p_enu0(s) = C(s) + d(s) n_left(s) + u(s) e_up, with C(s) the integral of the unit tangent
//   (Gauss-Legendre quadrature over cells aligned with the curvature pieces: machine precision).
// Speed profile (of s): rest for start_hold_s, S7 ramps between speeds (peak acceleration max_accel),
//   cruise, full stops at the given arc lengths (rest for the given time), a final stop at the end of the
//   route and rest for end_hold_s; before t = 0 and after the end the vehicle stands still.
// Attitude of the FRD body: heading along the route tangent (= along the velocity whenever moving,
//   defined at rest too), pitch from the 3D tangent (the grade), roll = coordinated_turn_fraction *
//   atan(lateral acceleration / g0) (0 = flat, 1 = fully coordinated like an aircraft).
// Times: t [s] since the start of the drive; GPS time = start_time + t.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/core/time.hpp"
#include "gilnav/io/trajectory.hpp"

namespace gilnav {

struct TrajectoryOptions {
  double origin_lat_deg = 22.3;  // route frame origin (WGS84)
  double origin_lon_deg = 114.18;
  double origin_h_m = 10.0;
  int start_week = 2200;  // GPS time of t = 0
  double start_tow_s = 345600.0;
  std::vector<Eigen::Vector2d> waypoints_en_m;  // (east, north) in the route frame; at least two
  double turn_radius_m = 25.0;
  double turn_transition_m = 15.0;  // length of each curvature ramp (shortened for small turns)
  double cruise_speed_m_s = 10.0;
  double max_accel_m_s2 = 1.5;  // peak |acceleration| along the route in the speed ramps
  double start_hold_s = 2.0;
  double end_hold_s = 2.0;
  struct Stop {
    double s_m = 0.0;  // arc length of the stop
    double duration_s = 0.0;
  };
  struct LaneChange {
    double s_m = 0.0;  // where the change starts
    double length_m = 40.0;
    double offset_m = 3.5;  // positive to the left
  };
  struct Hill {
    double s_m = 0.0;  // where the ramp starts
    double length_m = 100.0;
    double rise_m = 5.0;  // negative goes down
  };
  std::vector<Stop> stops;
  std::vector<LaneChange> lane_changes;
  std::vector<Hill> hills;
  double coordinated_turn_fraction = 0.0;  // 0..1
};

// A city-block demo drive (about 90 s): a right turn, a lane change, a stop, a left turn over a hill.
TrajectoryOptions demo_trajectory_options();

// Truth at one instant.
struct Truth {
  double t = 0.0;  // s since the start of the drive
  GpsTime time;
  double s_m = 0.0;          // centre-line arc length
  double speed_m_s = 0.0;    // |v|
  Eigen::Vector3d p_enu0 = Eigen::Vector3d::Zero();  // route frame [m]
  Eigen::Vector3d v_enu0 = Eigen::Vector3d::Zero();  // [m/s]
  Eigen::Vector3d a_enu0 = Eigen::Vector3d::Zero();  // [m/s^2]
  Eigen::Vector3d p_ecef = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ecef = Eigen::Vector3d::Zero();  // d p_ecef / dt in the rotating ECEF frame
  Eigen::Vector3d a_ecef = Eigen::Vector3d::Zero();  // d2 p_ecef / dt2 in the rotating ECEF frame
  Eigen::Matrix3d R_enu0_b = Eigen::Matrix3d::Identity();  // body FRD -> route frame
  Eigen::Matrix3d R_e_b = Eigen::Matrix3d::Identity();     // body FRD -> ECEF
  Eigen::Matrix3d R_n_b = Eigen::Matrix3d::Identity();     // body FRD -> local NED at p_ecef
  Euler euler;                                             // R_n_b as roll/pitch/heading (local NED)
  Eigen::Vector3d w_eb_b = Eigen::Vector3d::Zero();        // body w.r.t. ECEF (= w.r.t. enu0), in body [rad/s]
};

class TrajectoryGenerator {
 public:
  // Throws Error for an unusable route (fewer than two waypoints, legs too short for the turns, a stop
  // beyond the route, a U-turn, non-positive speed/acceleration).
  explicit TrajectoryGenerator(const TrajectoryOptions& opt);

  Truth sample(double t) const;
  double duration_s() const { return duration_; }  // time of the end of the final rest
  double route_length_m() const { return length_; }
  const TrajectoryOptions& options() const { return opt_; }
  const Eigen::Vector3d& origin_ecef() const { return origin_ecef_; }
  const Eigen::Matrix3d& R_ecef_enu0() const { return R_ecef_enu0_; }
  // Arc lengths where curvature pieces join (straights, ramps, arcs) and times where speed pieces join.
  std::vector<double> curvature_joins_s() const;
  std::vector<double> speed_joins_t() const;
  // Straight sections of the centre line (zero curvature) as [s0, s1] arc-length intervals, in order.
  std::vector<std::pair<double, double>> straight_sections_s() const;
  // The road: centre line (E, N) at arc length s (s in [0, route_length_m()]; outside, the end pieces
  // continue), the hill profile u(s) (route frame z of the reference point; lane changes move the vehicle
  // sideways, never up), and both sampled every step_m from s = 0 to the route length inclusive as
  // (E, N, u), the road profile generate_scene builds its terrain from.
  Eigen::Vector2d centre_en_m(double s) const { return centre(s); }
  double road_height_m(double s) const;
  std::vector<Eigen::Vector3d> road_centre_line(double step_m = 1.0) const;

  // Truth table at rate_hz from t_begin to t_end inclusive (defaults: the whole drive), with ECEF
  // position, velocity and roll/pitch/heading (local NED), for write_trajectory_csv.
  Trajectory truth_table(double rate_hz = 200.0, double t_begin = 0.0, double t_end = -1.0) const;

 private:
  struct CurvPiece {  // kappa goes from k0 to k1 over [s0, s0 + len] with S7 (constant when k0 == k1)
    double s0, len, k0, k1, psi0;
  };
  struct SpeedPiece {  // speed goes from v0 to v1 over [t0, t0 + dur] with S7
    double t0, dur, s0, v0, v1;
  };
  struct Cell {
    double s0;
    Eigen::Vector2d c0;  // centre line (E, N) at s0
    size_t piece;        // index into curv_
  };
  // Heading psi (from north, clockwise) and its derivatives d/ds up to 3.
  void heading(double s, double out[4]) const;
  Eigen::Vector2d centre(double s) const;
  void speed(double t, double& s, double& v, double& a) const;
  // Position in enu0 and its derivatives w.r.t. s up to the third: P[k] = d^k p / ds^k.
  void position_s(double s, Eigen::Vector3d P[4]) const;

  TrajectoryOptions opt_;
  std::vector<CurvPiece> curv_;
  std::vector<SpeedPiece> speed_;
  std::vector<Cell> cells_;
  double length_ = 0.0, duration_ = 0.0, psi_start_ = 0.0;
  Eigen::Vector2d start_en_ = Eigen::Vector2d::Zero();
  Eigen::Vector3d origin_ecef_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_ecef_enu0_ = Eigen::Matrix3d::Identity();
};

// Writes the truth table (truth_table(rate_hz)) as the project's trajectory CSV
// (include/gilnav/io/trajectory.hpp: week, tow, ECEF position, velocity, roll/pitch/heading w.r.t. local NED).
void write_truth_csv(const std::string& path, const TrajectoryGenerator& traj, double rate_hz = 200.0);

// C3 smooth step S7 on [0, 1] (0 below, 1 above) and its derivatives; the integral from 0 to x.
double smooth_step7(double x, int derivative = 0);
double smooth_step7_integral(double x);

}  // namespace gilnav
