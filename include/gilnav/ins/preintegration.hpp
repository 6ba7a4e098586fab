// IMU preintegration in ECEF between two keyframes i and j (for the factor graph; plain model code, no
// estimator). Conventions are the INS's: nav_state.hpp (error state ins_idx, R_true = so3_exp(dtheta) R_e_b),
// mechanization.hpp (sensor model, compensate(), the discrete mechanize() this reproduces), earth_model.hpp.
// Only the 15-state core: scale factors are not modelled (taken as zero; a state's s_a, s_g are ignored).
//
// Derivation. Over step k of (t_i, t_j], mechanize() does (E(t) = so3_exp(-w_ie t), W = [w_ie]x, tau_k the
// time from t_i to the start of the step, phi_k and u_b,k the coned / sculled increments):
//   R_k+1 = E(dt_k) R_k so3_exp(phi_k)  =>  R_k = E(tau_k) R_i dR_k, dR_k = prod_m<k so3_exp(phi_m)   (exact)
//   v_k+1 = v_k + (I - dt_k/2 W) R_k u_b,k + (g_k - 2 w_ie x v_mid,k) dt_k,   p_k+1 = p_k + (v_k + v_k+1) dt_k / 2
// With y_k = dR_k u_b,k and (I - dt/2 W) E(tau) = I - c_k W + c2_k W^2 + O(W^3), c_k = tau_k + dt_k / 2,
// c2_k = tau_k^2 / 2 + tau_k dt_k / 2, the rotated increments sum to  R_i dV - W R_i dM + W^2 R_i dM2  with
//   dV = sum y_k,  dM = sum c_k y_k,  dM2 = sum c2_k y_k   (the dropped W^3 term: ~1e-7 m/s after 20 s)
// and the trapezoid turns each into its double integral (dP, dN, dN2: X_k+1 = X_k + D_k dt_k + d_k dt_k / 2).
// Gravity and Coriolis are integrals over the path (T = t_j - t_i, the sum of the records' dt). With
// Q = int (p - p_i) dt = int (t_j - t) v dt and S = int (t_j - t)(p - p_i) dt = int Q dt, both from the
// IMU through dZ = int dP dt, dZN = int dN dt and dZ2 = int dZ dt (trapezoids) and the gravity g_0 at p_i:
//   S = T^3 / 6 v_i + R_i dZ2 + T^4 / 24 g_0
//   Q = T^2 / 2 v_i + R_i dZ - W R_i dZN + T^3 / 6 g_0 - 2 w_ie x S
// (Q enters times 2 w_ie: its own Earth-rotation and Coriolis terms are each ~2e-8 m in 1 s and kept; the
// gravity gradient in Q and everything but the leading terms in S, which only places a gravity point,
// stay below 1e-9 m)
//   int v dt = dp = p_j - p_i        (exact: the Coriolis term of the velocity is -2 w_ie x dp)
//   int int (-2 w_ie x v) dt^2 = -2 w_ie x Q                          (Coriolis of the position)
//   int g(p) dt = T g(p_v), p_v = p_i + Q / T;   int int g(p) dt^2 = T^2 / 2 g(p_p), p_p = p_i + 2 S / T^2
// (both exact to first order in dg/dp). So, with the corrected increments (below):
//   R_j = E(T) R_i dR
//   p_j = p_i + v_i T + R_i dP - W R_i dN + W^2 R_i dN2 + g(p_p) T^2 / 2 - 2 w_ie x Q
//   v_j = v_i + R_i dV - W R_i dM + W^2 R_i dM2 + g(p_v) T - 2 w_ie x (p_j - p_i)
// (explicit: p_j first). The brief's first form, Coriolis and gravity with v_mid = (v_i + v_j) / 2 and
// v_c = (2 v_i + v_j) / 3, assumes a linear velocity: a quadratic fit through v_i, v_j and dp / T of the
// same kind left 1.7e-6 m of Coriolis error in 1 s of the demo drive's S-curve speed changes (jerk).
// Against mechanize() from the true state (test/preintegration_test.cpp), worst over all 1 s windows of the
// simulator's demo drive and of a tumbling synthetic motion at 200 Hz: 3.8e-9 m, 6.9e-11 m/s, 6.6e-15 rad
// (0.1 s: 1.3e-9 m, the rounding unit of an ECEF coordinate).
//
// Bias correction: the increments are integrated with the linearisation biases b_a0, b_g0; for other biases
// b (db = b - b0), to first order
//   dR(b) = dR so3_exp(J_R_bg db_g),  dV(b) = dV + J_V_ba db_a + J_V_bg db_g,  likewise dP, dM, dN, dZ, dZ2
// (the Jacobians are those of the discrete algorithm, coning and sculling included; dM2, dN2, ~1e-9 of dV,
// and dZN, which enters times w_ie^2, are not corrected). When db grows, reintegrate() from the kept records.
//
// Residual (15 rows, [r_theta, r_v, r_p, r_ba, r_bg]), zero at preintegration_predict():
//   r_theta = so3_log( (E(T) R_i dR(b_g,i))' R_j )                                 (body frame at j)
//   r_p = R_i' (p_j - p_j predicted from s_i)                                   (body frame at i)
//   r_v = R_i' (v_j - v_j predicted from s_i and the state p_j - p_i in its Coriolis term)
//   r_ba = b_a,j - a_a b_a,i,  r_bg = b_g,j - a_g b_g,i      (a = exp(-T / T_c) Gauss-Markov, 1 random walk)
// r_v and r_p are the brief's "state minus prediction" rotated into the body frame at i: the rotation is
// exact (zero stays zero) and makes their covariance independent of the state, so covariance() is a
// property of the preintegration alone (the ECEF difference has covariance R_i C R_i').
//
// Covariance: the first-order error of the increments [dphi, dV, dP] (dR_true = dR so3_exp(dphi), dV_true =
// dV + dV_err) and of the bias processes' increments over the interval (b(t) - a(t) b_i), propagated per
// record with the white noises (ARW^2 dt, VRW^2 dt) and the Gauss-Markov / random-walk bias noise, the bias
// drift within the interval feeding the increments:
//   dphi' = dR_k' dphi - Jr(phi_k) (beta_g dt + n_g),   dV' = dV - dR_k [u_b]x dphi - dR_k (beta_a dt + n_a)
//   dP' = dP + dV dt + (the dV step) dt / 2,            beta' = a beta + w
// It is the covariance of the residual at the true states (the noise of dM, dN, ~1e-4 of that of dV, and of
// the coning / sculling terms is left out). Checked against the EKF's ins_transition() Phi / Qd propagated
// from P = 0 over the same records and mapped through J_j.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "gilnav/core/time.hpp"
#include "gilnav/ins/ins_options.hpp"
#include "gilnav/ins/nav_state.hpp"
#include "gilnav/io/imu_file.hpp"

