#include "gilnav/filter/ekf_state.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "gilnav/core/chi_square.hpp"
#include "gilnav/core/error.hpp"

namespace gilnav {

const char* block_kind_name(int kind) {
  switch (kind) {
    case kBlockIns: return "ins";
    case kBlockPosition: return "position";
    case kBlockClock: return "clock";
    case kBlockClockDrift: return "clock_drift";
    case kBlockZwd: return "zwd";
    case kBlockGradient: return "gradient";
    case kBlockAmbiguity: return "ambiguity";
    case kBlockLidarClone: return "lidar_clone";
    default: return "unknown";
  }
}

const char* update_outcome_name(UpdateOutcome o) {
  switch (o) {
    case UpdateOutcome::Applied: return "applied";
    case UpdateOutcome::RejectedChiSquare: return "chi-square";
    case UpdateOutcome::RejectedBadVariance: return "bad variance";
    case UpdateOutcome::RejectedNumerics: return "numerics";
    case UpdateOutcome::RejectedMissingBlock: return "missing block";
  }
  return "unknown";
}

namespace {
std::string key_str(const BlockKey& k) { return std::string(block_kind_name(k.kind)) + "#" + std::to_string(k.index); }
}  // namespace

void Measurement::resize(int rows, const std::vector<std::pair<BlockKey, int>>& blocks_and_sizes) {
  rows_ = rows;
  keys_.clear();
  offset_.clear();
  size_.clear();
  cols_ = 0;
  for (const auto& b : blocks_and_sizes) {
    keys_.push_back(b.first);
    offset_.push_back(cols_);
    size_.push_back(b.second);
    cols_ += b.second;
  }
  if (r_.size() < rows_) r_.resize(rows_);
  if (H_.rows() < rows_ || H_.cols() < cols_) H_.resize(std::max<Eigen::Index>(H_.rows(), rows_), std::max<Eigen::Index>(H_.cols(), cols_));
  if (R_.rows() < rows_) R_.resize(rows_, rows_);
  residual().setZero();
  H().setZero();
  R().setZero();
}

EkfState::EkfState(int capacity)
    : capacity_(capacity),
      P_(Eigen::MatrixXd::Zero(capacity, capacity)),
      dx_(Eigen::VectorXd::Zero(capacity)),
      u_(Eigen::VectorXd::Zero(capacity)),
      k_(Eigen::VectorXd::Zero(capacity)) {
  blocks_.reserve(static_cast<size_t>(capacity));
  // The update's and augmentation's work matrices sized for a batch of up to `capacity` rows, so that a
  // running filter allocates nothing (ensure() grows them only for a larger batch).
  for (Eigen::MatrixXd* M : {&U_, &S_, &K_, &W_, &T_}) M->resize(capacity, capacity);
  v_.resize(capacity);
}

void EkfState::ensure(Eigen::MatrixXd& M, int r, int c) {
  if (M.rows() < r || M.cols() < c) M.resize(std::max<Eigen::Index>(M.rows(), r), std::max<Eigen::Index>(M.cols(), c));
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

const StateBlock* EkfState::block(const BlockKey& key) const {
  const int i = find(key);
  return i < 0 ? nullptr : &blocks_[static_cast<size_t>(i)];
}

bool EkfState::add_block(const BlockKey& key, int size, const Eigen::MatrixXd& P0) {
  if (find(key) >= 0) throw Error("EkfState: block " + key_str(key) + " exists");
  if (P0.rows() != size || P0.cols() != size) throw Error("EkfState: initial covariance of " + key_str(key) + " has the wrong size");
  if (n_ + size > capacity_) return false;
  const int s = n_;
  P_.block(s, 0, size, n_ + size).setZero();
  P_.block(0, s, n_ + size, size).setZero();
  P_.block(s, s, size, size) = P0;
  dx_.segment(s, size).setZero();
  blocks_.push_back({key, s, size});
  n_ += size;
  return true;
}

bool EkfState::add_block(const BlockKey& key, double variance) {
  if (find(key) >= 0) throw Error("EkfState: block " + key_str(key) + " exists");
  if (n_ + 1 > capacity_) return false;
  const int s = n_;
  for (int i = 0; i <= s; ++i) P_(s, i) = P_(i, s) = 0.0;
  P_(s, s) = variance;
  dx_(s) = 0.0;
  blocks_.push_back({key, s, 1});
  n_ += 1;
  return true;
}

bool EkfState::augment(const BlockKey& key, const std::vector<BlockKey>& from, const Eigen::Ref<const Eigen::MatrixXd>& J,
                       const Eigen::Ref<const Eigen::MatrixXd>& Q) {
  if (find(key) >= 0) throw Error("EkfState::augment: block " + key_str(key) + " exists");
  const int m = static_cast<int>(J.rows());
  if (Q.rows() != m || Q.cols() != m) throw Error("EkfState::augment: noise of " + key_str(key) + " has the wrong size");
  int cols = 0;
  bstart_.clear();
  for (const auto& f : from) {
    const StateBlock* b = block(f);
    if (!b) throw Error("EkfState::augment: no block " + key_str(f));
    bstart_.push_back(b->start);
    cols += b->size;
  }
  if (cols != J.cols()) throw Error("EkfState::augment: Jacobian of " + key_str(key) + " has the wrong number of columns");
  if (n_ + m > capacity_) return false;
  // T = J P[from, :] (m x n), then P_new,new = T[:, from] J' + Q.
  ensure(T_, m, n_);
  ensure(W_, m, m);
  auto T = T_.topLeftCorner(m, n_);
  T.setZero();
  int off = 0;
  for (size_t i = 0; i < from.size(); ++i) {
    const int sz = blocks_[static_cast<size_t>(find(from[i]))].size;
    T.noalias() += J.middleCols(off, sz) * P_.block(bstart_[i], 0, sz, n_);
    off += sz;
  }
  auto Pnn = W_.topLeftCorner(m, m);
  Pnn = Q;
  if (v_.size() < m) v_.resize(m);
  auto dx_new = v_.head(m);  // the new block's error estimate J dx_from
  dx_new.setZero();
  off = 0;
  for (size_t i = 0; i < from.size(); ++i) {
    const int sz = blocks_[static_cast<size_t>(find(from[i]))].size;
    Pnn.noalias() += T.middleCols(bstart_[i], sz) * J.middleCols(off, sz).transpose();
    dx_new.noalias() += J.middleCols(off, sz) * dx_.segment(bstart_[i], sz);
    off += sz;
  }
  const int s = n_;
  P_.block(s, 0, m, n_) = T;
  P_.block(0, s, n_, m) = T.transpose();
  for (int c = 0; c < m; ++c)
    for (int r = 0; r < m; ++r) P_(s + r, s + c) = 0.5 * (Pnn(r, c) + Pnn(c, r));
  dx_.segment(s, m) = dx_new;
  blocks_.push_back({key, s, m});
  n_ += m;
  return true;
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

UpdateOutcome EkfState::update(const Measurement& m, const ChiSquareGate* gate, double* nis) {
  const int rows = m.rows();
  if (rows <= 0) return UpdateOutcome::RejectedNumerics;
  const auto R = m.R();
  for (int i = 0; i < rows; ++i)
    if (!(R(i, i) > 0.0) || !std::isfinite(R(i, i))) return UpdateOutcome::RejectedBadVariance;
  if (!m.residual().allFinite() || !m.H().allFinite() || !R.allFinite()) return UpdateOutcome::RejectedNumerics;
  const int nb = static_cast<int>(m.blocks().size());
  bstart_.clear();
  for (int i = 0; i < nb; ++i) {
    const StateBlock* b = block(m.blocks()[static_cast<size_t>(i)]);
    if (!b) return UpdateOutcome::RejectedMissingBlock;
    if (b->size != m.block_size(i)) throw Error("EkfState::update: Jacobian block of " + key_str(b->key) + " has the wrong size");
    bstart_.push_back(b->start);
  }
  ensure(U_, n_, rows);
  ensure(S_, rows, rows);
  ensure(K_, rows, n_);
  if (v_.size() < rows) v_.resize(rows);
  if (w_.size() < rows) w_.resize(rows);
  auto U = U_.topLeftCorner(n_, rows);  // P H'
  auto S = S_.topLeftCorner(rows, rows);
  auto v = v_.head(rows);
  U.setZero();
  v = m.residual();
  for (int i = 0; i < nb; ++i) {
    const auto Hb = m.H().middleCols(m.block_offset(i), m.block_size(i));
    U.noalias() += P_.block(0, bstart_[static_cast<size_t>(i)], n_, m.block_size(i)) * Hb.transpose();
    v.noalias() -= Hb * dx_.segment(bstart_[static_cast<size_t>(i)], m.block_size(i));
  }
  S = R;
  for (int i = 0; i < nb; ++i)
    S.noalias() += m.H().middleCols(m.block_offset(i), m.block_size(i)) * U.middleRows(bstart_[static_cast<size_t>(i)], m.block_size(i));
  for (int c = 0; c < rows; ++c)
    for (int r = 0; r < c; ++r) S(r, c) = S(c, r) = 0.5 * (S(r, c) + S(c, r));
  // K' = S^-1 U' by an in-place Cholesky of a copy of S (kept in W_ for the Joseph term).
  ensure(W_, rows, rows);
  auto Sc = W_.topLeftCorner(rows, rows);
  Sc = S;
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(Sc);
  if (llt.info() != Eigen::Success) return UpdateOutcome::RejectedNumerics;
  auto w = w_.head(rows);
  w = v;
  llt.solveInPlace(w);
  const double q = v.dot(w);
  if (!std::isfinite(q)) return UpdateOutcome::RejectedNumerics;
  if (nis) *nis = q;
  if (gate && !gate->pass(q, rows)) return UpdateOutcome::RejectedChiSquare;
  auto Kt = K_.topLeftCorner(rows, n_);  // K'
  Kt = U.transpose();
  llt.solveInPlace(Kt);
  // P' = P - K U' - U K' + K S K'. With T = K S (rows of T_ = (K S)' = S K'), the last term is K (S K').
  ensure(T_, rows, n_);
  auto SKt = T_.topLeftCorner(rows, n_);
  SKt.noalias() = S * Kt;
  auto P = P_.topLeftCorner(n_, n_);
  P.noalias() -= Kt.transpose() * U.transpose();
  P.noalias() -= U * Kt;
  P.noalias() += Kt.transpose() * SKt;
  dx_.head(n_).noalias() += Kt.transpose() * v;
  return UpdateOutcome::Applied;
}

double EkfState::postfit_residual(const ScalarMeasurement& m, double* postfit) const {
  double r = m.residual, hph = 0.0;
  for (const auto& a : m.h) {
    r -= a.second * dx_(a.first);
    for (const auto& b : m.h) hph += a.second * P_(a.first, b.first) * b.second;
  }
  if (postfit) *postfit = r;
  return m.variance - hph;
}

void EkfState::add_process_noise(int column, int size, double variance_per_state) {
  for (int k = column; k < column + size; ++k) P_(k, k) += variance_per_state;
}

namespace {

// T = Phi * P_rows (k x n), Pkk = T(:, s:s+k) * Phi' with k fixed at compile time.
template <int K, typename PRows, typename TOut, typename POut>
void propagate_rows_fixed(const Eigen::Ref<const Eigen::MatrixXd>& Phi, const PRows& P_rows, int s, TOut& T, POut& Pkk) {
  const Eigen::Matrix<double, K, K> Ph = Phi;
  T.noalias() = Ph.lazyProduct(P_rows);
  Pkk.noalias() = T.middleCols(s, K).lazyProduct(Ph.transpose());
}

}  // namespace

void EkfState::propagate_block(const BlockKey& key, const Eigen::Ref<const Eigen::MatrixXd>& Phi,
                               const Eigen::Ref<const Eigen::MatrixXd>& Q) {
  const StateBlock* b = block(key);
  if (!b) throw Error("EkfState::propagate_block: no block " + key_str(key));
  const int s = b->start, k = b->size;
  if (Phi.rows() != k || Phi.cols() != k || Q.rows() != k || Q.cols() != k)
    throw Error("EkfState::propagate_block: transition or noise of " + key_str(key) + " has the wrong size");
  ensure(T_, k, n_);
  ensure(W_, k, k);
  auto T = T_.topLeftCorner(k, n_);
  auto Pkk = W_.topLeftCorner(k, k);
  // The 15-state INS block gets fixed-size, coefficient-based products: a general matrix product
  // packs its operands first, which costs about as much as the product at this size (BM_InsFilterStep/15
  // at 50 states: propagate_block 9.8 -> 7.1 us).
  if (k == 15) {  // the INS error state
    propagate_rows_fixed<15>(Phi, P_.block(s, 0, k, n_), s, T, Pkk);
  } else {  // (21 with scale factors: the lazy product measured slower than the general one)
    T.noalias() = Phi * P_.block(s, 0, k, n_);  // rows of the block times Phi
    Pkk.noalias() = T.middleCols(s, k) * Phi.transpose();
  }
  Pkk += Q;
  P_.block(s, 0, k, n_) = T;
  P_.block(0, s, n_, k) = T.transpose();
  for (int c = 0; c < k; ++c)
    for (int r = 0; r < k; ++r) P_(s + r, s + c) = 0.5 * (Pkk(r, c) + Pkk(c, r));
  // dx of the block (normally zero: estimators fold it after each update) moves with the transition.
  if (!dx_.segment(s, k).isZero(0.0)) {
    if (v_.size() < k) v_.resize(k);
    v_.head(k).noalias() = Phi * dx_.segment(s, k);
    dx_.segment(s, k) = v_.head(k);
  }
}

void EkfState::copy_from(const EkfState& o) {
  if (o.capacity_ != capacity_) throw Error("EkfState::copy_from: capacities differ");
  n_ = o.n_;
  P_.topLeftCorner(n_, n_) = o.P_.topLeftCorner(n_, n_);
  dx_.head(n_) = o.dx_.head(n_);
  blocks_.assign(o.blocks_.begin(), o.blocks_.end());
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
