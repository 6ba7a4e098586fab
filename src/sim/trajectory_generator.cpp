#include "gilnav/sim/trajectory_generator.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "gilnav/core/error.hpp"

namespace gilnav {

double smooth_step7(double x, int derivative) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return derivative == 0 ? 1.0 : 0.0;
  const double x2 = x * x, x3 = x2 * x, x4 = x3 * x;
  switch (derivative) {
    case 0: return x4 * (35.0 - 84.0 * x + 70.0 * x2 - 20.0 * x3);
    case 1: return 140.0 * x3 * (1.0 - x) * (1.0 - x) * (1.0 - x);
    case 2: return x2 * (420.0 - 1680.0 * x + 2100.0 * x2 - 840.0 * x3);
    case 3: return x * (840.0 - 5040.0 * x + 8400.0 * x2 - 4200.0 * x3);
    default: return 0.0;
  }
}

double smooth_step7_integral(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 0.5 + (x - 1.0);
  const double x5 = x * x * x * x * x;
  return x5 * (7.0 - 14.0 * x + 10.0 * x * x - 2.5 * x * x * x);
}

namespace {

// Derivative jet f, f', f'', f''' of a scalar function of one variable.
struct Jet {
  double d[4] = {0.0, 0.0, 0.0, 0.0};
};
Jet operator+(const Jet& a, const Jet& b) {
  Jet r;
  for (int i = 0; i < 4; ++i) r.d[i] = a.d[i] + b.d[i];
  return r;
}
Jet operator*(const Jet& f, const Jet& g) {
  Jet r;
  r.d[0] = f.d[0] * g.d[0];
  r.d[1] = f.d[1] * g.d[0] + f.d[0] * g.d[1];
  r.d[2] = f.d[2] * g.d[0] + 2.0 * f.d[1] * g.d[1] + f.d[0] * g.d[2];
  r.d[3] = f.d[3] * g.d[0] + 3.0 * f.d[2] * g.d[1] + 3.0 * f.d[1] * g.d[2] + f.d[0] * g.d[3];
  return r;
}
Jet operator*(double k, const Jet& f) {
  Jet r;
  for (int i = 0; i < 4; ++i) r.d[i] = k * f.d[i];
  return r;
}
// F(x(.)) given F and its derivatives at x.d[0] (Faa di Bruno to third order).
Jet compose(const Jet& x, double F0, double F1, double F2, double F3) {
  Jet r;
  r.d[0] = F0;
  r.d[1] = F1 * x.d[1];
  r.d[2] = F2 * x.d[1] * x.d[1] + F1 * x.d[2];
  r.d[3] = F3 * x.d[1] * x.d[1] * x.d[1] + 3.0 * F2 * x.d[1] * x.d[2] + F1 * x.d[3];
  return r;
}
Jet sin_jet(const Jet& x) {
  const double s = std::sin(x.d[0]), c = std::cos(x.d[0]);
  return compose(x, s, c, -s, -c);
}
Jet cos_jet(const Jet& x) {
  const double s = std::sin(x.d[0]), c = std::cos(x.d[0]);
  return compose(x, c, -s, -c, s);
}
// C4 smooth step S9(x) = 126x^5 - 420x^6 + 540x^7 - 315x^8 + 70x^9 (derivatives up to 4 vanish at the
// ends), for the lane changes: their roll follows the lateral acceleration ~ d'', so d'''' must be
// continuous for a continuous angular acceleration.
double smooth_step9(double x, int derivative) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return derivative == 0 ? 1.0 : 0.0;
  double c[10] = {0, 0, 0, 0, 0, 126, -420, 540, -315, 70};
  for (int k = 0; k < derivative; ++k)
    for (int i = 0; i < 9; ++i) c[i] = c[i + 1] * (i + 1), c[i + 1] = 0.0;
  double v = 0.0;
  for (int i = 9; i >= 0; --i) v = v * x + c[i];
  return v;
}
// An S7 (hills) or S9 (lane changes) ramp of height h over [s0, s0 + len], as a jet in s.
Jet ramp_jet(double s, double s0, double len, double h, bool c4) {
  const double x = (s - s0) / len;
  auto S = [&](int k) { return c4 ? smooth_step9(x, k) : smooth_step7(x, k); };
  Jet r;
  r.d[0] = h * S(0);
  r.d[1] = h * S(1) / len;
  r.d[2] = h * S(2) / (len * len);
  r.d[3] = h * S(3) / (len * len * len);
  return r;
}

