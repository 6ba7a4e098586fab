#include "marginalization.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <unordered_set>
#include <utility>

namespace gilnav::fgo {

namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The manifold's PlusJacobian at x (ambient x tangent); identity for a Euclidean block.
bool plus_jacobian(const BlockInfo& b, const double* x, RowMajorMatrix* P) {
  if (b.manifold == nullptr) {
    *P = RowMajorMatrix::Identity(b.ambient, b.tangent);
    return true;
  }
  P->resize(b.ambient, b.tangent);
  return b.manifold->PlusJacobian(x, P->data()) && P->allFinite();
}

std::string block_text(const double* p) {
  std::ostringstream s;
  s << static_cast<const void*>(p);
  return s.str();
}

// Factorisation of a symmetric PSD matrix A ~ W W' with its pseudo-inverse A+ ~ Z Z', from the
// eigendecomposition of the Jacobi-scaled S^-1/2 A S^-1/2 (S = diag A): eigenvalues above rel * the largest
// kept. The scaling makes the threshold independent of the blocks' units: a gyro bias over 0.1 s carries
// 1e13 times the information of a position from code, which a threshold relative to the unscaled largest
// eigenvalue (1e-12) would throw away.
struct Spectrum {
  Eigen::MatrixXd W;  // n x k
  Eigen::MatrixXd Z;  // n x k
  Eigen::Index size() const { return W.cols(); }
};
Spectrum positive_spectrum(const Eigen::MatrixXd& A, double rel) {
  const Eigen::Index n = A.rows();
  Eigen::VectorXd d(n);
  for (Eigen::Index i = 0; i < n; ++i) d[i] = A(i, i) > 0.0 ? std::sqrt(A(i, i)) : 1.0;
  const Eigen::MatrixXd As = d.cwiseInverse().asDiagonal() * (0.5 * (A + A.transpose())) * d.cwiseInverse().asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(As);
  const Eigen::VectorXd& ev = es.eigenvalues();  // ascending
  const double top = ev.size() > 0 ? ev.maxCoeff() : 0.0;
  Spectrum s;
  if (!(top > 0.0)) return s;
  int first = 0;
  while (first < ev.size() && !(ev[first] > rel * top)) ++first;
  const Eigen::Index k = ev.size() - first;
  const Eigen::VectorXd l = ev.tail(k);
  const Eigen::MatrixXd V = es.eigenvectors().rightCols(k);
  s.W = d.asDiagonal() * V * l.cwiseSqrt().asDiagonal();
  s.Z = d.cwiseInverse().asDiagonal() * V * l.cwiseSqrt().cwiseInverse().asDiagonal();
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
MarginalizationPrior::MarginalizationPrior(std::vector<BlockInfo> kept, std::vector<std::vector<double>> x0,
                                           Eigen::MatrixXd J0, Eigen::VectorXd r0)
    : blocks_(std::move(kept)), x0_(std::move(x0)), J0_(std::move(J0)), r0_(std::move(r0)) {
  set_num_residuals(static_cast<int>(r0_.size()));
  int offset = 0;
  for (const BlockInfo& b : blocks_) {
    mutable_parameter_block_sizes()->push_back(b.ambient);
    tangent_offset_.push_back(offset);
    offset += b.tangent;
  }
}

std::vector<double*> MarginalizationPrior::parameter_blocks() const {
  std::vector<double*> out;
  out.reserve(blocks_.size());
  for (const BlockInfo& b : blocks_) out.push_back(b.data);
  return out;
}

bool MarginalizationPrior::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  Eigen::VectorXd dx(J0_.cols());
  for (std::size_t i = 0; i < blocks_.size(); ++i) {
    const BlockInfo& b = blocks_[i];
    double* d = dx.data() + tangent_offset_[i];
    if (b.manifold != nullptr) {
      if (!b.manifold->Minus(parameters[i], x0_[i].data(), d)) return false;
    } else {
      for (int k = 0; k < b.ambient; ++k) d[k] = parameters[i][k] - x0_[i][static_cast<std::size_t>(k)];
    }
  }
  Eigen::Map<Eigen::VectorXd> r(residuals, num_residuals());
  r = r0_ + J0_ * dx;
  if (jacobians == nullptr) return true;
  for (std::size_t i = 0; i < blocks_.size(); ++i) {
    if (jacobians[i] == nullptr) continue;
    const BlockInfo& b = blocks_[i];
    Eigen::Map<RowMajorMatrix> J(jacobians[i], num_residuals(), b.ambient);
    const auto J_tangent = J0_.middleCols(tangent_offset_[i], b.tangent);
    if (b.manifold == nullptr) {
      J = J_tangent;
      continue;
    }
    // J_ambient = J_tangent * pinv(P) = J_tangent (P'P)^-1 P', P = PlusJacobian(x): J_ambient P = J_tangent.
    RowMajorMatrix P;
    if (!plus_jacobian(b, parameters[i], &P)) return false;
    const Eigen::MatrixXd PtP = P.transpose() * P;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(PtP);
    if (ldlt.info() != Eigen::Success) return false;
    const Eigen::MatrixXd pinvP = ldlt.solve(Eigen::MatrixXd(P.transpose()));  // tangent x ambient
    J = J_tangent * pinvP;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------------------
void Marginalizer::add_factor(const ceres::CostFunction* f, const ceres::LossFunction* loss,
                              const std::vector<double*>& blocks) {
  factors_.push_back({f, loss, blocks});
}

void Marginalizer::add_block(const BlockInfo& b) {
  const auto it = blocks_.find(b.data);
  if (it == blocks_.end()) {
    blocks_.emplace(b.data, b);
    return;
  }
  const BlockInfo& a = it->second;
  if (a.ambient != b.ambient || a.tangent != b.tangent || a.manifold != b.manifold)
    block_conflicts_.push_back("block " + block_text(b.data) + " added twice with different sizes or manifolds");
}

void Marginalizer::clear() {
  factors_.clear();
  blocks_.clear();
  block_conflicts_.clear();
  order_.clear();
  H_.resize(0, 0);
  b_.resize(0);
  prior_.reset();
}

bool Marginalizer::fail(std::string* why, const std::string& reason) {
  if (why != nullptr) *why = "marginalization: " + reason;
  prior_.reset();
  return false;
}

bool Marginalizer::marginalize(const std::vector<double*>& drop, std::string* why) {
  prior_.reset();
  order_.clear();
  if (!block_conflicts_.empty()) return fail(why, block_conflicts_.front());
  if (drop.empty()) return fail(why, "no block to drop");
  if (factors_.empty()) return fail(why, "no factor added");

  // Check the blocks.
  for (const auto& [p, b] : blocks_) {
    const bool sizes_ok = p != nullptr && b.ambient > 0 && b.tangent > 0 && b.tangent <= b.ambient &&
                          (b.manifold != nullptr ? b.manifold->AmbientSize() == b.ambient && b.manifold->TangentSize() == b.tangent
                                                 : b.ambient == b.tangent);
    if (!sizes_ok) return fail(why, "block " + block_text(p) + ": inconsistent ambient/tangent sizes or manifold");
  }

  // The ordering: dropped blocks first, then the kept ones as the factors first touch them.
  const std::unordered_set<const double*> dropped(drop.begin(), drop.end());
  if (dropped.size() != drop.size()) return fail(why, "a block is listed twice in the blocks to drop");
  for (double* p : drop) {
    if (blocks_.count(p) == 0) return fail(why, "dropped block " + block_text(p) + " was not added (add_block)");
    order_.push_back(p);
  }
  std::unordered_set<const double*> kept_seen;
  std::unordered_set<const double*> touched;
  for (std::size_t f = 0; f < factors_.size(); ++f) {
    const Factor& fac = factors_[f];
    const std::string name = "factor " + std::to_string(f);
    if (fac.cost == nullptr) return fail(why, name + ": no cost function");
    const std::vector<int32_t>& sizes = fac.cost->parameter_block_sizes();
    if (sizes.size() != fac.blocks.size())
      return fail(why, name + ": " + std::to_string(fac.blocks.size()) + " blocks given, the cost function has " +
                           std::to_string(sizes.size()));
    bool touches_dropped = false;
    for (std::size_t i = 0; i < fac.blocks.size(); ++i) {
      double* p = fac.blocks[i];
      const auto it = blocks_.find(p);
      if (it == blocks_.end()) return fail(why, name + ": block " + block_text(p) + " was not added (add_block)");
      if (it->second.ambient != sizes[i])
        return fail(why, name + ": block " + std::to_string(i) + " has ambient size " + std::to_string(it->second.ambient) +
                             ", the cost function expects " + std::to_string(sizes[i]));
      touched.insert(p);
      if (dropped.count(p) != 0) {
        touches_dropped = true;
      } else if (kept_seen.insert(p).second) {
        order_.push_back(p);
      }
    }
    if (!touches_dropped) return fail(why, name + " touches no dropped block");
  }
  for (double* p : drop)
    if (touched.count(p) == 0) return fail(why, "dropped block " + block_text(p) + " is touched by no factor");
  if (kept_seen.empty()) return fail(why, "nothing is kept (every touched block is dropped)");

  // Tangent offsets.
  std::unordered_map<const double*, int> offset;
  int n = 0;
  int m = 0;
  for (double* p : order_) {
    offset[p] = n;
    n += blocks_.at(p).tangent;
    if (dropped.count(p) != 0) m = n;
  }

  // Linearise every factor at the current values: H = J'J, b = J'r over the tangent spaces.
  H_ = Eigen::MatrixXd::Zero(n, n);
  b_ = Eigen::VectorXd::Zero(n);
  for (std::size_t f = 0; f < factors_.size(); ++f) {
    const Factor& fac = factors_[f];
    const std::string name = "factor " + std::to_string(f);
    const int nr = fac.cost->num_residuals();
    if (nr <= 0) return fail(why, name + ": no residuals");
    const std::size_t nb = fac.blocks.size();
    Eigen::VectorXd r(nr);
    std::vector<RowMajorMatrix> J_ambient(nb);
    std::vector<double*> jac_ptrs(nb);
    std::vector<const double*> params(nb);
    for (std::size_t i = 0; i < nb; ++i) {
      J_ambient[i].resize(nr, blocks_.at(fac.blocks[i]).ambient);
      jac_ptrs[i] = J_ambient[i].data();
      params[i] = fac.blocks[i];
    }
    if (!fac.cost->Evaluate(params.data(), r.data(), jac_ptrs.data())) return fail(why, name + ": Evaluate failed");
    if (!r.allFinite()) return fail(why, name + ": residual not finite");
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nr, n);  // tangent Jacobian over all touched blocks
    for (std::size_t i = 0; i < nb; ++i) {
      const BlockInfo& b = blocks_.at(fac.blocks[i]);
      if (!J_ambient[i].allFinite()) return fail(why, name + ": Jacobian of block " + std::to_string(i) + " not finite");
      RowMajorMatrix P;
      if (!plus_jacobian(b, fac.blocks[i], &P)) return fail(why, "block " + block_text(fac.blocks[i]) + ": PlusJacobian failed");
      // A block may appear in a factor once only in Ceres; add rather than assign all the same.
      J.middleCols(offset.at(fac.blocks[i]), b.tangent) += J_ambient[i] * P;
    }
    if (fac.loss != nullptr) {
      // Ceres' corrector (Triggs et al., "Bundle adjustment - a modern synthesis", sec. 4.3).
      const double s = r.squaredNorm();
      double rho[3];
      fac.loss->Evaluate(s, rho);
      if (!(std::isfinite(rho[1]) && std::isfinite(rho[2])) || rho[1] < 0.0)
        return fail(why, name + ": loss derivative not finite or negative");
      const double sqrt_rho1 = std::sqrt(rho[1]);
      if (s == 0.0 || rho[2] <= 0.0) {
        r *= sqrt_rho1;
        J *= sqrt_rho1;
      } else {
        const double alpha = 1.0 - std::sqrt(1.0 + 2.0 * s * rho[2] / rho[1]);
        const double alpha_sq_norm = alpha / s;
        J = sqrt_rho1 * (J - alpha_sq_norm * r * (r.transpose() * J));
        r *= sqrt_rho1 / (1.0 - alpha);
      }
    }
    H_.noalias() += J.transpose() * J;
    b_.noalias() += J.transpose() * r;
  }
  if (!H_.allFinite() || !b_.allFinite()) return fail(why, "information matrix not finite");

  // Schur complement with the pseudo-inverse of H_mm.
  const int k = n - m;
  const Spectrum mm = positive_spectrum(H_.topLeftCorner(m, m), options_.eigenvalue_rel_threshold);
  const Eigen::MatrixXd H_rm = H_.bottomLeftCorner(k, m);
  Eigen::MatrixXd Hs = H_.bottomRightCorner(k, k);
  Eigen::VectorXd bs = b_.tail(k);
  if (mm.size() > 0) {
    // H_mm^+ = Z Z'; H_rm H_mm^+ H_mr = (H_rm Z) (H_rm Z)'
    const Eigen::MatrixXd A = H_rm * mm.Z;
    Hs.noalias() -= A * A.transpose();
    bs.noalias() -= A * (mm.Z.transpose() * b_.head(m));
  }
  if (!Hs.allFinite() || !bs.allFinite()) return fail(why, "Schur complement not finite");

  // H* = J0'J0, b* = J0'r0.
  const Spectrum prior = positive_spectrum(Hs, options_.eigenvalue_rel_threshold);
  if (prior.size() == 0) return fail(why, "the prior carries no information (Schur complement is zero)");
  Eigen::MatrixXd J0 = prior.W.transpose();
  Eigen::VectorXd r0 = prior.Z.transpose() * bs;
  if (!J0.allFinite() || !r0.allFinite()) return fail(why, "prior not finite");

  std::vector<BlockInfo> kept;
  std::vector<std::vector<double>> x0;
  for (std::size_t i = drop.size(); i < order_.size(); ++i) {
    const BlockInfo& b = blocks_.at(order_[i]);
    kept.push_back(b);
    x0.emplace_back(b.data, b.data + b.ambient);
  }
  prior_ = std::make_unique<MarginalizationPrior>(std::move(kept), std::move(x0), std::move(J0), std::move(r0));
  return true;
}

}  // namespace gilnav::fgo
