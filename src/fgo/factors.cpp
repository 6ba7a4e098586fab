#include "factors.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "gilnav/core/rotation.hpp"
#include "gilnav/ins/ins_measurements.hpp"

namespace gilnav::fgo {
namespace {

// Upper-triangular L with L' L = cov^-1 (whitening r -> L r).
template <int N>
Eigen::Matrix<double, N, N> sqrt_information(const Eigen::Matrix<double, N, N>& cov) {
  const Eigen::Matrix<double, N, N> info = cov.inverse();
  const Eigen::Matrix<double, N, N> sym = 0.5 * (info + info.transpose());
  Eigen::LLT<Eigen::Matrix<double, N, N>> llt(sym);
  return llt.matrixU();
}

// Tangent columns of the 15 INS error states: pose [dtheta (0-2), dp (6-8)], speed/bias [dv (3-5), db_a, db_g (9-14)].
template <int Rows>
void split_ins_jacobian(const Eigen::Matrix<double, Rows, 15>& J, Eigen::Matrix<double, Rows, 6>* Jpose, Eigen::Matrix<double, Rows, 9>* Jsb) {
  Jpose->template leftCols<3>() = J.template middleCols<3>(ins_idx::kAtt);
  Jpose->template rightCols<3>() = J.template middleCols<3>(ins_idx::kPos);
  Jsb->template leftCols<3>() = J.template middleCols<3>(ins_idx::kVel);
  Jsb->template rightCols<6>() = J.template middleCols<6>(ins_idx::kBa);
}

}  // namespace

NavState nav_from_blocks(const double* pose, const double* sb) {
  NavState s;
  s.R_e_b = pose_rotation(pose);
  s.p_ecef = pose_position(pose);
  s.v_ecef = Eigen::Vector3d(sb[0], sb[1], sb[2]);
  s.b_a = Eigen::Vector3d(sb[3], sb[4], sb[5]);
  s.b_g = Eigen::Vector3d(sb[6], sb[7], sb[8]);
  return s;
}

void blocks_from_nav(const NavState& s, double* pose, double* sb) {
  set_pose(s.R_e_b, s.p_ecef, pose);
  for (int i = 0; i < 3; ++i) {
    sb[i] = s.v_ecef[i];
    sb[3 + i] = s.b_a[i];
    sb[6 + i] = s.b_g[i];
  }
}

// ---------------------------------------------------------------------------------------------- IMU
ImuFactor::ImuFactor(const ImuPreintegration* pre) : pre_(pre) { refresh(); }

void ImuFactor::refresh() { sqrt_info_ = sqrt_information<15>(pre_->covariance()); }

bool ImuFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  const NavState si = nav_from_blocks(x[0], x[1]);
  const NavState sj = nav_from_blocks(x[2], x[3]);
  Eigen::Matrix<double, 15, 15> Ji, Jj;
  const bool want = jacobians != nullptr;
  const Eigen::Matrix<double, 15, 1> r = preintegration_residual(*pre_, si, sj, want ? &Ji : nullptr, want ? &Jj : nullptr);
  Eigen::Map<Eigen::Matrix<double, 15, 1>> res_out(residuals);
  res_out = sqrt_info_ * r;
  if (!r.allFinite()) return false;
  if (!want) return true;
  const Eigen::Matrix<double, 15, 15> Wi = sqrt_info_ * Ji, Wj = sqrt_info_ * Jj;
  Eigen::Matrix<double, 15, 6> Jp;
  Eigen::Matrix<double, 15, 9> Jsb;
  for (int k = 0; k < 2; ++k) {
    split_ins_jacobian<15>(k == 0 ? Wi : Wj, &Jp, &Jsb);
    if (jacobians[2 * k]) pose_ambient_jacobian<15>(x[2 * k], Jp, jacobians[2 * k]);
    if (jacobians[2 * k + 1]) {
      Eigen::Map<Eigen::Matrix<double, 15, 9, Eigen::RowMajor>> Jo(jacobians[2 * k + 1]);
      Jo = Jsb;
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------- nav prior
NavPriorFactor::NavPriorFactor(const NavState& x0, const Eigen::Matrix<double, 15, 15>& covariance)
    : x0_(x0), sqrt_info_(sqrt_information<15>(covariance)) {}

bool NavPriorFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  const NavState s = nav_from_blocks(x[0], x[1]);
  Eigen::Matrix<double, 15, 1> e;
  const Eigen::Vector3d phi = so3_log(s.R_e_b * x0_.R_e_b.transpose());
  e.segment<3>(ins_idx::kAtt) = phi;
  e.segment<3>(ins_idx::kVel) = s.v_ecef - x0_.v_ecef;
  e.segment<3>(ins_idx::kPos) = s.p_ecef - x0_.p_ecef;
  e.segment<3>(ins_idx::kBa) = s.b_a - x0_.b_a;
  e.segment<3>(ins_idx::kBg) = s.b_g - x0_.b_g;
  Eigen::Map<Eigen::Matrix<double, 15, 1>> res_out(residuals);
  res_out = sqrt_info_ * e;
  if (!jacobians) return true;
  // d log(exp(d) R R0') / dd = J_l^-1(phi) = J_r^-1(-phi).
  Eigen::Matrix<double, 15, 15> J = Eigen::Matrix<double, 15, 15>::Identity();
  J.block<3, 3>(ins_idx::kAtt, ins_idx::kAtt) = so3_right_jacobian(-phi).inverse();
  const Eigen::Matrix<double, 15, 15> W = sqrt_info_ * J;
  Eigen::Matrix<double, 15, 6> Jp;
  Eigen::Matrix<double, 15, 9> Jsb;
  split_ins_jacobian<15>(W, &Jp, &Jsb);
  if (jacobians[0]) pose_ambient_jacobian<15>(x[0], Jp, jacobians[0]);
  if (jacobians[1]) {
    Eigen::Map<Eigen::Matrix<double, 15, 9, Eigen::RowMajor>> Jo(jacobians[1]);
    Jo = Jsb;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------- PPP
PppFactor::PppFactor(const PppModel* model, const PppEpochGeometry& geo, const IfObservation& obs, double prev_wind_up_cycles,
                     bool have_prev_wind_up, const ZenithDelays& zenith_apriori, const Eigen::Vector3d& p_b_antenna, const IfWeights& w)
    : model_(model),
      geo_(geo),
      obs_(obs),
      in_(PppObservationBuilder::model_input(obs, prev_wind_up_cycles, have_prev_wind_up)),
      zenith_(zenith_apriori),
      p_b_antenna_(p_b_antenna),
      sigma_code_(std::sqrt(w.var_code)),
      sigma_phase_(std::sqrt(w.var_phase)) {
  in_.state = &obs_.st;  // the factor's own copy
}

bool PppFactor::predict(double const* const* x, IfPrediction* pred, Eigen::Matrix3d* R, Eigen::Vector3d* lever) const {
  *R = pose_rotation(x[0]);
  *lever = *R * p_b_antenna_;
  const Eigen::Vector3d p_marker = pose_position(x[0]) + *lever;
  TroposphereState trop;
  trop.zwd_m = x[2][0];
  return predict_iono_free(*model_, geo_, in_, p_marker, R, zenith_, trop, x[1][0], pred);
}

bool PppFactor::raw_residuals(double const* const* x, double* code_m, double* phase_m) const {
  IfPrediction pred;
  Eigen::Matrix3d R;
  Eigen::Vector3d lever;
  if (!predict(x, &pred, &R, &lever)) return false;
  *code_m = obs_.code_if_m - pred.code_m;
  *phase_m = obs_.phase_if_m - (pred.phase_m + x[3][0]);
  return std::isfinite(*code_m) && std::isfinite(*phase_m);
}

bool PppFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  IfPrediction pred;
  Eigen::Matrix3d R;
  Eigen::Vector3d lever;
  if (!predict(x, &pred, &R, &lever)) return false;
  residuals[0] = (obs_.code_if_m - pred.code_m) / sigma_code_;
  residuals[1] = (obs_.phase_if_m - (pred.phase_m + x[3][0])) / sigma_phase_;
  if (!std::isfinite(residuals[0]) || !std::isfinite(residuals[1])) return false;
  if (!jacobians) return true;
  // r = z - h: d r / d x = -d h / d x; d p_marker = d p - [lever]x d theta.
  const Eigen::RowVector3d hp = pred.d_p_marker.transpose();
  const Eigen::RowVector3d hth = -hp * skew(lever);
  if (jacobians[0]) {
    Eigen::Matrix<double, 2, 6> J;
    J.block<1, 3>(0, 0) = -hth / sigma_code_;
    J.block<1, 3>(0, 3) = -hp / sigma_code_;
    J.block<1, 3>(1, 0) = -hth / sigma_phase_;
    J.block<1, 3>(1, 3) = -hp / sigma_phase_;
    pose_ambient_jacobian<2>(x[0], J, jacobians[0]);
  }
  ppp_aux_jacobians(pred, sigma_code_, sigma_phase_, jacobians);
  return true;
}

// ------------------------------------------------------------------------------------------ position
PositionFactor::PositionFactor(const Eigen::Vector3d& z, const Eigen::Matrix3d& cov, const Eigen::Vector3d& l_b)
    : z_(z), l_b_(l_b), sqrt_info_(sqrt_information<3>(cov)) {}

bool PositionFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  const Eigen::Matrix3d R = pose_rotation(x[0]);
  const Eigen::Vector3d lever = R * l_b_;
  Eigen::Map<Eigen::Vector3d> res_out(residuals);
  res_out = sqrt_info_ * (pose_position(x[0]) + lever - z_);
  if (jacobians && jacobians[0]) {
    Eigen::Matrix<double, 3, 6> J;
    J.leftCols<3>() = -sqrt_info_ * skew(lever);
    J.rightCols<3>() = sqrt_info_;
    pose_ambient_jacobian<3>(x[0], J, jacobians[0]);
  }
  return true;
}

bool NhcFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  const NavState s = nav_from_blocks(x[0], x[1]);
  InsJacobian H;
  const bool want = jacobians && (jacobians[0] || jacobians[1]);
  const Eigen::Vector3d vb = body_frame_velocity(s, want ? &H : nullptr);
  residuals[0] = vb.y() * inv_lat_;
  residuals[1] = vb.z() * inv_vert_;
  if (!want) return std::isfinite(residuals[0]) && std::isfinite(residuals[1]);
  Eigen::Matrix<double, 2, 15> J;
  J.row(0) = H.row(1).head<15>() * inv_lat_;
  J.row(1) = H.row(2).head<15>() * inv_vert_;
  Eigen::Matrix<double, 2, 6> Jp;
  Eigen::Matrix<double, 2, 9> Jsb;
  split_ins_jacobian<2>(J, &Jp, &Jsb);
  if (jacobians[0]) pose_ambient_jacobian<2>(x[0], Jp, jacobians[0]);
  if (jacobians[1]) {
    Eigen::Map<Eigen::Matrix<double, 2, 9, Eigen::RowMajor>> Jo(jacobians[1]);
    Jo = Jsb;
  }
  return true;
}

bool ZeroVelocityFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  for (int i = 0; i < 3; ++i) residuals[i] = x[0][i] * inv_sigma_;
  if (jacobians && jacobians[0]) {
    Eigen::Map<Eigen::Matrix<double, 3, 9, Eigen::RowMajor>> J(jacobians[0]);
    J.setZero();
    J.leftCols<3>() = Eigen::Matrix3d::Identity() * inv_sigma_;
  }
  return true;
}