constexpr double kGlX[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
constexpr double kGlW[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
constexpr double kCellLength = 1.0;  // m, quadrature cell of the centre line
constexpr double kG0 = 9.80665;      // m/s^2, for the coordinated-turn roll
// Peak of S7' (at x = 1/2): a ramp of dv over T has peak acceleration 2.1875 dv / T.
constexpr double kS7PeakSlope = 2.1875;

struct Piece {
  double s0, len, k0, k1, psi0;
};
double piece_psi(const Piece& p, double s) {
  const double ds = s - p.s0;
  return p.psi0 + p.k0 * ds + (p.k1 - p.k0) * p.len * smooth_step7_integral(ds / p.len);
}
// Integral of the unit tangent (east = sin psi, north = cos psi) over [a, b] inside one piece.
Eigen::Vector2d piece_integral(const Piece& p, double a, double b) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  if (b <= a) return sum;
  const double m = 0.5 * (a + b), h = 0.5 * (b - a);
  for (int i = 0; i < 4; ++i)
    for (int sg = -1; sg <= 1; sg += 2) {
      const double psi = piece_psi(p, m + sg * h * kGlX[i]);
      sum += kGlW[i] * Eigen::Vector2d(std::sin(psi), std::cos(psi));
    }
  return h * sum;
}
Eigen::Vector2d piece_integral_cells(const Piece& p, double a, double b) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a) / kCellLength)));
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) sum += piece_integral(p, a + (b - a) * i / n, a + (b - a) * (i + 1) / n);
  return sum;
}

}  // namespace

TrajectoryOptions demo_trajectory_options() {
  TrajectoryOptions o;
  o.waypoints_en_m = {{0.0, 0.0}, {0.0, 160.0}, {200.0, 160.0}, {200.0, 420.0}};
  o.turn_radius_m = 30.0;
  o.turn_transition_m = 15.0;
  o.cruise_speed_m_s = 10.0;
  o.max_accel_m_s2 = 1.5;
  o.start_hold_s = 2.0;
  o.end_hold_s = 2.0;
  o.stops = {{230.0, 5.0}};
  o.lane_changes = {{40.0, 40.0, 3.5}, {420.0, 50.0, -3.5}};
  o.hills = {{340.0, 120.0, 6.0}};
  o.coordinated_turn_fraction = 0.2;
  return o;
}

