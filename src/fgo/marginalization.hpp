// Marginalisation of parameter blocks out of a Ceres problem by the Schur complement (private to src/fgo).
//
// The sliding-window graph drops its oldest keyframe into a prior over the blocks it shared factors with:
//   1. every factor touching a dropped block is linearised at the blocks' current values, in the tangent
//      spaces (J_tangent = J_ambient * PlusJacobian; a robust loss is applied as Ceres applies it, Triggs'
//      correction r~ = sqrt(rho')/(1 - a) r, J~ = sqrt(rho') (I - a r r'/|r|^2) J with a = 1 - sqrt(1 + 2 |r|^2 rho''/rho')
//      where rho'' > 0, and the plain sqrt(rho') scaling otherwise), so that 0.5 sum rho(|r|^2) is locally
//      0.5 dx' H dx + b' dx + const with H = J'J, b = J'r over all touched blocks (dropped m, kept r);
//   2. minimising over dx_m leaves H* = H_rr - H_rm H_mm^+ H_mr, b* = b_r - H_rm H_mm^+ b_m; H_mm^+ is the
//      pseudo-inverse from its eigendecomposition, eigenvalues below eigenvalue_rel_threshold * the largest
//      dropped (a direction of a dropped block no factor constrains carries no information to the kept ones);
//   3. H* = J0'J0, b* = J0'r0 (eigendecomposition of H*, eigenvalues below the same relative threshold dropped:
//      the prior has as many residuals as H* has rank), and the prior is the cost function
//        r(x) = r0 + J0 (x (-) x0),   x (-) x0 = manifold->Minus(x, x0) per block (x - x0 for a Euclidean block),
//      with x0 the kept blocks' values at marginalisation. J0 stays fixed (first-estimate Jacobians: the prior's
//      linearisation point is x0); Evaluate writes, per block, the ambient Jacobian J0_block * pinv(PlusJacobian(x)),
//      so that Ceres' J_ambient * PlusJacobian(x) gives back J0_block exactly.
// A prior is itself a factor: the next marginalisation takes it with add_factor(prior, nullptr, prior->parameter_blocks()).
#pragma once

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

namespace gilnav::fgo {

// A parameter block as the graph holds it: pointer, ambient size, tangent size, manifold (nullptr: Euclidean,
// ambient == tangent). The manifold is not owned and must outlive any prior made over the block.
struct BlockInfo {
  double* data = nullptr;
  int ambient = 0;
  int tangent = 0;
  const ceres::Manifold* manifold = nullptr;
};

// The prior left by a marginalisation, over the kept blocks (see the top of this file).
class MarginalizationPrior final : public ceres::CostFunction {
 public:
  // kept: the blocks in the prior's parameter order; x0: their ambient values at marginalisation (one vector
  // per block); J0 (rank x sum of tangent sizes), r0 (rank).
  MarginalizationPrior(std::vector<BlockInfo> kept, std::vector<std::vector<double>> x0, Eigen::MatrixXd J0,
                       Eigen::VectorXd r0);

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  // The kept blocks in parameter order (pointers, sizes and manifolds: re-add the prior with these).
  const std::vector<BlockInfo>& blocks() const { return blocks_; }
  std::vector<double*> parameter_blocks() const;
  const std::vector<double>& x0(std::size_t block) const { return x0_[block]; }
  const Eigen::MatrixXd& J0() const { return J0_; }
  const Eigen::VectorXd& r0() const { return r0_; }
  int tangent_size() const { return static_cast<int>(J0_.cols()); }

 private:
  std::vector<BlockInfo> blocks_;
  std::vector<std::vector<double>> x0_;
  std::vector<int> tangent_offset_;
  Eigen::MatrixXd J0_;
  Eigen::VectorXd r0_;
};

class Marginalizer {
 public:
  struct Options {
    // Eigenvalues of H_mm (pseudo-inverse) and of the prior's H* below this times the largest are taken as zero.
    double eigenvalue_rel_threshold = 1e-12;
  };

  Marginalizer() = default;
  explicit Marginalizer(const Options& options) : options_(options) {}

  // A factor touching at least one block to be dropped: the cost function (not owned), the loss (may be null,
  // not owned) and its parameter blocks in the cost function's order.
  void add_factor(const ceres::CostFunction* f, const ceres::LossFunction* loss, const std::vector<double*>& blocks);
  // Every block any added factor touches (sizes, manifolds).
  void add_block(const BlockInfo& b);

  // Linearises, removes `drop` by the Schur complement and keeps the prior over the other touched blocks
  // (prior() / release_prior()). False, with the reason in *why (may be null), when the input is inconsistent
  // (unknown block, size mismatch, a factor touching no dropped block, a dropped block no factor touches), a
  // cost function fails, nothing is kept, the prior carries no information, or a number is not finite.
  bool marginalize(const std::vector<double*>& drop, std::string* why);

  const MarginalizationPrior* prior() const { return prior_.get(); }
  std::unique_ptr<MarginalizationPrior> release_prior() { return std::move(prior_); }

  // Of the last marginalize(): the touched blocks (dropped first, in `drop` order, then the kept ones in the
  // order the factors first touch them) and H, b over their tangent spaces in that order, before the Schur step.
  const std::vector<double*>& order() const { return order_; }
  const Eigen::MatrixXd& information() const { return H_; }
  const Eigen::VectorXd& gradient() const { return b_; }

  // Forget the factors, blocks and the last result (the Marginalizer can then be used again).
  void clear();

 private:
  struct Factor {
    const ceres::CostFunction* cost;
    const ceres::LossFunction* loss;
    std::vector<double*> blocks;
  };
  bool fail(std::string* why, const std::string& reason);

  Options options_;
  std::vector<Factor> factors_;
  std::unordered_map<const double*, BlockInfo> blocks_;
  std::vector<std::string> block_conflicts_;
  std::vector<double*> order_;
  Eigen::MatrixXd H_;
  Eigen::VectorXd b_;
  std::unique_ptr<MarginalizationPrior> prior_;
};

}  // namespace gilnav::fgo