bool RandomWalkFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  residuals[0] = (x[1][0] - x[0][0]) * inv_sigma_;
  if (jacobians) {
    if (jacobians[0]) jacobians[0][0] = -inv_sigma_;
    if (jacobians[1]) jacobians[1][0] = inv_sigma_;
  }
  return true;
}

bool ScalarPriorFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  residuals[0] = (x[0][0] - x0_) * inv_sigma_;
  if (jacobians && jacobians[0]) jacobians[0][0] = inv_sigma_;
  return true;
}

// --------------------------------------------------------------------------------------------- LiDAR
LidarPairFactor::LidarPairFactor(std::vector<LidarCorrespondence> corr, const Extrinsic& ext, double sigma_line_m, double sigma_plane_m,
                                 double huber_k)
    : corr_(std::move(corr)), ext_(ext), inv_sigma_line_(1.0 / sigma_line_m), inv_sigma_plane_(1.0 / sigma_plane_m), huber_k_(huber_k) {
  int rows = 0;
  for (const LidarCorrespondence& c : corr_) rows += c.is_line ? 2 : 1;
  active_.assign(corr_.size(), 1);
  full_rows_ = rows;
  set_num_residuals(rows);
  mutable_parameter_block_sizes()->push_back(kPoseAmbient);
  mutable_parameter_block_sizes()->push_back(kPoseAmbient);
}