TrajectoryGenerator::TrajectoryGenerator(const TrajectoryOptions& opt) : opt_(opt) {
  const auto& wp = opt.waypoints_en_m;
  if (wp.size() < 2) throw Error("trajectory: at least two waypoints are needed");
  if (!(opt.turn_radius_m > 0.0) || !(opt.turn_transition_m >= 0.0)) throw Error("trajectory: turn radius must be > 0");
  if (!(opt.cruise_speed_m_s > 0.0) || !(opt.max_accel_m_s2 > 0.0))
    throw Error("trajectory: cruise speed and maximum acceleration must be > 0");
  if (opt.coordinated_turn_fraction < 0.0 || opt.coordinated_turn_fraction > 1.0)
    throw Error("trajectory: coordinated_turn_fraction must be in [0, 1]");
  const size_t nlegs = wp.size() - 1;
  std::vector<double> leg_psi(nlegs), leg_len(nlegs);
  for (size_t i = 0; i < nlegs; ++i) {
    const Eigen::Vector2d d = wp[i + 1] - wp[i];
    leg_len[i] = d.norm();
    if (leg_len[i] < 1e-6) throw Error("trajectory: waypoints " + std::to_string(i) + " and " + std::to_string(i + 1) + " coincide");
    leg_psi[i] = std::atan2(d.x(), d.y());
  }
  // Turns at interior waypoints: curvature pieces and the set-backs before/after the corner.
  struct Turn {
    std::vector<Piece> pieces;  // s0 relative to the turn start, psi0 relative
    double back = 0.0, ahead = 0.0, len = 0.0;
  };
  std::vector<Turn> turns(nlegs > 0 ? nlegs - 1 : 0);
  for (size_t i = 0; i + 1 < nlegs; ++i) {
    const double dpsi = wrap_pi(leg_psi[i + 1] - leg_psi[i]);
    Turn& tn = turns[i];
    if (std::abs(dpsi) < 1e-9) continue;
    if (std::abs(dpsi) > kPi - 0.05) throw Error("trajectory: U-turn at waypoint " + std::to_string(i + 1) + " is not supported");
    const double R = opt.turn_radius_m;
    const double k = (dpsi > 0.0 ? 1.0 : -1.0) / R;
    const double lt = std::min(opt.turn_transition_m, std::abs(dpsi) * R);
    const double larc = std::abs(dpsi) * R - lt;
    double s = 0.0;
    if (lt > 0.0) tn.pieces.push_back({s, lt, 0.0, k, 0.0}), s += lt;
    if (larc > 1e-9) tn.pieces.push_back({s, larc, k, k, 0.0}), s += larc;
    if (lt > 0.0) tn.pieces.push_back({s, lt, k, 0.0, 0.0}), s += lt;
    tn.len = s;
    // End point in a frame along the incoming leg: x along, y to the side of the turn.
    double psi = 0.0;
    Eigen::Vector2d end = Eigen::Vector2d::Zero();  // (east-like = sin, north-like = cos) with psi0 = 0
    for (Piece& p : tn.pieces) {
      p.psi0 = psi;
      end += piece_integral_cells(p, p.s0, p.s0 + p.len);
      psi = piece_psi(p, p.s0 + p.len);
    }
    const double x = end.y(), y = std::abs(end.x()), a = std::abs(dpsi);
    tn.ahead = y / std::sin(a);
    tn.back = x - y * std::cos(a) / std::sin(a);
  }
  // Pieces along the whole route.
  double s = 0.0, psi = leg_psi[0];
  psi_start_ = psi;
  start_en_ = wp[0];
  for (size_t i = 0; i < nlegs; ++i) {
    const double before = i > 0 ? turns[i - 1].ahead : 0.0;
    const double after = i + 1 < nlegs ? turns[i].back : 0.0;
    const double straight = leg_len[i] - before - after;
    if (straight < -1e-9)
      throw Error("trajectory: leg " + std::to_string(i) + " (" + std::to_string(leg_len[i]) +
                  " m) is too short for its turns (needs " + std::to_string(before + after) + " m)");
    if (straight > 1e-9) {
      curv_.push_back({s, straight, 0.0, 0.0, psi});
      s += straight;
    }
    if (i + 1 < nlegs)
      for (const Piece& p : turns[i].pieces) {
        curv_.push_back({s, p.len, p.k0, p.k1, psi});
        psi = piece_psi(Piece{s, p.len, p.k0, p.k1, curv_.back().psi0}, s + p.len);
        s += p.len;
      }
  }
  length_ = s;
  // Quadrature cells.
  Eigen::Vector2d c = start_en_;
  for (size_t ip = 0; ip < curv_.size(); ++ip) {
    const CurvPiece& cp = curv_[ip];
    const Piece p{cp.s0, cp.len, cp.k0, cp.k1, cp.psi0};
    const int n = std::max(1, static_cast<int>(std::ceil(cp.len / kCellLength)));
    for (int i = 0; i < n; ++i) {
      const double a = cp.s0 + cp.len * i / n, b = cp.s0 + cp.len * (i + 1) / n;
      cells_.push_back({a, c, ip});
      c += piece_integral(p, a, b);
    }
  }
  for (const auto& lc : opt.lane_changes)
    if (!(lc.length_m > 0.0)) throw Error("trajectory: lane change length must be > 0");
  for (const auto& hl : opt.hills)
    if (!(hl.length_m > 0.0)) throw Error("trajectory: hill length must be > 0");
  // Speed profile: sections between stops.
  std::vector<TrajectoryOptions::Stop> stops = opt.stops;
  std::sort(stops.begin(), stops.end(), [](const auto& a, const auto& b) { return a.s_m < b.s_m; });
  for (const auto& st : stops) {
    if (!(st.s_m > 0.0 && st.s_m < length_))
      throw Error("trajectory: stop at s = " + std::to_string(st.s_m) + " m is outside the route (0, " + std::to_string(length_) + ") m");
    if (st.duration_s < 0.0) throw Error("trajectory: negative stop duration");
  }
  stops.push_back({length_, opt.end_hold_s});
  double t = 0.0, s_at = 0.0;
  auto add = [&](double dur, double v0, double v1) {
    if (dur <= 0.0) return;
    speed_.push_back({t, dur, s_at, v0, v1});
    t += dur;
    s_at += 0.5 * (v0 + v1) * dur;
  };
  add(std::max(0.0, opt.start_hold_s), 0.0, 0.0);
  double prev = 0.0;
  for (const auto& st : stops) {
    const double d = st.s_m - prev;
    if (d < 1e-6) throw Error("trajectory: two stops at the same place");
    const double a = opt.max_accel_m_s2;
    const double v = std::min(opt.cruise_speed_m_s, std::sqrt(d * a / kS7PeakSlope));
    const double T = kS7PeakSlope * v / a;
    add(T, 0.0, v);
    add((d - v * T) / v, v, v);
    add(T, v, 0.0);
    s_at = st.s_m;  // exact, whatever the rounding
    add(st.duration_s, 0.0, 0.0);
    prev = st.s_m;
  }
  duration_ = t;
  const Geodetic g0{opt.origin_lat_deg * kDegToRad, opt.origin_lon_deg * kDegToRad, opt.origin_h_m};
  origin_ecef_ = ecef_from_geodetic(g0);
  R_ecef_enu0_ = R_enu_ecef(g0.lat, g0.lon).transpose();
}

