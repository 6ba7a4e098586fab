#include "gilnav/ins/preintegration.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/ins/earth_model.hpp"

namespace gilnav {
namespace {

using Matrix15 = ImuPreintegration::Matrix15;
using Vector15 = Eigen::Matrix<double, 15, 1>;
using namespace ins_idx;

constexpr double kAdjacentTolerance_s = 1e-6;

bool finite_non_negative(double x) { return std::isfinite(x) && x >= 0.0; }

double decay(double corr_time, double dt) { return is_random_walk(corr_time) ? 1.0 : std::exp(-dt / corr_time); }

// Variance of the bias process' increment b(t + dt) - a b(t), per component.
double bias_step_variance(double sigma, double corr_time, double rw, double dt) {
  if (is_random_walk(corr_time)) return rw * rw * dt;
  const double a = std::exp(-dt / corr_time);
  return sigma * sigma * (1.0 - a * a);
}

std::string tow_text(const GpsTime& t) { return "week " + std::to_string(t.week()) + " tow " + std::to_string(t.tow()); }

// d (a x (a x u)) / d a.
Eigen::Matrix3d d_double_cross(const Eigen::Vector3d& a, const Eigen::Vector3d& u) {
  return a.dot(u) * Eigen::Matrix3d::Identity() + a * u.transpose() - 2.0 * u * a.transpose();
}

// The keyframe terms the prediction and the residual share (header): corrected increments, the path
// integrals Q = int (p - p_i) dt and S = int (t_j - t)(p - p_i) dt, the gravity points and the rotated
// increment sums.
struct Terms {
  double T;
  Eigen::Vector3d dbg;
  Eigen::Matrix3d dR;
  Eigen::Vector3d RdV, RdM, RdM2, RdP, RdN, RdN2, RdZ, RdZ2, RdZN;  // R_i times the increments
  Geodetic geo_0, geo_v, geo_p;                             // at p_i, p_v, p_p
  Eigen::Vector3d g_0, g_v, g_p, Q;
  Eigen::Vector3d U_v, U_p;  // R_i dV - W R_i dM + W^2 R_i dM2, likewise for the position
};
Terms terms(const ImuPreintegration& pre, const NavState& s) {
  Terms t;
  const double T = pre.dt();
  t.T = T;
  const Eigen::Matrix3d& R = s.R_e_b;
  t.dbg = s.b_g - pre.b_g0();
  t.dR = pre.dR_corrected(s.b_g);
  t.RdV = R * pre.dV_corrected(s.b_a, s.b_g);
  t.RdM = R * pre.dM_corrected(s.b_a, s.b_g);
  t.RdM2 = R * pre.dM2();
  t.RdP = R * pre.dP_corrected(s.b_a, s.b_g);
  t.RdN = R * pre.dN_corrected(s.b_a, s.b_g);
  t.RdN2 = R * pre.dN2();
  t.RdZ = R * pre.dZ_corrected(s.b_a, s.b_g);
  t.RdZ2 = R * pre.dZ2_corrected(s.b_a, s.b_g);
  t.geo_0 = geodetic_from_ecef(s.p_ecef);
  t.g_0 = gravity_ecef(t.geo_0);
  t.RdZN = R * pre.dZN();
  const Eigen::Vector3d w = w_ie_ecef();
  const Eigen::Matrix3d W = skew(w);
  const Eigen::Vector3d S = T * T * T / 6.0 * s.v_ecef + t.RdZ2 + T * T * T * T / 24.0 * t.g_0;
  t.Q = 0.5 * T * T * s.v_ecef + t.RdZ - W * t.RdZN + T * T * T / 6.0 * t.g_0 - 2.0 * w.cross(S);
  t.geo_v = geodetic_from_ecef(Eigen::Vector3d(s.p_ecef + t.Q / T));
  t.geo_p = geodetic_from_ecef(Eigen::Vector3d(s.p_ecef + 2.0 / (T * T) * S));
  t.g_v = gravity_ecef(t.geo_v);
  t.g_p = gravity_ecef(t.geo_p);
  t.U_v = t.RdV - W * t.RdM + W * W * t.RdM2;
  t.U_p = t.RdP - W * t.RdN + W * W * t.RdN2;
  return t;
}

void require_nonempty(const ImuPreintegration& pre, const char* what) {
  if (pre.size() == 0 || !(pre.dt() > 0.0))
    throw Error(std::string(what) + ": the IMU preintegration from " + tow_text(pre.t_i()) + " holds no records");
}

}  // namespace

PreintegrationNoise PreintegrationNoise::from(const InsNoise& n) {
  PreintegrationNoise p;
  p.gyro_arw = n.gyro_arw;
  p.accel_vrw = n.accel_vrw;
  p.gyro_bias_sigma = n.gyro_bias_sigma;
  p.gyro_bias_corr_time = n.gyro_bias_corr_time;
  p.gyro_bias_rw = n.gyro_bias_rw;
  p.accel_bias_sigma = n.accel_bias_sigma;
  p.accel_bias_corr_time = n.accel_bias_corr_time;
  p.accel_bias_rw = n.accel_bias_rw;
  return p;
}

ImuPreintegration::ImuPreintegration(const PreintegrationNoise& n, std::size_t capacity) : noise_(n), capacity_(capacity) {
  if (capacity == 0) throw Error("IMU preintegration: capacity of 0 records");
  const double values[] = {n.gyro_arw, n.accel_vrw, n.gyro_bias_sigma, n.gyro_bias_rw, n.accel_bias_sigma, n.accel_bias_rw};
  for (double v : values)
    if (!finite_non_negative(v)) throw Error("IMU preintegration: noise value " + std::to_string(v) + " (must be finite, >= 0)");
  if (std::isnan(n.gyro_bias_corr_time) || std::isnan(n.accel_bias_corr_time))
    throw Error("IMU preintegration: bias correlation time is NaN");
  records_.v.reserve(capacity);
  clear_increments();
}

void ImuPreintegration::clear_increments() {
  T_ = 0.0;
  t_j_ = t_i_;
  has_prev_comp_ = false;
  dR_.setIdentity();
  dV_.setZero();
  dP_.setZero();
  dM_.setZero();
  dN_.setZero();
  dM2_.setZero();
  dN2_.setZero();
  dZ_.setZero();
  dZ2_.setZero();
  dZN_.setZero();
  for (Eigen::Matrix3d* J : {&J_R_bg_, &J_V_ba_, &J_V_bg_, &J_P_ba_, &J_P_bg_, &J_M_ba_, &J_M_bg_, &J_N_ba_, &J_N_bg_, &J_Z_ba_, &J_Z_bg_,
                             &J_Z2_ba_, &J_Z2_bg_})
    J->setZero();
  cov_.setZero();
  if (has_prev_raw_) {
    prev_comp_ = prev_raw_;
    prev_comp_.dtheta_b -= b_g0_ * prev_raw_.dt;
    prev_comp_.dv_b -= b_a0_ * prev_raw_.dt;
    has_prev_comp_ = true;
  }
}

void ImuPreintegration::reset(const GpsTime& t_i, const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g, const ImuRecord* prev_raw) {
  if (!b_a.allFinite() || !b_g.allFinite()) throw Error("IMU preintegration: linearisation biases are not finite");
  const bool use_prev = prev_raw != nullptr;
  if (use_prev) {
    if (!(std::isfinite(prev_raw->dt) && prev_raw->dt > 0.0) || !prev_raw->dtheta_b.allFinite() || !prev_raw->dv_b.allFinite())
      throw Error("IMU preintegration: the record before " + tow_text(t_i) + " has an interval of " + std::to_string(prev_raw->dt) +
                  " s or non-finite increments");
    if (std::abs(prev_raw->t - t_i) > kAdjacentTolerance_s)
      throw Error("IMU preintegration: the record before the interval ends at " + tow_text(prev_raw->t) + ", not at its start " +
                  tow_text(t_i));
  }
  t_i_ = t_i;
  b_a0_ = b_a;
  b_g0_ = b_g;
  has_prev_raw_ = use_prev;
  if (use_prev) prev_raw_ = *prev_raw;
  records_.v.clear();
  started_ = true;
  clear_increments();
}

void ImuPreintegration::integrate(const ImuRecord& raw) {
  if (!started_) throw Error("IMU preintegration: integrate() before reset()");
  if (!(std::isfinite(raw.dt) && raw.dt > 0.0))
    throw Error("IMU preintegration: record at " + tow_text(raw.t) + " has an interval of " + std::to_string(raw.dt) + " s");
  if (!raw.dtheta_b.allFinite() || !raw.dv_b.allFinite())
    throw Error("IMU preintegration: record at " + tow_text(raw.t) + " has non-finite increments");
  const double gap = (raw.t - raw.dt) - t_j_;
  if (std::abs(gap) > kAdjacentTolerance_s)
    throw Error("IMU preintegration: record at " + tow_text(raw.t) + " starts " + std::to_string(gap) +
                " s after the end of the preintegrated interval (" + tow_text(t_j_) + "); records must be contiguous");
  if (records_.v.size() >= capacity_)
    throw Error("IMU preintegration: full (" + std::to_string(capacity_) + " records from " + tow_text(t_i_) + ")");
  records_.v.push_back(raw);
  step(raw);
}

void ImuPreintegration::reintegrate(const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g) {
  if (!b_a.allFinite() || !b_g.allFinite()) throw Error("IMU preintegration: reintegration biases are not finite");
  b_a0_ = b_a;
  b_g0_ = b_g;
  clear_increments();
  for (const ImuRecord& r : records_.v) step(r);
}

void ImuPreintegration::step(const ImuRecord& raw) {
  ImuRecord cur = raw;
  cur.dtheta_b -= b_g0_ * raw.dt;
  cur.dv_b -= b_a0_ * raw.dt;
  const double dt = cur.dt;
  const double tau = T_;

  // Coning and sculling as mechanize() (mechanization.hpp), and their derivatives in the biases.
  double k = 0.0, dt0 = 0.0;
  Eigen::Vector3d a0 = Eigen::Vector3d::Zero(), u0 = Eigen::Vector3d::Zero();
  if (has_prev_comp_ && prev_comp_.dt > 0.0 && std::abs(prev_comp_.t - (raw.t - raw.dt)) <= kAdjacentTolerance_s) {
    dt0 = prev_comp_.dt;
    k = dt * dt / (6.0 * dt0 * (dt0 + dt));
    a0 = prev_comp_.dtheta_b;
    u0 = prev_comp_.dv_b;
  }
  const Eigen::Vector3d& a = cur.dtheta_b;
  const Eigen::Vector3d& u = cur.dv_b;
  const Eigen::Vector3d phi = a + k * a0.cross(a);
  const Eigen::Vector3d u_b = u + 0.5 * a.cross(u) + a.cross(a.cross(u)) / 6.0 + k * (a0.cross(u) + u0.cross(a));
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d A = skew(a), A0 = skew(a0), U = skew(u), U0 = skew(u0);
  const Eigen::Matrix3d dphi_dbg = -dt * I + k * (dt0 * A - dt * A0);
  const Eigen::Matrix3d dub_dba = -dt * (I + 0.5 * A + A * A / 6.0 + k * A0) + k * dt0 * A;
  const Eigen::Matrix3d dub_dbg = dt * (0.5 * U - d_double_cross(a, u) / 6.0 - k * U0) + k * dt0 * U;

  const Eigen::Matrix3d dR_step = so3_exp(phi);
  const Eigen::Matrix3d Jr = so3_right_jacobian(phi);
  const Eigen::Vector3d y = dR_ * u_b;
  const Eigen::Matrix3d dR_Ub = dR_ * skew(u_b);
  const Eigen::Matrix3d dy_ba = dR_ * dub_dba;
  const Eigen::Matrix3d dy_bg = dR_ * dub_dbg - dR_Ub * J_R_bg_;
  const double c = tau + 0.5 * dt, c2 = 0.5 * tau * tau + 0.5 * tau * dt;

  // Covariance, x = [dphi, dV, dP, beta_a, beta_g] (header).
  Matrix15 F = Matrix15::Identity();
  F.block<3, 3>(kAtt, kAtt) = dR_step.transpose();
  F.block<3, 3>(kAtt, kBg) = -dt * Jr;
  F.block<3, 3>(kVel, kAtt) = -dR_Ub;
  F.block<3, 3>(kVel, kBa) = -dt * dR_;
  F.block<3, 3>(kPos, kAtt) = -0.5 * dt * dR_Ub;
  F.block<3, 3>(kPos, kVel) = dt * I;
  F.block<3, 3>(kPos, kBa) = -0.5 * dt * dt * dR_;
  const double a_a = decay(noise_.accel_bias_corr_time, dt), a_g = decay(noise_.gyro_bias_corr_time, dt);
  F.block<3, 3>(kBa, kBa) = a_a * I;
  F.block<3, 3>(kBg, kBg) = a_g * I;
  Matrix15 Q = Matrix15::Zero();
  const double qg = noise_.gyro_arw * noise_.gyro_arw * dt, qa = noise_.accel_vrw * noise_.accel_vrw * dt;
  Q.block<3, 3>(kAtt, kAtt) = qg * Jr * Jr.transpose();
  Q.block<3, 3>(kVel, kVel) = qa * I;
  Q.block<3, 3>(kVel, kPos) = 0.5 * dt * qa * I;
  Q.block<3, 3>(kPos, kVel) = 0.5 * dt * qa * I;
  Q.block<3, 3>(kPos, kPos) = 0.25 * dt * dt * qa * I;
  // The bias noise of the step ramps the bias up within it: the step's increments see half of it.
  Eigen::Matrix<double, 15, 3> B_a = Eigen::Matrix<double, 15, 3>::Zero(), B_g = Eigen::Matrix<double, 15, 3>::Zero();
  B_g.block<3, 3>(kAtt, 0) = -0.5 * dt * Jr;
  B_g.block<3, 3>(kBg, 0) = I;
  B_a.block<3, 3>(kVel, 0) = -0.5 * dt * dR_;
  B_a.block<3, 3>(kPos, 0) = -0.25 * dt * dt * dR_;
  B_a.block<3, 3>(kBa, 0) = I;
  Q.noalias() += bias_step_variance(noise_.accel_bias_sigma, noise_.accel_bias_corr_time, noise_.accel_bias_rw, dt) * B_a * B_a.transpose();
  Q.noalias() += bias_step_variance(noise_.gyro_bias_sigma, noise_.gyro_bias_corr_time, noise_.gyro_bias_rw, dt) * B_g * B_g.transpose();
  const Matrix15 FP = F * cov_;
  cov_.noalias() = FP * F.transpose();
  cov_ += Q;
  cov_ = 0.5 * (cov_ + cov_.transpose()).eval();

  // Increments (the higher integrals first: they take the sums before this step; trapezoids).
  const Eigen::Vector3d ddP = dV_ * dt + 0.5 * dt * y;
  const Eigen::Matrix3d ddP_ba = J_V_ba_ * dt + 0.5 * dt * dy_ba, ddP_bg = J_V_bg_ * dt + 0.5 * dt * dy_bg;
  const Eigen::Vector3d ddZ = (dP_ + 0.5 * ddP) * dt;
  dZN_ += (dN_ + 0.5 * (dM_ * dt + 0.5 * dt * c * y)) * dt;
  const Eigen::Matrix3d ddZ_ba = (J_P_ba_ + 0.5 * ddP_ba) * dt, ddZ_bg = (J_P_bg_ + 0.5 * ddP_bg) * dt;
  dZ2_ += (dZ_ + 0.5 * ddZ) * dt;
  J_Z2_ba_ += (J_Z_ba_ + 0.5 * ddZ_ba) * dt;
  J_Z2_bg_ += (J_Z_bg_ + 0.5 * ddZ_bg) * dt;
  dZ_ += ddZ;
  J_Z_ba_ += ddZ_ba;
  J_Z_bg_ += ddZ_bg;
  dP_ += ddP;
  J_P_ba_ += ddP_ba;
  J_P_bg_ += ddP_bg;
  dN_ += dM_ * dt + 0.5 * dt * c * y;
  J_N_ba_ += J_M_ba_ * dt + 0.5 * dt * c * dy_ba;
  J_N_bg_ += J_M_bg_ * dt + 0.5 * dt * c * dy_bg;
  dN2_ += dM2_ * dt + 0.5 * dt * c2 * y;
  dV_ += y;
  J_V_ba_ += dy_ba;
  J_V_bg_ += dy_bg;
  dM_ += c * y;
  J_M_ba_ += c * dy_ba;
  J_M_bg_ += c * dy_bg;
  dM2_ += c2 * y;
  J_R_bg_ = dR_step.transpose() * J_R_bg_ + Jr * dphi_dbg;
  dR_ = dR_ * dR_step;

  T_ += dt;
  t_j_ = raw.t;
  prev_comp_ = cur;
  has_prev_comp_ = true;
}

Eigen::Matrix3d ImuPreintegration::dR_corrected(const Eigen::Vector3d& b_g) const {
  return dR_ * so3_exp(J_R_bg_ * (b_g - b_g0_));
}
Eigen::Vector3d ImuPreintegration::dV_corrected(const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g) const {
  return dV_ + J_V_ba_ * (b_a - b_a0_) + J_V_bg_ * (b_g - b_g0_);
}
Eigen::Vector3d ImuPreintegration::dP_corrected(const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g) const {
  return dP_ + J_P_ba_ * (b_a - b_a0_) + J_P_bg_ * (b_g - b_g0_);
}
Eigen::Vector3d ImuPreintegration::dM_corrected(const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g) const {
  return dM_ + J_M_ba_ * (b_a - b_a0_) + J_M_bg_ * (b_g - b_g0_);
}
Eigen::Vector3d ImuPreintegration::dN_corrected(const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g) const {
  return dN_ + J_N_ba_ * (b_a - b_a0_) + J_N_bg_ * (b_g - b_g0_);
}
Eigen::Vector3d ImuPreintegration::dZ_corrected(const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g) const {
  return dZ_ + J_Z_ba_ * (b_a - b_a0_) + J_Z_bg_ * (b_g - b_g0_);
}
Eigen::Vector3d ImuPreintegration::dZ2_corrected(const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g) const {
  return dZ2_ + J_Z2_ba_ * (b_a - b_a0_) + J_Z2_bg_ * (b_g - b_g0_);
}
double ImuPreintegration::accel_bias_decay() const { return decay(noise_.accel_bias_corr_time, T_); }
double ImuPreintegration::gyro_bias_decay() const { return decay(noise_.gyro_bias_corr_time, T_); }

NavState preintegration_predict(const ImuPreintegration& pre, const NavState& s_i) {
  require_nonempty(pre, "preintegration_predict");
  const Terms t = terms(pre, s_i);
  const double T = t.T;
  const Eigen::Vector3d w = w_ie_ecef();
  NavState s_j = s_i;
  s_j.t = pre.t_j();
  s_j.R_e_b = so3_exp(-w * T) * s_i.R_e_b * t.dR;
  s_j.p_ecef = s_i.p_ecef + s_i.v_ecef * T + t.U_p + 0.5 * T * T * t.g_p - 2.0 * w.cross(t.Q);
  s_j.v_ecef = s_i.v_ecef + t.U_v + T * t.g_v - 2.0 * w.cross(Eigen::Vector3d(s_j.p_ecef - s_i.p_ecef));
  s_j.b_a = pre.accel_bias_decay() * s_i.b_a;
  s_j.b_g = pre.gyro_bias_decay() * s_i.b_g;
  return s_j;
}

Eigen::Matrix<double, 15, 1> preintegration_residual(const ImuPreintegration& pre, const NavState& s_i, const NavState& s_j,
                                                     Eigen::Matrix<double, 15, 15>* J_i, Eigen::Matrix<double, 15, 15>* J_j) {
  require_nonempty(pre, "preintegration_residual");
  const Terms t = terms(pre, s_i);
  const double T = t.T;
  const Eigen::Vector3d w = w_ie_ecef();
  const Eigen::Matrix3d W = skew(w);
  const Eigen::Matrix3d W2 = W * W;
  const Eigen::Matrix3d& R_i = s_i.R_e_b;
  const Eigen::Matrix3d& R_j = s_j.R_e_b;
  const Eigen::Matrix3d E = so3_exp(-w * T);
  const Eigen::Vector3d &p_i = s_i.p_ecef, &v_i = s_i.v_ecef, &p_j = s_j.p_ecef, &v_j = s_j.v_ecef;

  const Eigen::Vector3d e_v = v_j - v_i - t.U_v - T * t.g_v + 2.0 * w.cross(Eigen::Vector3d(p_j - p_i));
  const Eigen::Vector3d e_p = p_j - p_i - v_i * T - t.U_p - 0.5 * T * T * t.g_p + 2.0 * w.cross(t.Q);
  const Eigen::Matrix3d A = E * R_i * t.dR;
  const Eigen::Vector3d r_theta = so3_log(A.transpose() * R_j);
  const double a_a = pre.accel_bias_decay(), a_g = pre.gyro_bias_decay();

  Vector15 r;
  r.segment<3>(kAtt) = r_theta;
  r.segment<3>(kVel) = R_i.transpose() * e_v;
  r.segment<3>(kPos) = R_i.transpose() * e_p;
  r.segment<3>(kBa) = s_j.b_a - a_a * s_i.b_a;
  r.segment<3>(kBg) = s_j.b_g - a_g * s_i.b_g;
  if (!J_i && !J_j) return r;

  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d Rt = R_i.transpose();
  const Eigen::Matrix3d Jr_inv = so3_right_jacobian(r_theta).inverse();
  if (J_i) {
    const Eigen::Matrix3d G_0 = gravity_gradient_ecef(t.geo_0), G_v = gravity_gradient_ecef(t.geo_v), G_p = gravity_gradient_ecef(t.geo_p);
    // Derivatives of Q, p_v, p_p (Terms) in the state at i; the bias ones through R_i J_Z, R_i J_Z2.
    const double T2 = T * T, T3 = T2 * T, T4 = T3 * T;
    const Eigen::Matrix3d dS_dth = -skew(t.RdZ2), dS_dv = T3 / 6.0 * I, dS_dp = T4 / 24.0 * G_0;
    const Eigen::Matrix3d dQ_dth = -skew(t.RdZ) + W * skew(t.RdZN) - 2.0 * W * dS_dth;
    const Eigen::Matrix3d dQ_dv = 0.5 * T2 * I - 2.0 * W * dS_dv;
    const Eigen::Matrix3d dQ_dp = T3 / 6.0 * G_0 - 2.0 * W * dS_dp;
    const Eigen::Matrix3d dpv_dth = dQ_dth / T, dpv_dv = dQ_dv / T, dpv_dp = I + dQ_dp / T;
    const Eigen::Matrix3d dpp_dth = 2.0 / T2 * dS_dth, dpp_dv = 2.0 / T2 * dS_dv, dpp_dp = I + 2.0 / T2 * dS_dp;
    auto bias_block = [&](const Eigen::Matrix3d& J_main, const Eigen::Matrix3d& J_moment, const Eigen::Matrix3d& J_z,
                          const Eigen::Matrix3d& J_z2, bool velocity) -> Eigen::Matrix3d {
      // d e / d b (ECEF), then rotated; S and Q through R_i J_Z2, R_i J_Z.
      const Eigen::Matrix3d dS_db = R_i * J_z2;
      const Eigen::Matrix3d dQ_db = R_i * J_z - 2.0 * W * dS_db;
      Eigen::Matrix3d d = -(R_i * J_main - W * (R_i * J_moment));
      if (velocity)
        d -= G_v * dQ_db;  // T g(p_v), p_v = p_i + Q / T
      else
        d += -G_p * dS_db + 2.0 * W * dQ_db;  // T^2 / 2 g(p_p), p_p = p_i + 2 S / T^2
      return Rt * d;
    };
    Matrix15& J = *J_i;
    J.setZero();
    J.block<3, 3>(kAtt, kAtt) = -Jr_inv * R_j.transpose() * E;
    J.block<3, 3>(kAtt, kBg) = -Jr_inv * so3_exp(-r_theta) * so3_right_jacobian(pre.J_R_bg() * t.dbg) * pre.J_R_bg();
    J.block<3, 3>(kVel, kAtt) = Rt * (skew(e_v) + skew(t.RdV) - W * skew(t.RdM) + W2 * skew(t.RdM2) - T * G_v * dpv_dth);
    J.block<3, 3>(kVel, kVel) = Rt * (-I - T * G_v * dpv_dv);
    J.block<3, 3>(kVel, kPos) = Rt * (-T * G_v * dpv_dp - 2.0 * W);
    J.block<3, 3>(kVel, kBa) = bias_block(pre.J_V_ba(), pre.J_M_ba(), pre.J_Z_ba(), pre.J_Z2_ba(), true);
    J.block<3, 3>(kVel, kBg) = bias_block(pre.J_V_bg(), pre.J_M_bg(), pre.J_Z_bg(), pre.J_Z2_bg(), true);
    J.block<3, 3>(kPos, kAtt) =
        Rt * (skew(e_p) + skew(t.RdP) - W * skew(t.RdN) + W2 * skew(t.RdN2) - 0.5 * T * T * G_p * dpp_dth + 2.0 * W * dQ_dth);
    J.block<3, 3>(kPos, kVel) = Rt * (-T * I - 0.5 * T * T * G_p * dpp_dv + 2.0 * W * dQ_dv);
    J.block<3, 3>(kPos, kPos) = Rt * (-I - 0.5 * T * T * G_p * dpp_dp + 2.0 * W * dQ_dp);
    J.block<3, 3>(kPos, kBa) = bias_block(pre.J_P_ba(), pre.J_N_ba(), pre.J_Z_ba(), pre.J_Z2_ba(), false);
    J.block<3, 3>(kPos, kBg) = bias_block(pre.J_P_bg(), pre.J_N_bg(), pre.J_Z_bg(), pre.J_Z2_bg(), false);
    J.block<3, 3>(kBa, kBa) = -a_a * I;
    J.block<3, 3>(kBg, kBg) = -a_g * I;
  }
  if (J_j) {
    Matrix15& J = *J_j;
    J.setZero();
    J.block<3, 3>(kAtt, kAtt) = Jr_inv * R_j.transpose();
    J.block<3, 3>(kVel, kVel) = Rt;
    J.block<3, 3>(kVel, kPos) = 2.0 * Rt * W;
    J.block<3, 3>(kPos, kPos) = Rt;
    J.block<3, 3>(kBa, kBa) = I;
    J.block<3, 3>(kBg, kBg) = I;
  }
  return r;
}

}  // namespace gilnav