int LidarPairFactor::rows_at(double const* const* x, bool want, Eigen::VectorXd* rv, Eigen::MatrixXd* Hi, Eigen::MatrixXd* Hj) const {
  Pose3d pi, pj;
  pi.R = pose_rotation(x[0]);
  pi.p = pose_position(x[0]);
  pj.R = pose_rotation(x[1]);
  pj.p = pose_position(x[1]);
  rv->resize(full_rows_);
  if (want) {
    Hi->resize(full_rows_, 6);
    Hj->resize(full_rows_, 6);
  }
  Eigen::Matrix<double, 2, 6> Hi2, Hj2;
  Eigen::Matrix<double, 1, 6> Hi1, Hj1;
  // Huber as an exact square-root transform per correspondence (whitened residual r, n = |r|): inside
  // k, r' = r; outside, r' = f(n) r with f = sqrt(2 k n - k^2) / n, so that |r'|^2 is Huber's rho(n^2);
  // d r' / d r = f I + f'(n) r r' / n.
  auto robust = [&](auto& r, auto& D) {
    const double n = r.norm();
    D.setIdentity();
    if (!(n > huber_k_)) return;
    const double g = std::sqrt(2.0 * huber_k_ * n - huber_k_ * huber_k_);
    const double f = g / n;
    const double df = huber_k_ / (g * n) - g / (n * n);
    D = f * D + (df / n) * (r * r.transpose());
    r *= f;
  };
  int row = 0;
  for (std::size_t ci = 0; ci < corr_.size(); ++ci) {
    const LidarCorrespondence& c = corr_[ci];
    const int n = c.is_line ? 2 : 1;
    if (!active_[ci]) {
      rv->segment(row, n).setZero();
      if (want) {
        Hi->middleRows(row, n).setZero();
        Hj->middleRows(row, n).setZero();
      }
      row += n;
      continue;
    }
    if (c.is_line) {
      Eigen::Vector2d r = point_to_line_residual(pi, pj, ext_, c.x_l, c.line, want ? &Hi2 : nullptr, want ? &Hj2 : nullptr) * inv_sigma_line_;
      Eigen::Matrix2d D;
      robust(r, D);
      rv->segment<2>(row) = r;
      if (want) {
        const Eigen::Matrix2d K = inv_sigma_line_ * D;
        Hi->middleRows<2>(row) = K * Hi2;
        Hj->middleRows<2>(row) = K * Hj2;
      }
    } else {
      Eigen::Matrix<double, 1, 1> r;
      r[0] = point_to_plane_residual(pi, pj, ext_, c.x_l, c.plane, want ? &Hi1 : nullptr, want ? &Hj1 : nullptr) * inv_sigma_plane_;
      Eigen::Matrix<double, 1, 1> D;
      robust(r, D);
      (*rv)[row] = r[0];
      if (want) {
        Hi->row(row) = inv_sigma_plane_ * D(0, 0) * Hi1;
        Hj->row(row) = inv_sigma_plane_ * D(0, 0) * Hj1;
      }
    }
    row += n;
  }
  return row;
}