void TrajectoryGenerator::heading(double s, double out[4]) const {
  auto it = std::upper_bound(curv_.begin(), curv_.end(), s, [](double v, const CurvPiece& p) { return v < p.s0; });
  if (curv_.empty()) {
    out[0] = psi_start_, out[1] = out[2] = out[3] = 0.0;
    return;
  }
  const CurvPiece& cp = it == curv_.begin() ? curv_.front() : *(it - 1);
  const Piece p{cp.s0, cp.len, cp.k0, cp.k1, cp.psi0};
  const double dk = cp.k1 - cp.k0, x = (s - cp.s0) / cp.len;
  out[0] = piece_psi(p, s);
  out[1] = cp.k0 + dk * smooth_step7(x, 0);
  out[2] = dk * smooth_step7(x, 1) / cp.len;
  out[3] = dk * smooth_step7(x, 2) / (cp.len * cp.len);
}

Eigen::Vector2d TrajectoryGenerator::centre(double s) const {
  if (cells_.empty()) return start_en_;
  auto it = std::upper_bound(cells_.begin(), cells_.end(), s, [](double v, const Cell& c) { return v < c.s0; });
  const Cell& c = it == cells_.begin() ? cells_.front() : *(it - 1);
  const CurvPiece& cp = curv_[c.piece];
  const Piece p{cp.s0, cp.len, cp.k0, cp.k1, cp.psi0};
  if (s >= c.s0) return c.c0 + piece_integral(p, c.s0, s);
  return c.c0 - piece_integral(p, s, c.s0);  // before the start: along the first (straight) piece
}

