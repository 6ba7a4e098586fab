// Strapdown mechanization in ECEF for increment input (GIL paper, after Shin 2005 / Savage 1998).
//
// Continuous model (earth_model.hpp):
//   dR_e_b/dt  = R_e_b [w_ib_b]x - [w_ie]x R_e_b
//   dv_ecef/dt = R_e_b f_b - 2 w_ie x v_ecef + g(p_ecef)        (g: normal gravity with height)
//   dp_ecef/dt = v_ecef
// One step from t - dt to t with the (compensated) increments a = dtheta_b, u = dv_b of (t - dt, t] and
// a0, u0 of the previous interval (length dt0), assuming rates linear in time over both intervals:
//   k = dt^2 / (6 dt0 (dt0 + dt))                       (1/12 for equal intervals)
//   attitude:  phi = a + k a0 x a                        (two-sample coning)
//              R_e_b(t) = so3_exp(-w_ie dt) R_e_b(t - dt) so3_exp(phi)
//   velocity:  u_b = u + 1/2 a x u + 1/6 a x (a x u) + k (a0 x u + u0 x a)
//              (rotation of the increment to third order, and two-sample sculling; the third-order term
//              removes the error of a steady turn: on the simulator's demo drive at 200 Hz it takes the
//              60 s position error from 2.1e-4 m to 5e-7 m)
//              u_e = (I - 1/2 [w_ie dt]x) R_e_b(t - dt) u_b  (Earth rotation over the interval)
//              gravity at the midpoint p + v dt / 2, Coriolis with the midpoint velocity
//              v + (u_e + (g - 2 w_ie x v) dt) / 2:
//              v(t) = v + u_e + (g_mid - 2 w_ie x v_mid) dt
//   position:  p(t) = p + (v + v(t)) dt / 2               (trapezoid)
// The coning/sculling terms need the previous interval to end where the current one starts (within
// 1 us); otherwise (first sample, a gap, or prev = cur) they are left out.
#pragma once

#include <Eigen/Core>

#include "gilnav/core/time.hpp"
#include "gilnav/ins/nav_state.hpp"
#include "gilnav/io/imu_file.hpp"

namespace gilnav {

// The increments with biases and scale factors removed (sensor model in nav_state.hpp):
//   dtheta = (raw.dtheta - b_g dt) / (1 + s_g),  dv = (raw.dv - b_a dt) / (1 + s_a)   (componentwise).
// t and dt are kept.
ImuRecord compensate(const ImuRecord& raw, const NavState& s);

// Advances s from cur.t - cur.dt to cur.t with compensated increments (see above); s.t becomes cur.t.
// prev is the compensated record before cur (pass cur itself for the first sample: no coning/sculling).
// cur.dt = 0 (an empty part of split_increment) only sets s.t. Throws Error (s unchanged) when cur.dt is
// negative or not finite, or s.t is not cur.t - cur.dt within 1 us.
void mechanize(NavState& s, const ImuRecord& prev_compensated, const ImuRecord& cur_compensated);

// Splits rec (interval (rec.t - rec.dt, rec.t]) at t_split into (rec.t - rec.dt, t_split] and
// (t_split, rec.t], sharing the increments linearly in time (constant rates over the interval). Either
// part may have dt = 0 when t_split is on an end. Throws Error when t_split is outside the interval.
// Mechanize the parts in order: mechanize(s, prev, first); mechanize(s, first, second) (the coning
// factor k above accounts for the unequal lengths).
void split_increment(const ImuRecord& rec, GpsTime t_split, ImuRecord* first, ImuRecord* second);

// Rate input (gyro rad/s, accelerometer m/s^2 sampled at t) as the increment of (t - dt, t], with the
// rates taken constant over the interval: dtheta = w dt, dv = f dt. (A rate sample is then read as the
// interval mean; the two-sample coning/sculling of successive records still applies.) Throws Error when
// dt is not positive and finite.
ImuRecord from_rates(GpsTime t, double dt, const Eigen::Vector3d& w_ib_b, const Eigen::Vector3d& f_b);

// Mean rates of a (compensated) record: dtheta / dt and dv / dt, what ins_transition() takes.
inline Eigen::Vector3d mean_rate(const ImuRecord& r) { return r.dtheta_b / r.dt; }
inline Eigen::Vector3d mean_specific_force(const ImuRecord& r) { return r.dv_b / r.dt; }
// The horizontal part of the kinematic acceleration R_e_b f_b + g(p) [m/s^2] (f_b: bias-corrected specific
// force; horizontal: normal to the geocentric up, within 0.2 deg of the ellipsoid normal). The rest
// detectors' deceleration test: a smooth stop is quiet for the IMU but not zero here.
double horizontal_acceleration(const Eigen::Matrix3d& R_e_b, const Eigen::Vector3d& f_b, const Eigen::Vector3d& p_ecef);

}  // namespace gilnav