int LidarPairFactor::compress(const double* pose_i, const double* pose_j, double length_m, double sigma_m, double ratio) {
  const double* x[2] = {pose_i, pose_j};
  Eigen::VectorXd r;
  Eigen::MatrixXd Hi, Hj;
  rows_at(x, true, &r, &Hi, &Hj);
  const Eigen::Matrix<double, 6, 6> A = Hj.transpose() * Hj;
  Eigen::Matrix<double, 6, 1> sc;
  sc << Eigen::Vector3d::Constant(1.0 / length_m), Eigen::Vector3d::Ones();
  const Eigen::Matrix<double, 6, 6> As = sc.asDiagonal() * A * sc.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(As);
  if (es.info() != Eigen::Success) return 0;
  const double lambda_min = std::max(1.0 / (sigma_m * sigma_m), ratio * es.eigenvalues().maxCoeff());
  std::vector<Eigen::Matrix<double, 6, 1>> cols;
  for (int k = 0; k < 6; ++k) {
    const double lambda = es.eigenvalues()(k);
    if (!(lambda > lambda_min) || !std::isfinite(lambda)) continue;
    cols.push_back(sc.asDiagonal() * es.eigenvectors().col(k) / std::sqrt(lambda));
  }
  W_.resize(6, static_cast<Eigen::Index>(cols.size()));
  for (size_t k = 0; k < cols.size(); ++k) W_.col(static_cast<Eigen::Index>(k)) = cols[k];
  compressed_ = true;
  set_num_residuals(static_cast<int>(cols.size()));
  return static_cast<int>(cols.size());
}