namespace gilnav {

// Continuous noise densities and bias processes (InsNoise's meaning and units; a bias is Gauss-Markov with
// sigma and corr_time, or a random walk with rw when is_random_walk(corr_time)).
struct PreintegrationNoise {
  static PreintegrationNoise from(const InsNoise& n);
  double gyro_arw = 0.0;   // rad/sqrt(s)
  double accel_vrw = 0.0;  // m/s/sqrt(s)
  double gyro_bias_sigma = 0.0, gyro_bias_corr_time = 0.0, gyro_bias_rw = 0.0;     // rad/s, s, rad/s/sqrt(s)
  double accel_bias_sigma = 0.0, accel_bias_corr_time = 0.0, accel_bias_rw = 0.0;  // m/s^2, s, m/s^2/sqrt(s)
};

class ImuPreintegration {
 public:
  using Matrix15 = Eigen::Matrix<double, 15, 15>;

  // capacity: raw records kept for reintegrate() (preallocated; integrate() allocates nothing). Throws Error
  // for capacity 0 or a noise value that is negative or not finite (zero noise makes covariance() singular).
  explicit ImuPreintegration(const PreintegrationNoise& n, std::size_t capacity = 4000);

  // Starts an empty interval at t_i with linearisation biases b_a, b_g. prev_raw: the raw record that ends
  // at t_i (within 1 us), if there is one, for the coning / sculling of the first step as mechanize() does
  // it; it is copied and kept for reintegrate(). Throws Error (nothing changed) for non-finite biases, or a
  // prev_raw that does not end at t_i or is not finite.
  void reset(const GpsTime& t_i, const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g, const ImuRecord* prev_raw = nullptr);

  // Adds a raw record (interval (rec.t - rec.dt, rec.t], starting where the last ended, or at t_i, within
  // 1 us), compensated with the linearisation biases. Throws Error, the state unchanged, before reset(),
  // for dt <= 0 or non-finite, non-finite increments, a gap or overlap, or when capacity records are kept.
  void integrate(const ImuRecord& raw);

  // Integrates the kept records again with new linearisation biases (Error for non-finite ones).
  void reintegrate(const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g);

  std::size_t size() const { return records_.v.size(); }  // records integrated
  const std::vector<ImuRecord>& records() const { return records_.v; }  // the raw records, in order
  std::size_t capacity() const { return capacity_; }
  double dt() const { return T_; }  // sum of the records' dt [s]
  GpsTime t_i() const { return t_i_; }
  GpsTime t_j() const { return t_j_; }
  const Eigen::Vector3d& b_a0() const { return b_a0_; }
  const Eigen::Vector3d& b_g0() const { return b_g0_; }
  const PreintegrationNoise& noise() const { return noise_; }

