#include "gilnav/ins/mechanization.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/ins/earth_model.hpp"

namespace gilnav {
namespace {

constexpr double kAdjacentTolerance_s = 1e-6;

bool positive_finite(double x) { return std::isfinite(x) && x > 0.0; }

// Rotation by the angle w_ie * dt about the ECEF z axis, applied as so3_exp(-w_ie dt): the Earth frame
// turns under the body during the interval.
Eigen::Matrix3d earth_turn(double dt) {
  const double a = wgs84::kOmegaE * dt, c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d R;
  R << c, s, 0.0,  //
      -s, c, 0.0,  //
      0.0, 0.0, 1.0;
  return R;
}

}  // namespace

ImuRecord compensate(const ImuRecord& raw, const NavState& s) {
  ImuRecord out = raw;
  out.dtheta_b = (raw.dtheta_b - s.b_g * raw.dt).cwiseQuotient(Eigen::Vector3d::Ones() + s.s_g);
  out.dv_b = (raw.dv_b - s.b_a * raw.dt).cwiseQuotient(Eigen::Vector3d::Ones() + s.s_a);
  return out;
}

void mechanize(NavState& s, const ImuRecord& prev, const ImuRecord& cur) {
  const double dt = cur.dt;
  if (!(std::isfinite(dt) && dt >= 0.0)) throw Error("INS mechanization: IMU interval of " + std::to_string(dt) + " s");
  const GpsTime t0 = cur.t - dt;
  if (std::abs(s.t - t0) > kAdjacentTolerance_s)
    throw Error("INS mechanization: the state is at GPS week " + std::to_string(s.t.week()) + " tow " +
                std::to_string(s.t.tow()) + " but the IMU interval starts at tow " + std::to_string(t0.tow()));
  if (dt == 0.0) {  // an empty part of a split interval
    s.t = cur.t;
    return;
  }

  // Two-sample coning and sculling with the previous interval when it ends where this one starts.
  double k = 0.0;
  if (positive_finite(prev.dt) && std::abs(prev.t - t0) <= kAdjacentTolerance_s) k = dt * dt / (6.0 * prev.dt * (prev.dt + dt));
  const Eigen::Vector3d& a = cur.dtheta_b;
  const Eigen::Vector3d& u = cur.dv_b;
  const Eigen::Vector3d phi = a + k * prev.dtheta_b.cross(a);
  const Eigen::Vector3d u_b = u + 0.5 * a.cross(u) + a.cross(a.cross(u)) / 6.0 + k * (prev.dtheta_b.cross(u) + prev.dv_b.cross(a));

  const Eigen::Vector3d w_ie = w_ie_ecef();
  const Eigen::Vector3d u_e0 = s.R_e_b * u_b;
  const Eigen::Vector3d u_e = u_e0 - 0.5 * dt * w_ie.cross(u_e0);

  const Eigen::Vector3d p_mid = s.p_ecef + 0.5 * dt * s.v_ecef;
  const Eigen::Vector3d g_mid = gravity_ecef(p_mid);
  const Eigen::Vector3d v_mid = s.v_ecef + 0.5 * (u_e + (g_mid - 2.0 * w_ie.cross(s.v_ecef)) * dt);
  const Eigen::Vector3d v_new = s.v_ecef + u_e + (g_mid - 2.0 * w_ie.cross(v_mid)) * dt;

  s.p_ecef += 0.5 * dt * (s.v_ecef + v_new);
  s.v_ecef = v_new;
  s.R_e_b = earth_turn(dt) * s.R_e_b * so3_exp(phi);
  s.t = cur.t;
}

void split_increment(const ImuRecord& rec, GpsTime t_split, ImuRecord* first, ImuRecord* second) {
  if (!positive_finite(rec.dt)) throw Error("split_increment: IMU interval of " + std::to_string(rec.dt) + " s (must be > 0)");
  const double d1 = t_split - (rec.t - rec.dt);
  if (d1 < -kAdjacentTolerance_s || d1 > rec.dt + kAdjacentTolerance_s)
    throw Error("split_increment: tow " + std::to_string(t_split.tow()) + " is outside the IMU interval (" +
                std::to_string((rec.t - rec.dt).tow()) + ", " + std::to_string(rec.t.tow()) + "]");
  const double share = std::min(1.0, std::max(0.0, d1 / rec.dt));
  ImuRecord a = rec, b = rec;
  a.t = d1 < 0.0 ? rec.t - rec.dt : d1 > rec.dt ? rec.t : t_split;
  a.dt = share * rec.dt;
  a.dtheta_b = share * rec.dtheta_b;
  a.dv_b = share * rec.dv_b;
  b.dt = rec.dt - a.dt;
  b.dtheta_b = rec.dtheta_b - a.dtheta_b;
  b.dv_b = rec.dv_b - a.dv_b;
  if (first) *first = a;
  if (second) *second = b;
}

ImuRecord from_rates(GpsTime t, double dt, const Eigen::Vector3d& w_ib_b, const Eigen::Vector3d& f_b) {
  if (!positive_finite(dt)) throw Error("from_rates: IMU interval of " + std::to_string(dt) + " s (must be > 0)");
  ImuRecord r;
  r.t = t;
  r.dt = dt;
  r.dtheta_b = w_ib_b * dt;
  r.dv_b = f_b * dt;
  return r;
}

double horizontal_acceleration(const Eigen::Matrix3d& R_e_b, const Eigen::Vector3d& f_b, const Eigen::Vector3d& p_ecef) {
  const Eigen::Vector3d a_e = R_e_b * f_b + gravity_ecef(p_ecef);
  const Eigen::Vector3d up = p_ecef.normalized();
  return (a_e - a_e.dot(up) * up).norm();
}

}  // namespace gilnav