bool LidarPairFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  const bool want = jacobians != nullptr && (jacobians[0] || jacobians[1]);
  Eigen::VectorXd r;
  Eigen::MatrixXd Hi, Hj;
  rows_at(x, want || compressed_, &r, &Hi, &Hj);
  if (!r.allFinite()) return false;
  if (compressed_) {
    const Eigen::Index k = W_.cols();
    const Eigen::MatrixXd WtHjT = W_.transpose() * Hj.transpose();  // k x n
    Eigen::Map<Eigen::VectorXd> out(residuals, k);
    out = WtHjT * r;
    if (want) {
      if (jacobians[0]) pose_ambient_jacobian_dynamic(x[0], WtHjT * Hi, jacobians[0]);
      if (jacobians[1]) pose_ambient_jacobian_dynamic(x[1], WtHjT * Hj, jacobians[1]);
    }
    return out.allFinite();
  }
  Eigen::Map<Eigen::VectorXd> out(residuals, full_rows_);
  out = r;
  if (want) {
    if (jacobians[0]) pose_ambient_jacobian_dynamic(x[0], Hi, jacobians[0]);
    if (jacobians[1]) pose_ambient_jacobian_dynamic(x[1], Hj, jacobians[1]);
  }
  return true;
}

double LidarPairFactor::normalized_residual(std::size_t i, double const* const* x) const {
  Pose3d pi, pj;
  pi.R = pose_rotation(x[0]);
  pi.p = pose_position(x[0]);
  pj.R = pose_rotation(x[1]);
  pj.p = pose_position(x[1]);
  const LidarCorrespondence& c = corr_[i];
  if (c.is_line) return point_to_line_residual(pi, pj, ext_, c.x_l, c.line, nullptr, nullptr).norm() * inv_sigma_line_;
  return std::abs(point_to_plane_residual(pi, pj, ext_, c.x_l, c.plane, nullptr, nullptr)) * inv_sigma_plane_;
}

void keep_evenly(std::vector<LidarCorrespondence>* corr, int n) {
  if (n <= 0 || static_cast<int>(corr->size()) <= n) return;
  std::vector<LidarCorrespondence> even;
  even.reserve(static_cast<std::size_t>(n));
  const double step = static_cast<double>(corr->size()) / n;
  for (int i = 0; i < n; ++i) even.push_back((*corr)[static_cast<std::size_t>(i * step)]);
  corr->swap(even);
}

std::unique_ptr<ceres::LossFunction> make_loss(const std::string& kind, double k) {
  if (kind == "huber") return std::make_unique<ceres::HuberLoss>(k);
  if (kind == "cauchy") return std::make_unique<ceres::CauchyLoss>(k);
  return nullptr;
}

}  // namespace gilnav::fgo