  // Increments at the linearisation biases (body frame at i).
  const Eigen::Matrix3d& dR() const { return dR_; }
  const Eigen::Vector3d& dV() const { return dV_; }  // m/s
  const Eigen::Vector3d& dP() const { return dP_; }  // m
  const Eigen::Vector3d& dM() const { return dM_; }  // m (first moment of dV in time)
  const Eigen::Vector3d& dN() const { return dN_; }  // m s
  const Eigen::Vector3d& dM2() const { return dM2_; }
  const Eigen::Vector3d& dN2() const { return dN2_; }
  const Eigen::Vector3d& dZ() const { return dZ_; }    // m s, integral of dP over the interval
  const Eigen::Vector3d& dZ2() const { return dZ2_; }  // m s^2, integral of dZ
  const Eigen::Vector3d& dZN() const { return dZN_; }  // m s^2, integral of dN

  // First-order bias corrections for biases b_a, b_g (see above).
  Eigen::Matrix3d dR_corrected(const Eigen::Vector3d& b_g) const;
  Eigen::Vector3d dV_corrected(const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g) const;
  Eigen::Vector3d dP_corrected(const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g) const;
  Eigen::Vector3d dM_corrected(const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g) const;
  Eigen::Vector3d dN_corrected(const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g) const;
  Eigen::Vector3d dZ_corrected(const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g) const;
  Eigen::Vector3d dZ2_corrected(const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g) const;
  const Eigen::Matrix3d& J_R_bg() const { return J_R_bg_; }
  const Eigen::Matrix3d& J_V_ba() const { return J_V_ba_; }
  const Eigen::Matrix3d& J_V_bg() const { return J_V_bg_; }
  const Eigen::Matrix3d& J_P_ba() const { return J_P_ba_; }
  const Eigen::Matrix3d& J_P_bg() const { return J_P_bg_; }
  const Eigen::Matrix3d& J_M_ba() const { return J_M_ba_; }
  const Eigen::Matrix3d& J_M_bg() const { return J_M_bg_; }
  const Eigen::Matrix3d& J_N_ba() const { return J_N_ba_; }
  const Eigen::Matrix3d& J_N_bg() const { return J_N_bg_; }
  const Eigen::Matrix3d& J_Z_ba() const { return J_Z_ba_; }
  const Eigen::Matrix3d& J_Z_bg() const { return J_Z_bg_; }
  const Eigen::Matrix3d& J_Z2_ba() const { return J_Z2_ba_; }
  const Eigen::Matrix3d& J_Z2_bg() const { return J_Z2_bg_; }

  // Covariance of the residual (order [r_theta, r_v, r_p, r_ba, r_bg]).
  const Matrix15& covariance() const { return cov_; }
  // Bias transition factors a over dt() (exp(-dt / T_c), or 1 for a random walk).
  double accel_bias_decay() const;
  double gyro_bias_decay() const;

 private:
  void clear_increments();
  void step(const ImuRecord& raw);  // compensates and integrates one validated record

  // The kept raw records, reserved to the capacity; a copy keeps the reservation (a copied preintegration
  // integrates without allocating too).
  struct Records {
    std::vector<ImuRecord> v;
    Records() = default;
    Records(const Records& o) { *this = o; }
    Records(Records&&) = default;
    Records& operator=(const Records& o) {
      if (this != &o) {
        v.reserve(o.v.capacity());
        v = o.v;
      }
      return *this;
    }
    Records& operator=(Records&&) = default;
  };

  PreintegrationNoise noise_;
  std::size_t capacity_;
  Records records_;  // raw
  bool started_ = false;
  bool has_prev_raw_ = false;
  ImuRecord prev_raw_;
  bool has_prev_comp_ = false;
  ImuRecord prev_comp_;  // the last compensated record (coning / sculling)
  GpsTime t_i_, t_j_;
  double T_ = 0.0;
  Eigen::Vector3d b_a0_ = Eigen::Vector3d::Zero(), b_g0_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d dR_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d dV_, dP_, dM_, dN_, dM2_, dN2_, dZ_, dZ2_, dZN_;
  Eigen::Matrix3d J_R_bg_, J_V_ba_, J_V_bg_, J_P_ba_, J_P_bg_, J_M_ba_, J_M_bg_, J_N_ba_, J_N_bg_, J_Z_ba_, J_Z_bg_, J_Z2_ba_, J_Z2_bg_;
  Matrix15 cov_;
};

// The state at t_j from s_i: the equations above with the increments corrected for s_i's biases, biases
// carried over with their decay (b_j = a b_i: the whole residual is zero there), scale factors copied.
// Throws Error when the preintegration is empty.
NavState preintegration_predict(const ImuPreintegration& pre, const NavState& s_i);

// The residual above; J_i, J_j (either may be null): d r / d(error state of s_i / s_j), ins_idx order,
// for s (+) dx (box_plus). Throws Error when the preintegration is empty.
Eigen::Matrix<double, 15, 1> preintegration_residual(const ImuPreintegration& pre, const NavState& s_i, const NavState& s_j,
                                                     Eigen::Matrix<double, 15, 15>* J_i, Eigen::Matrix<double, 15, 15>* J_j);

}  // namespace gilnav