void TrajectoryGenerator::position_s(double s, Eigen::Vector3d P[4]) const {
  double h[4];
  heading(s, h);
  Jet psi;
  for (int i = 0; i < 4; ++i) psi.d[i] = h[i];
  const Jet sp = sin_jet(psi), cp = cos_jet(psi);
  const Eigen::Vector2d c = centre(s);
  Jet ce, cn;  // centre line: derivatives of the position are those of the unit tangent
  ce.d[0] = c.x(), cn.d[0] = c.y();
  for (int i = 1; i < 4; ++i) ce.d[i] = sp.d[i - 1], cn.d[i] = cp.d[i - 1];
  Jet d, u;
  for (const auto& lc : opt_.lane_changes) d = d + ramp_jet(s, lc.s_m, lc.length_m, lc.offset_m, true);
  for (const auto& hl : opt_.hills) u = u + ramp_jet(s, hl.s_m, hl.length_m, hl.rise_m, false);
  // Left normal (east, north) = (-cos psi, sin psi).
  const Jet pe = ce + d * (-1.0 * cp), pn = cn + d * sp;
  for (int i = 0; i < 4; ++i) P[i] = Eigen::Vector3d(pe.d[i], pn.d[i], u.d[i]);
}

void TrajectoryGenerator::speed(double t, double& s, double& v, double& a) const {
  s = v = a = 0.0;
  if (speed_.empty() || t <= 0.0) return;
  auto it = std::upper_bound(speed_.begin(), speed_.end(), t, [](double x, const SpeedPiece& p) { return x < p.t0; });
  const SpeedPiece& p = *(it - 1);
  const double tau = std::min(t - p.t0, p.dur), x = tau / p.dur, dv = p.v1 - p.v0;
  s = p.s0 + p.v0 * tau + dv * p.dur * smooth_step7_integral(x);
  v = p.v0 + dv * smooth_step7(x, 0);
  a = dv * smooth_step7(x, 1) / p.dur;
}

Truth TrajectoryGenerator::sample(double t) const {
  Truth tr;
  tr.t = t;
  tr.time = GpsTime::from_week_tow(opt_.start_week, opt_.start_tow_s) + t;
  double s, sd, sdd;
  speed(t, s, sd, sdd);
  tr.s_m = s;
  Eigen::Vector3d P[4];
  position_s(s, P);
  tr.p_enu0 = P[0];
  tr.v_enu0 = P[1] * sd;
  tr.a_enu0 = P[2] * sd * sd + P[1] * sdd;
  tr.speed_m_s = tr.v_enu0.norm();
  // Attitude from the tangent T = P' (east, north, up) and its derivatives.
  const Eigen::Vector3d& T = P[1];
  const Eigen::Vector3d& T1 = P[2];
  const Eigen::Vector3d& T2 = P[3];
  const double r2 = T.x() * T.x() + T.y() * T.y(), th = std::sqrt(r2);
  const double psi = std::atan2(T.x(), T.y());
  const double num = T.y() * T1.x() - T.x() * T1.y();
  const double num1 = T.y() * T2.x() - T.x() * T2.y();
  const double r2_1 = 2.0 * (T.x() * T1.x() + T.y() * T1.y());
  const double psi_s = num / r2;
  const double psi_ss = (num1 * r2 - num * r2_1) / (r2 * r2);
  const double th_s = 0.5 * r2_1 / th;
  const double theta = std::atan2(T.z(), th);
  const double theta_s = (th * T1.z() - T.z() * th_s) / (r2 + T.z() * T.z());
  const double c = opt_.coordinated_turn_fraction;
  const double g = th * psi_s, g_s = th_s * psi_s + th * psi_ss;
  const double u = sd * sd * g / kG0, u_t = (2.0 * sd * sdd * g + sd * sd * sd * g_s) / kG0;
  const double phi = c * std::atan(u), phi_t = c * u_t / (1.0 + u * u);
  const double psi_t = psi_s * sd, theta_t = theta_s * sd;
  const Eigen::Matrix3d R_n0_b = R_n_b_from_euler(Euler{phi, theta, psi});
  Eigen::Matrix3d R_enu_ned;
  R_enu_ned << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  tr.R_enu0_b = R_enu_ned * R_n0_b;
  const double sf = std::sin(phi), cf = std::cos(phi), st = std::sin(theta), ct = std::cos(theta);
  tr.w_eb_b = Eigen::Vector3d(phi_t - psi_t * st, theta_t * cf + psi_t * sf * ct, -theta_t * sf + psi_t * cf * ct);
  tr.p_ecef = origin_ecef_ + R_ecef_enu0_ * tr.p_enu0;
  tr.v_ecef = R_ecef_enu0_ * tr.v_enu0;
  tr.a_ecef = R_ecef_enu0_ * tr.a_enu0;
  tr.R_e_b = R_ecef_enu0_ * tr.R_enu0_b;
  const Geodetic geo = geodetic_from_ecef(tr.p_ecef);
  tr.R_n_b = R_ned_ecef(geo.lat, geo.lon) * tr.R_e_b;
  tr.euler = euler_from_R_n_b(tr.R_n_b);
  return tr;
}

