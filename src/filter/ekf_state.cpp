#include "gilnav/filter/ekf_state.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "gilnav/core/chi_square.hpp"
#include "gilnav/core/error.hpp"

namespace gilnav {

EkfState::EkfState(int capacity)
    : capacity_(capacity),
      P_(Eigen::MatrixXd::Zero(capacity, capacity)),
      dx_(Eigen::VectorXd::Zero(capacity)),
      u_(Eigen::VectorXd::Zero(capacity)),
      k_(Eigen::VectorXd::Zero(capacity)) {
  blocks_.reserve(static_cast<size_t>(capacity));
}

int EkfState::find(const BlockKey& key) const {
  for (size_t i = 0; i < blocks_.size(); ++i)
    if (blocks_[i].key == key) return static_cast<int>(i);
  return -1;
}

int EkfState::column(const BlockKey& key) const {
  const int i = find(key);
  return i < 0 ? -1 : blocks_[static_cast<size_t>(i)].start;
}

void EkfState::add_block(const BlockKey& key, int size, const Eigen::MatrixXd& P0) {
  if (find(key) >= 0) throw Error("EkfState: block (" + std::to_string(key.kind) + "," + std::to_string(key.index) + ") exists");
  if (n_ + size > capacity_) throw Error("EkfState: capacity of " + std::to_string(capacity_) + " error states exceeded");
  if (P0.rows() != size || P0.cols() != size) throw Error("EkfState: initial covariance has the wrong size");
  const int s = n_;
  P_.block(s, 0, size, n_ + size).setZero();
  P_.block(0, s, n_ + size, size).setZero();
  P_.block(s, s, size, size) = P0;
  dx_.segment(s, size).setZero();
  blocks_.push_back({key, s, size});
  n_ += size;
}

void EkfState::add_block(const BlockKey& key, double variance) {
  if (find(key) >= 0) throw Error("EkfState: block exists");
  if (n_ + 1 > capacity_) throw Error("EkfState: capacity of " + std::to_string(capacity_) + " error states exceeded");
  const int s = n_;
  for (int i = 0; i <= s; ++i) P_(s, i) = P_(i, s) = 0.0;
  P_(s, s) = variance;
  dx_(s) = 0.0;
  blocks_.push_back({key, s, 1});
  n_ += 1;
}

void EkfState::remove_block(const BlockKey& key) {
  const int bi = find(key);
  if (bi < 0) return;
  const StateBlock b = blocks_[static_cast<size_t>(bi)];
  const int s = b.start, m = b.size, tail = n_ - s - m;
  // Shift rows up, then columns left (element loops: the source and destination overlap).
  for (int r = 0; r < tail; ++r)
    for (int c = 0; c < n_; ++c) P_(s + r, c) = P_(s + m + r, c);
  for (int c = 0; c < tail; ++c)
    for (int r = 0; r < n_ - m; ++r) P_(r, s + c) = P_(r, s + m + c);
  for (int r = 0; r < tail; ++r) dx_(s + r) = dx_(s + m + r);
  blocks_.erase(blocks_.begin() + bi);
  for (auto& other : blocks_)
    if (other.start > s) other.start -= m;
  n_ -= m;
}

void EkfState::reset_block(const BlockKey& key, double variance) {
  const int bi = find(key);
  if (bi < 0) return;
  const StateBlock& b = blocks_[static_cast<size_t>(bi)];
  for (int k = b.start; k < b.start + b.size; ++k) {
    for (int i = 0; i < n_; ++i) P_(k, i) = P_(i, k) = 0.0;
    P_(k, k) = variance;
    dx_(k) = 0.0;
  }
}

UpdateOutcome EkfState::update(const ScalarMeasurement& m, const ChiSquareGate* gate, double* nis) {
  if (!(m.variance > 0.0) || !std::isfinite(m.variance)) return UpdateOutcome::RejectedBadVariance;
  if (!std::isfinite(m.residual)) return UpdateOutcome::RejectedNumerics;
  // u = P h', S = h P h' + r, innovation v = z - h(x) - h dx.
  double v = m.residual;
  for (int i = 0; i < n_; ++i) {
    double s = 0.0;
    for (const auto& hj : m.h) s += P_(i, hj.first) * hj.second;
    u_(i) = s;
  }
  double S = m.variance;
  for (const auto& hj : m.h) {
    S += hj.second * u_(hj.first);
    v -= hj.second * dx_(hj.first);
  }
  if (!(S > 0.0) || !std::isfinite(S)) return UpdateOutcome::RejectedNumerics;
  const double q = v * v / S;
  if (nis) *nis = q;
  if (gate && !gate->pass(q, 1)) return UpdateOutcome::RejectedChiSquare;
  for (int i = 0; i < n_; ++i) k_(i) = u_(i) / S;
  // Joseph form, expanded: P' = P - K u' - u K' + S K K' (symmetric by construction).
  for (int c = 0; c < n_; ++c)
    for (int r = 0; r < n_; ++r) P_(r, c) += -k_(r) * u_(c) - u_(r) * k_(c) + S * k_(r) * k_(c);
  for (int i = 0; i < n_; ++i) dx_(i) += k_(i) * v;
  return UpdateOutcome::Applied;
}

void EkfState::add_process_noise(int column, int size, double variance_per_state) {
  for (int k = column; k < column + size; ++k) P_(k, k) += variance_per_state;
}

void EkfState::propagate_core(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q) {
  const int k = static_cast<int>(F.rows());
  if (F.cols() != k || Q.rows() != k || Q.cols() != k || k > n_) throw Error("EkfState::propagate_core: size mismatch");
  const Eigen::MatrixXd Pkk = F * P_.topLeftCorner(k, k) * F.transpose() + Q;
  const Eigen::MatrixXd Pkr = F * P_.block(0, k, k, n_ - k);
  P_.topLeftCorner(k, k) = Pkk;
  P_.block(0, k, k, n_ - k) = Pkr;
  P_.block(k, 0, n_ - k, k) = Pkr.transpose();
}

bool EkfState::healthy(double symmetry_tol) const {
  for (int c = 0; c < n_; ++c) {
    if (!(P_(c, c) >= 0.0) || !std::isfinite(P_(c, c))) return false;
    for (int r = 0; r < c; ++r) {
      if (!std::isfinite(P_(r, c))) return false;
      const double scale = std::sqrt(P_(r, r) * P_(c, c)) + 1e-30;
      if (std::abs(P_(r, c) - P_(c, r)) > symmetry_tol * scale) return false;
    }
  }
  return true;
}

void EkfState::symmetrize() {
  for (int c = 0; c < n_; ++c)
    for (int r = 0; r < c; ++r) P_(r, c) = P_(c, r) = 0.5 * (P_(r, c) + P_(c, r));
}

}  // namespace gilnav