std::vector<double> TrajectoryGenerator::curvature_joins_s() const {
  std::vector<double> out;
  for (size_t i = 1; i < curv_.size(); ++i) out.push_back(curv_[i].s0);
  return out;
}

std::vector<std::pair<double, double>> TrajectoryGenerator::straight_sections_s() const {
  std::vector<std::pair<double, double>> out;
  for (const CurvPiece& p : curv_) {
    if (p.k0 != 0.0 || p.k1 != 0.0) continue;
    if (!out.empty() && std::abs(out.back().second - p.s0) < 1e-9)
      out.back().second = p.s0 + p.len;
    else
      out.emplace_back(p.s0, p.s0 + p.len);
  }
  return out;
}

double TrajectoryGenerator::road_height_m(double s) const {
  Jet u;
  for (const auto& hl : opt_.hills) u = u + ramp_jet(s, hl.s_m, hl.length_m, hl.rise_m, false);
  return u.d[0];
}

std::vector<Eigen::Vector3d> TrajectoryGenerator::road_centre_line(double step_m) const {
  if (!(step_m > 0.0)) throw Error("trajectory: road_centre_line step must be > 0");
  const int n = std::max(1, static_cast<int>(std::ceil(length_ / step_m - 1e-9)));
  std::vector<Eigen::Vector3d> out;
  out.reserve(n + 1);
  for (int k = 0; k <= n; ++k) {
    const double s = k == n ? length_ : length_ * k / n;
    const Eigen::Vector2d c = centre(s);
    out.emplace_back(c.x(), c.y(), road_height_m(s));
  }
  return out;
}

std::vector<double> TrajectoryGenerator::speed_joins_t() const {
  std::vector<double> out;
  for (size_t i = 1; i < speed_.size(); ++i) out.push_back(speed_[i].t0);
  return out;
}

Trajectory TrajectoryGenerator::truth_table(double rate_hz, double t_begin, double t_end) const {
  if (!(rate_hz > 0.0)) throw Error("trajectory: truth rate must be > 0");
  if (t_end < 0.0) t_end = duration_;
  Trajectory traj;
  traj.source = "simulated truth";
  const long n = static_cast<long>(std::floor((t_end - t_begin) * rate_hz + 1e-9));
  for (long k = 0; k <= n; ++k) {
    const Truth tr = sample(t_begin + static_cast<double>(k) / rate_hz);
    TrajectoryEpoch e;
    e.t = tr.time;
    e.p_ecef = tr.p_ecef;
    e.v_ecef = tr.v_ecef;
    e.attitude = tr.euler;
    traj.epochs.push_back(e);
  }
  return traj;
}

void write_truth_csv(const std::string& path, const TrajectoryGenerator& traj, double rate_hz) {
  write_trajectory_csv(path, traj.truth_table(rate_hz));
}

}  // namespace gilnav
