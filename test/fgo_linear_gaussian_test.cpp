// The factor graph's linear-Gaussian check and the pieces it rests on (src/fgo: marginalization, rotation manifold).
//
// "With linear models and no marginalization the graph's solution equals the Rauch-Tung-Striebel smoother of the
// same model, and the sliding window's marginal equals the filter's covariance, within numerical precision."
// The model: a 3-D constant-velocity state x_k = (p, v) (6), x_{k+1} = F x_k + w (Q, white acceleration), and a
// constant 3-vector measurement bias b shared by all epochs (so that the sliding window's prior spans two blocks
// and is re-marginalised every step): z_k = H_k x_k + G_k b + v (R_k correlated), H_k of 0 to 6 rows, rank
// deficient on most epochs. Priors on x_0 and b. The reference is a Kalman filter + RTS smoother on (x, b).
#include <gtest/gtest.h>

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "../src/fgo/marginalization.hpp"
#include "../src/fgo/rotation_manifold.hpp"
#include "gilnav/core/rotation.hpp"

using namespace gilnav;
using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace {

constexpr int kNx = 6;  // p, v
constexpr int kNb = 3;  // measurement bias
constexpr int kNy = kNx + kNb;

// r = sum_i A_i x_i - c, analytic Jacobians A_i.
class LinearFactor final : public ceres::CostFunction {
 public:
  LinearFactor(std::vector<Eigen::MatrixXd> A, Eigen::VectorXd c) : A_(std::move(A)), c_(std::move(c)) {
    set_num_residuals(static_cast<int>(c_.size()));
    for (const auto& a : A_) mutable_parameter_block_sizes()->push_back(static_cast<int>(a.cols()));
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    Eigen::Map<Eigen::VectorXd> r(residuals, num_residuals());
    r = -c_;
    for (std::size_t i = 0; i < A_.size(); ++i) {
      r += A_[i] * Eigen::Map<const Eigen::VectorXd>(x[i], A_[i].cols());
      if (jacobians != nullptr && jacobians[i] != nullptr) {
        Eigen::Map<RowMajorMatrix> J(jacobians[i], A_[i].rows(), A_[i].cols());
        J = A_[i];
      }
    }
    return true;
  }

 private:
  std::vector<Eigen::MatrixXd> A_;
  Eigen::VectorXd c_;
};

Eigen::MatrixXd gaussian_matrix(std::mt19937* rng, int rows, int cols) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd M(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) M(i, j) = g(*rng);
  return M;
}

Eigen::MatrixXd dense(const ceres::CRSMatrix& crs) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row)
    for (int idx = crs.rows[static_cast<std::size_t>(row)]; idx < crs.rows[static_cast<std::size_t>(row) + 1]; ++idx)
      M(row, crs.cols[static_cast<std::size_t>(idx)]) = crs.values[static_cast<std::size_t>(idx)];
  return M;
}

Eigen::MatrixXd inverse_sqrt_factor(const Eigen::MatrixXd& S) {  // L^-1 with S = L L'
  const Eigen::MatrixXd L = S.llt().matrixL();
  return L.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(S.rows(), S.cols()));
}

struct Epoch {
  Eigen::MatrixXd H, G, R;  // m x 6, m x 3, m x m (m = 0: no measurement)
  Eigen::VectorXd z;
};

struct LinearModel {
  Eigen::MatrixXd F, Q, P0, Pb0;
  Eigen::VectorXd m0, mb0;
  std::vector<Epoch> epochs;

  // Factors, whitened.
  ceres::CostFunction* x0_prior() const { return new LinearFactor({inverse_sqrt_factor(P0)}, inverse_sqrt_factor(P0) * m0); }
  ceres::CostFunction* bias_prior() const { return new LinearFactor({inverse_sqrt_factor(Pb0)}, inverse_sqrt_factor(Pb0) * mb0); }
  ceres::CostFunction* process() const {
    const Eigen::MatrixXd W = inverse_sqrt_factor(Q);
    return new LinearFactor({-W * F, W}, Eigen::VectorXd::Zero(kNx));
  }
  ceres::CostFunction* measurement(const Epoch& e) const {
    const Eigen::MatrixXd W = inverse_sqrt_factor(e.R);
    return new LinearFactor({W * e.H, W * e.G}, W * e.z);
  }
};

LinearModel make_model(int n_epochs, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto randn = [&](int r, int c) { return gaussian_matrix(&rng, r, c); };
  LinearModel m;
  const double dt = 1.0;
  const double q = 0.05;  // white acceleration PSD [m^2/s^3]
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  m.F = Eigen::MatrixXd::Identity(kNx, kNx);
  m.F.topRightCorner(3, 3) = dt * I;
  m.Q.resize(kNx, kNx);
  m.Q << q * dt * dt * dt / 3.0 * I, q * dt * dt / 2.0 * I, q * dt * dt / 2.0 * I, q * dt * I;
  m.m0.resize(kNx);
  m.m0 << 10.0, -5.0, 2.0, 1.0, 0.5, -0.2;
  m.P0 = Eigen::VectorXd((Eigen::VectorXd(kNx) << 4.0, 4.0, 4.0, 1.0, 1.0, 1.0).finished()).asDiagonal();
  m.mb0 = Eigen::VectorXd::Zero(kNb);
  m.Pb0 = 0.25 * Eigen::MatrixXd::Identity(kNb, kNb);

  const Eigen::LLT<Eigen::MatrixXd> Lq(m.Q);
  Eigen::VectorXd x = m.m0 + m.P0.llt().matrixL().toDenseMatrix() * randn(kNx, 1);
  const Eigen::VectorXd b = m.Pb0.llt().matrixL().toDenseMatrix() * randn(kNb, 1);
  for (int k = 0; k < n_epochs; ++k) {
    if (k > 0) x = m.F * x + Lq.matrixL().toDenseMatrix() * randn(kNx, 1);
    Epoch e;
    const int kind = k % 6;
    const int rows = kind == 0 ? 6 : kind == 1 ? 0 : kind == 2 ? 4 : kind;  // 6, 0, 4 (rank 2), 3, 4, 5 rows
    e.H = randn(rows, kNx);
    if (kind == 0) e.H = Eigen::MatrixXd::Identity(6, kNx);
    if (kind == 2) {  // 4 rows of rank 2
      e.H.row(2) = 2.0 * e.H.row(0);
      e.H.row(3) = e.H.row(0) - 0.5 * e.H.row(1);
    }
    e.G = (k % 2 == 0) ? randn(rows, kNb) : Eigen::MatrixXd::Zero(rows, kNb);
    const Eigen::MatrixXd B = 0.3 * randn(rows, rows);
    e.R = B * B.transpose();
    for (int i = 0; i < rows; ++i) e.R(i, i) += std::pow(0.1 + 0.9 * u(rng), 2);
    e.z = e.H * x + e.G * b;
    if (rows > 0) e.z += e.R.llt().matrixL().toDenseMatrix() * randn(rows, 1);
    m.epochs.push_back(e);
  }
  return m;
}

// Kalman filter and RTS smoother on y = (x, b).
struct Reference {
  std::vector<Eigen::VectorXd> y_filt, y_pred, y_smooth;  // y_pred[k] = y_k|k-1 (k >= 1)
  std::vector<Eigen::MatrixXd> P_filt, P_pred, P_smooth;
};

Reference kalman_rts(const LinearModel& m) {
  const int n = static_cast<int>(m.epochs.size());
  Eigen::MatrixXd Fa = Eigen::MatrixXd::Identity(kNy, kNy);
  Fa.topLeftCorner(kNx, kNx) = m.F;
  Eigen::MatrixXd Qa = Eigen::MatrixXd::Zero(kNy, kNy);
  Qa.topLeftCorner(kNx, kNx) = m.Q;
  Reference ref;
  Eigen::VectorXd y(kNy);
  y << m.m0, m.mb0;
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(kNy, kNy);
  P.topLeftCorner(kNx, kNx) = m.P0;
  P.bottomRightCorner(kNb, kNb) = m.Pb0;
  for (int k = 0; k < n; ++k) {
    if (k > 0) {
      y = Fa * y;
      P = Fa * P * Fa.transpose() + Qa;
    }
    ref.y_pred.push_back(y);
    ref.P_pred.push_back(P);
    const Epoch& e = m.epochs[static_cast<std::size_t>(k)];
    if (e.z.size() > 0) {
      Eigen::MatrixXd Ha(e.z.size(), kNy);
      Ha << e.H, e.G;
      const Eigen::MatrixXd S = Ha * P * Ha.transpose() + e.R;
      const Eigen::MatrixXd K = P * Ha.transpose() * S.inverse();
      y += K * (e.z - Ha * y);
      const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(kNy, kNy) - K * Ha;
      P = IKH * P * IKH.transpose() + K * e.R * K.transpose();  // Joseph form
    }
    ref.y_filt.push_back(y);
    ref.P_filt.push_back(P);
  }
  ref.y_smooth.assign(static_cast<std::size_t>(n), Eigen::VectorXd());
  ref.P_smooth.assign(static_cast<std::size_t>(n), Eigen::MatrixXd());
  ref.y_smooth.back() = ref.y_filt.back();
  ref.P_smooth.back() = ref.P_filt.back();
  for (int k = n - 2; k >= 0; --k) {
    const auto i = static_cast<std::size_t>(k);
    const Eigen::MatrixXd C = ref.P_filt[i] * Fa.transpose() * ref.P_pred[i + 1].inverse();
    ref.y_smooth[i] = ref.y_filt[i] + C * (ref.y_smooth[i + 1] - ref.y_pred[i + 1]);
    ref.P_smooth[i] = ref.P_filt[i] + C * (ref.P_smooth[i + 1] - ref.P_pred[i + 1]) * C.transpose();
  }
  return ref;
}

// Errors normalised by the reference's standard deviations.
double mean_error(const Eigen::VectorXd& x, const Eigen::VectorXd& x_ref, const Eigen::MatrixXd& P_ref) {
  return ((x - x_ref).array() / P_ref.diagonal().array().sqrt()).abs().maxCoeff();
}
double cov_error(const Eigen::MatrixXd& P, const Eigen::MatrixXd& P_ref) {
  const Eigen::VectorXd s = P_ref.diagonal().array().sqrt();
  return ((P - P_ref).array() / (s * s.transpose()).array()).abs().maxCoeff();
}

// Bounds. The means come from Ceres' iterations, which accept a step by its measured cost decrease: an error
// of e standard deviations changes the cost by ~e^2/2, invisible below e ~ sqrt(2 eps cost) ~ 4e-8 for these
// costs (~10). Measured: batch 7.3e-12, window up to 1.1e-9 (the first Gauss-Newton step's round-off, which
// later steps cannot resolve); the bound is the brief's 1e-8. The covariances come from one SVD: measured
// 3.2e-13 (batch) and 2.9e-14 (window), bound 1e-11.
constexpr double kMeanBound = 1e-8;
constexpr double kCovBound = 1e-11;

ceres::Solver::Options tight_solver() {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.function_tolerance = 1e-16;
  o.gradient_tolerance = 1e-16;
  o.parameter_tolerance = 1e-16;
  o.max_num_iterations = 100;
  o.initial_trust_region_radius = 1e12;
  o.num_threads = 1;
  return o;
}

// The joint covariances of (x_i, b) for the given states, from ceres::Covariance (one Compute).
bool joint_covariances(ceres::Problem* problem, const std::vector<const double*>& xs, const double* b,
                       std::vector<Eigen::MatrixXd>* P) {
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.num_threads = 1;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> pairs = {{b, b}};
  for (const double* x : xs) {
    pairs.emplace_back(x, x);
    pairs.emplace_back(x, b);
  }
  if (!cov.Compute(pairs, problem)) return false;
  RowMajorMatrix xx(kNx, kNx), xb(kNx, kNb), bb(kNb, kNb);
  cov.GetCovarianceBlock(b, b, bb.data());
  P->clear();
  for (const double* x : xs) {
    cov.GetCovarianceBlock(x, x, xx.data());
    cov.GetCovarianceBlock(x, b, xb.data());
    Eigen::MatrixXd Pi(kNy, kNy);
    Pi << xx, xb, xb.transpose(), bb;
    P->push_back(Pi);
  }
  return true;
}

// Marginalise `oldest` out of a Ceres problem with its factors, as the sliding-window graph does.
bool marginalize_block(ceres::Problem* problem, double* oldest, std::string* why, fgo::MarginalizationPrior** prior_out) {
  fgo::Marginalizer marg;
  std::vector<ceres::ResidualBlockId> ids;
  problem->GetResidualBlocksForParameterBlock(oldest, &ids);
  for (const ceres::ResidualBlockId id : ids) {
    std::vector<double*> blocks;
    problem->GetParameterBlocksForResidualBlock(id, &blocks);
    marg.add_factor(problem->GetCostFunctionForResidualBlock(id), problem->GetLossFunctionForResidualBlock(id), blocks);
    for (double* p : blocks)
      marg.add_block({p, problem->ParameterBlockSize(p), problem->ParameterBlockTangentSize(p), problem->GetManifold(p)});
  }
  if (!marg.marginalize({oldest}, why)) return false;
  std::unique_ptr<fgo::MarginalizationPrior> prior = marg.release_prior();
  const std::vector<double*> kept = prior->parameter_blocks();
  problem->RemoveParameterBlock(oldest);  // with its residual blocks (the problem owned their cost functions)
  *prior_out = prior.get();
  problem->AddResidualBlock(prior.release(), nullptr, kept);
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
TEST(FgoLinearGaussian, BatchGraphEqualsRtsSmoother) {
  const int n = 50;
  const LinearModel model = make_model(n, 20240917u);
  const Reference ref = kalman_rts(model);

  std::vector<Eigen::VectorXd> x(n, Eigen::VectorXd::Zero(kNx));
  Eigen::VectorXd b = Eigen::VectorXd::Zero(kNb);
  ceres::Problem problem;
  problem.AddResidualBlock(model.x0_prior(), nullptr, x[0].data());
  problem.AddResidualBlock(model.bias_prior(), nullptr, b.data());
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (k > 0) problem.AddResidualBlock(model.process(), nullptr, x[i - 1].data(), x[i].data());
    if (model.epochs[i].z.size() > 0) problem.AddResidualBlock(model.measurement(model.epochs[i]), nullptr, x[i].data(), b.data());
  }
  ceres::Solver::Summary summary;
  ceres::Solve(tight_solver(), &problem, &summary);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();

  double max_mean = 0.0;
  double max_filter_gap = 0.0;  // the smoother differs from the filter: the check discriminates
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    Eigen::VectorXd y(kNy);
    y << x[i], b;
    max_mean = std::max(max_mean, mean_error(y, ref.y_smooth[i], ref.P_smooth[i]));
    if (k < n - 1) max_filter_gap = std::max(max_filter_gap, mean_error(y, ref.y_filt[i], ref.P_smooth[i]));
  }

  std::vector<const double*> xs;
  for (const auto& xi : x) xs.push_back(xi.data());
  std::vector<Eigen::MatrixXd> P;
  ASSERT_TRUE(joint_covariances(&problem, xs, b.data(), &P));
  double max_cov = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) max_cov = std::max(max_cov, cov_error(P[i], ref.P_smooth[i]));

  std::printf("[batch] max |x - x_rts| / sigma = %.3g, max |P - P_rts| / (sigma sigma) = %.3g, filter gap %.3g sigma, %d iterations\n",
              max_mean, max_cov, max_filter_gap, static_cast<int>(summary.iterations.size()));
  EXPECT_LT(max_mean, kMeanBound);
  EXPECT_LT(max_cov, kCovBound);
  EXPECT_GT(max_filter_gap, 0.1);
}

TEST(FgoLinearGaussian, SlidingWindowEqualsKalmanFilter) {
  const int n = 50;
  const std::size_t window = 5;
  const LinearModel model = make_model(n, 777u);
  const Reference ref = kalman_rts(model);

  std::vector<Eigen::VectorXd> x(n, Eigen::VectorXd::Zero(kNx));
  Eigen::VectorXd b = Eigen::VectorXd::Zero(kNb);
  ceres::Problem::Options po;
  po.enable_fast_removal = true;
  ceres::Problem problem(po);
  problem.AddResidualBlock(model.x0_prior(), nullptr, x[0].data());
  problem.AddResidualBlock(model.bias_prior(), nullptr, b.data());
  std::size_t oldest = 0;
  int marginalizations = 0;
  double max_mean = 0.0;
  double max_cov = 0.0;
  double max_smoother_gap = 0.0;  // the window's oldest state is not the filter's: the check discriminates
  int prior_rows = 0;
  std::mt19937 perturb(99u);
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (k > 0) {
      x[i] = model.F * x[i - 1];
      problem.AddResidualBlock(model.process(), nullptr, x[i - 1].data(), x[i].data());
    }
    if (model.epochs[i].z.size() > 0) problem.AddResidualBlock(model.measurement(model.epochs[i]), nullptr, x[i].data(), b.data());
    ceres::Solver::Summary summary;
    ceres::Solve(tight_solver(), &problem, &summary);
    ASSERT_TRUE(summary.IsSolutionUsable()) << "epoch " << k << ": " << summary.BriefReport();

    Eigen::VectorXd y(kNy);
    y << x[i], b;
    const double e_mean = mean_error(y, ref.y_filt[i], ref.P_filt[i]);
    std::vector<Eigen::MatrixXd> P;
    ASSERT_TRUE(joint_covariances(&problem, {x[i].data()}, b.data(), &P)) << "epoch " << k;
    const double e_cov = cov_error(P[0], ref.P_filt[i]);
    EXPECT_LT(e_mean, kMeanBound) << "epoch " << k;
    EXPECT_LT(e_cov, kCovBound) << "epoch " << k;
    max_mean = std::max(max_mean, e_mean);
    max_cov = std::max(max_cov, e_cov);
    if (i - oldest + 1 >= 2) {
      Eigen::VectorXd y_old(kNy);
      y_old << x[oldest], b;
      max_smoother_gap = std::max(max_smoother_gap, mean_error(y_old, ref.y_filt[oldest], ref.P_filt[oldest]));
    }

    if (i - oldest + 1 == window) {
      // Marginalise off the optimum: with linear models the prior is exact at any linearisation point, and
      // there the gradient of the dropped block is not zero (at the optimum the b_m terms of the Schur step vanish).
      std::normal_distribution<double> g(0.0, 0.3);
      for (std::size_t j = oldest; j <= i; ++j)
        for (int c = 0; c < kNx; ++c) x[j][c] += g(perturb);
      for (int c = 0; c < kNb; ++c) b[c] += g(perturb);
      std::string why;
      fgo::MarginalizationPrior* prior = nullptr;
      ASSERT_TRUE(marginalize_block(&problem, x[oldest].data(), &why, &prior)) << "epoch " << k << ": " << why;
      // The prior spans the next state and the bias (9 tangent dimensions, full rank), in the order the
      // factors first touched them.
      ASSERT_EQ(prior->blocks().size(), 2u);
      const std::vector<double*> kept = prior->parameter_blocks();
      EXPECT_TRUE((kept == std::vector<double*>{x[oldest + 1].data(), b.data()}) ||
                  (kept == std::vector<double*>{b.data(), x[oldest + 1].data()}));
      prior_rows = prior->num_residuals();
      ++oldest;
      ++marginalizations;
    }
  }
  std::printf("[window %zu] %d marginalizations, prior rank %d; max |x - x_kf| / sigma = %.3g, max |P - P_kf| / (sigma sigma) = %.3g; "
              "oldest-state gap to the filter %.3g sigma\n",
              window, marginalizations, prior_rows, max_mean, max_cov, max_smoother_gap);
  EXPECT_EQ(marginalizations, n - static_cast<int>(window) + 1);
  EXPECT_EQ(prior_rows, kNx + kNb);
  EXPECT_GT(max_smoother_gap, 0.1);
}

// ---------------------------------------------------------------------------------------------------------
namespace {

Eigen::Quaterniond random_unit_quaternion(std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Quaterniond q(g(*rng), g(*rng), g(*rng), g(*rng));
  return q.normalized();
}

// r = (R(q) a + t - y) / sigma (or W (...)): a rotated point, rotation q on LeftQuaternionManifold, translation t.
// convention_right: a deliberately wrong Jacobian (right perturbation) for the checker to reject.
class RotatedPointFactor final : public ceres::SizedCostFunction<3, 4, 3> {
 public:
  RotatedPointFactor(const Eigen::Vector3d& a, const Eigen::Vector3d& y, double sigma, bool convention_right = false)
      : a_(a), y_(y), W_(Eigen::Matrix3d::Identity() / sigma), right_(convention_right) {}
  // r = W (R(q) a + t - y) with a full whitening matrix W.
  RotatedPointFactor(const Eigen::Vector3d& a, const Eigen::Vector3d& y, const Eigen::Matrix3d& W, bool convention_right)
      : a_(a), y_(y), W_(W), right_(convention_right) {}
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Eigen::Quaterniond> q(x[0]);
    const Eigen::Map<const Eigen::Vector3d> t(x[1]);
    const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
    const Eigen::Vector3d Ra = R * a_;
    Eigen::Map<Eigen::Vector3d> r(residuals);
    r = W_ * (Ra + t - y_);
    if (jacobians == nullptr) return true;
    if (jacobians[0] != nullptr) {
      // Left: R(exp(d) q) a = (I + [d]x) R a -> d r / d d = -[R a]x / sigma.
      const Eigen::Matrix3d J_tangent = W_ * (right_ ? Eigen::Matrix3d(-R * skew(a_)) : Eigen::Matrix3d(-skew(Ra)));
      fgo::tangent_to_ambient_jacobian<3>(x[0], J_tangent, jacobians[0]);
    }
    if (jacobians[1] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Jt(jacobians[1]);
      Jt = W_;
    }
    return true;
  }

 private:
  Eigen::Vector3d a_, y_;
  Eigen::Matrix3d W_;
  bool right_;
};

}  // namespace

TEST(RotationManifold, PlusMinusConventionAndJacobians) {
  std::mt19937 rng(5u);
  const fgo::LeftQuaternionManifold man;
  double max_roundtrip = 0.0, max_plus_jac = 0.0, max_minus_jac = 0.0, max_inverse = 0.0, max_convention = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Quaterniond q = random_unit_quaternion(&rng);
    const Eigen::Vector3d d = 0.8 * Eigen::Vector3d(std::sin(trial), std::cos(1.3 * trial), 0.5);
    Eigen::Quaterniond qd;
    ASSERT_TRUE(man.Plus(q.coeffs().data(), d.data(), qd.coeffs().data()));
    // The INS convention: R_true = so3_exp(dtheta) R.
    max_convention = std::max(max_convention, (qd.toRotationMatrix() - so3_exp(d) * q.toRotationMatrix()).norm());
    Eigen::Vector3d back;
    ASSERT_TRUE(man.Minus(qd.coeffs().data(), q.coeffs().data(), back.data()));
    max_roundtrip = std::max(max_roundtrip, (back - d).norm());

    Eigen::Matrix<double, 4, 3, Eigen::RowMajor> P;
    Eigen::Matrix<double, 3, 4, Eigen::RowMajor> M;
    ASSERT_TRUE(man.PlusJacobian(q.coeffs().data(), P.data()));
    ASSERT_TRUE(man.MinusJacobian(q.coeffs().data(), M.data()));
    max_inverse = std::max(max_inverse, (M * P - Eigen::Matrix3d::Identity()).norm());
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[j] = h;
      Eigen::Quaterniond qp, qm;
      man.Plus(q.coeffs().data(), e.data(), qp.coeffs().data());
      const Eigen::Vector3d me = -e;
      man.Plus(q.coeffs().data(), me.data(), qm.coeffs().data());
      max_plus_jac = std::max(max_plus_jac, ((qp.coeffs() - qm.coeffs()) / (2 * h) - P.col(j)).norm());
    }
    for (int j = 0; j < 4; ++j) {  // d Minus(y, q) / d y at y = q
      Eigen::Vector4d yp = q.coeffs(), ym = q.coeffs();
      yp[j] += h;
      ym[j] -= h;
      Eigen::Vector3d mp, mm;
      man.Minus(yp.data(), q.coeffs().data(), mp.data());
      man.Minus(ym.data(), q.coeffs().data(), mm.data());
      max_minus_jac = std::max(max_minus_jac, ((mp - mm) / (2 * h) - M.col(j)).norm());
    }
  }
  std::printf("[manifold] convention %.3g, Minus(Plus) %.3g, PlusJacobian vs FD %.3g, MinusJacobian vs FD %.3g, |M P - I| %.3g\n",
              max_convention, max_roundtrip, max_plus_jac, max_minus_jac, max_inverse);
  EXPECT_LT(max_convention, 1e-14);
  EXPECT_LT(max_roundtrip, 1e-13);
  EXPECT_LT(max_plus_jac, 1e-9);
  EXPECT_LT(max_minus_jac, 1e-9);
  EXPECT_LT(max_inverse, 1e-14);
}

TEST(RotationManifold, GradientCheckerAcceptsTangentWrittenJacobian) {
  std::mt19937 rng(11u);
  const fgo::LeftQuaternionManifold man;
  const std::vector<const ceres::Manifold*> manifolds = {&man, nullptr};
  double max_rel = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Quaterniond q = random_unit_quaternion(&rng);
    const Eigen::Vector3d t(1.0 + trial, -2.0, 0.3 * trial);
    // A full whitening matrix: no Jacobian entry is structurally zero (the checker's relative error of an entry
    // that is zero up to round-off is meaningless).
    std::normal_distribution<double> g(0.0, 1.0);
    Eigen::Matrix3d W;
    for (int i = 0; i < 9; ++i) W(i / 3, i % 3) = g(rng) + (i % 4 == 0 ? 3.0 : 0.0);
    const RotatedPointFactor f(Eigen::Vector3d(3.0, -1.0, 2.0 + trial), Eigen::Vector3d(0.5, 0.1, -0.2), W, false);
    const ceres::GradientChecker checker(&f, &manifolds, ceres::NumericDiffOptions());
    const double* params[] = {q.coeffs().data(), t.data()};
    ceres::GradientChecker::ProbeResults res;
    EXPECT_TRUE(checker.Probe(params, 1e-7, &res)) << res.error_log;
    max_rel = std::max(max_rel, res.maximum_relative_error);
    // The same residual with a right-perturbation Jacobian is rejected.
    const RotatedPointFactor wrong(Eigen::Vector3d(3.0, -1.0, 2.0 + trial), Eigen::Vector3d(0.5, 0.1, -0.2), W, true);
    const ceres::GradientChecker wrong_checker(&wrong, &manifolds, ceres::NumericDiffOptions());
    ceres::GradientChecker::ProbeResults wrong_res;
    EXPECT_FALSE(wrong_checker.Probe(params, 1e-7, &wrong_res));
  }
  std::printf("[gradient checker] max relative error %.3g\n", max_rel);
  EXPECT_LT(max_rel, 1e-7);
}

// ---------------------------------------------------------------------------------------------------------
namespace {

struct PointSet {
  std::vector<Eigen::Vector3d> a, y;
  double sigma = 0.1;
};

// Tangent Jacobians (left perturbation of q, then t) and residual of one rotated-point factor.
void point_linearization(const Eigen::Quaterniond& q, const Eigen::Vector3d& t, const Eigen::Vector3d& a, const Eigen::Vector3d& y,
                         double sigma, Eigen::Matrix3d* Jq, Eigen::Matrix3d* Jt, Eigen::Vector3d* r) {
  const Eigen::Vector3d Ra = q.toRotationMatrix() * a;
  *Jq = -skew(Ra) / sigma;
  *Jt = Eigen::Matrix3d::Identity() / sigma;
  *r = (Ra + t - y) / sigma;
}

}  // namespace

TEST(Marginalization, RotationBlockKeptPriorIsAffineInTheTangent) {
  std::mt19937 rng(3u);
  std::normal_distribution<double> g(0.0, 1.0);
  const fgo::LeftQuaternionManifold man;
  const Eigen::Quaterniond q_true = random_unit_quaternion(&rng);
  const Eigen::Vector3d t_true(1.0, 2.0, 3.0);
  PointSet pts;
  for (const Eigen::Vector3d& a : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 2, 0), Eigen::Vector3d(0, 0, 3), Eigen::Vector3d(1, 1, -1)}) {
    pts.a.push_back(a);
    pts.y.push_back(q_true * a + t_true + 0.05 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
  }
  // The linearisation point is off the optimum (r0 != 0).
  const Eigen::Vector3d dq_err(0.02, -0.01, 0.03);
  Eigen::Quaterniond q;
  man.Plus(q_true.coeffs().data(), dq_err.data(), q.coeffs().data());
  Eigen::Vector3d t = t_true + Eigen::Vector3d(0.1, -0.05, 0.02);
  const Eigen::Vector3d t_prior(1.05, 1.9, 3.1);
  const double sigma_t = 0.5;

  std::vector<std::unique_ptr<ceres::CostFunction>> owned;
  fgo::Marginalizer marg;
  for (std::size_t i = 0; i < pts.a.size(); ++i) {
    owned.push_back(std::make_unique<RotatedPointFactor>(pts.a[i], pts.y[i], pts.sigma));
    marg.add_factor(owned.back().get(), nullptr, {q.coeffs().data(), t.data()});
  }
  owned.push_back(std::make_unique<LinearFactor>(std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Identity(3, 3) / sigma_t},
                                                 Eigen::VectorXd(t_prior / sigma_t)));
  marg.add_factor(owned.back().get(), nullptr, {t.data()});
  marg.add_block({q.coeffs().data(), 4, 3, &man});
  marg.add_block({t.data(), 3, 3, nullptr});
  std::string why;
  ASSERT_TRUE(marg.marginalize({t.data()}, &why)) << why;
  const fgo::MarginalizationPrior& prior = *marg.prior();
  ASSERT_EQ(prior.blocks().size(), 1u);
  EXPECT_EQ(prior.blocks()[0].data, q.coeffs().data());
  EXPECT_EQ(prior.blocks()[0].manifold, &man);
  ASSERT_EQ(prior.num_residuals(), 3);

  // Independent: H, b over (t, q) from the analytic tangent Jacobians, the Schur complement with a full inverse.
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(6, 6);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(6);
  for (std::size_t i = 0; i < pts.a.size(); ++i) {
    Eigen::Matrix3d Jq, Jt;
    Eigen::Vector3d r;
    point_linearization(q, t, pts.a[i], pts.y[i], pts.sigma, &Jq, &Jt, &r);
    Eigen::Matrix<double, 3, 6> J;
    J << Jt, Jq;
    H += J.transpose() * J;
    b += J.transpose() * r;
  }
  H.topLeftCorner(3, 3) += Eigen::Matrix3d::Identity() / (sigma_t * sigma_t);
  b.head(3) += (t - t_prior) / (sigma_t * sigma_t);
  const Eigen::Matrix3d Htt_inv = H.topLeftCorner(3, 3).inverse();
  const Eigen::Matrix3d H_star = H.bottomRightCorner(3, 3) - H.bottomLeftCorner(3, 3) * Htt_inv * H.topRightCorner(3, 3);
  const Eigen::Vector3d b_star = b.tail(3) - H.bottomLeftCorner(3, 3) * Htt_inv * b.head(3);
  const double e_H = (marg.information() - H).norm() / H.norm();
  const double e_Hs = (prior.J0().transpose() * prior.J0() - H_star).norm() / H_star.norm();
  const double e_bs = (prior.J0().transpose() * prior.r0() - b_star).norm() / b_star.norm();
  EXPECT_LT(e_H, 1e-13);
  EXPECT_LT(e_Hs, 1e-12);
  EXPECT_LT(e_bs, 1e-12);
  EXPECT_GT(prior.r0().norm(), 1.0);

  // At x0 the prior returns r0, at x0 (+) d it returns r0 + J0 d (for small and large d).
  Eigen::Vector3d r_at;
  const double* at_x0[] = {prior.x0(0).data()};
  ASSERT_TRUE(prior.Evaluate(at_x0, r_at.data(), nullptr));
  const double e_r0 = (r_at - prior.r0()).norm();
  EXPECT_LT(e_r0, 1e-15);
  double e_affine = 0.0;
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(1e-3, -2e-3, 5e-4), Eigen::Vector3d(0.3, -0.4, 0.2), Eigen::Vector3d(-1.0, 1.5, 0.7)}) {
    Eigen::Vector4d xd;
    man.Plus(prior.x0(0).data(), d.data(), xd.data());
    const double* at[] = {xd.data()};
    ASSERT_TRUE(prior.Evaluate(at, r_at.data(), nullptr));
    e_affine = std::max(e_affine, (r_at - (prior.r0() + prior.J0() * d)).norm() / (prior.J0() * d).norm());
  }
  EXPECT_LT(e_affine, 1e-12);

  // At x0 the first-estimate Jacobian is the true one: GradientChecker accepts the prior there.
  const std::vector<const ceres::Manifold*> manifolds = {&man};
  const ceres::GradientChecker checker(&prior, &manifolds, ceres::NumericDiffOptions());
  ceres::GradientChecker::ProbeResults res;
  EXPECT_TRUE(checker.Probe(at_x0, 1e-7, &res)) << res.error_log;

  // Chained: the prior is a factor of the next marginalisation, which drops q (now moved off x0) against a
  // second translation t2; the prior's ambient Jacobian times PlusJacobian gives back J0 at any q.
  const Eigen::Vector3d d_move(0.05, 0.02, -0.04);
  man.Plus(prior.x0(0).data(), d_move.data(), q.coeffs().data());
  Eigen::Vector3d t2(0.5, 0.5, 0.5);
  fgo::Marginalizer marg2;
  marg2.add_factor(&prior, nullptr, prior.parameter_blocks());
  for (std::size_t i = 0; i < 2; ++i) {
    owned.push_back(std::make_unique<RotatedPointFactor>(pts.a[i], pts.y[i] - t_true + t2, pts.sigma));
    marg2.add_factor(owned.back().get(), nullptr, {q.coeffs().data(), t2.data()});
  }
  marg2.add_block({q.coeffs().data(), 4, 3, &man});
  marg2.add_block({t2.data(), 3, 3, nullptr});
  ASSERT_TRUE(marg2.marginalize({q.coeffs().data()}, &why)) << why;
  Eigen::MatrixXd H2 = Eigen::MatrixXd::Zero(6, 6);  // over (q, t2)
  Eigen::VectorXd b2 = Eigen::VectorXd::Zero(6);
  const Eigen::Vector3d r_prior = prior.r0() + prior.J0() * d_move;
  H2.topLeftCorner(3, 3) = prior.J0().transpose() * prior.J0();
  b2.head(3) = prior.J0().transpose() * r_prior;
  for (std::size_t i = 0; i < 2; ++i) {
    Eigen::Matrix3d Jq, Jt;
    Eigen::Vector3d r;
    point_linearization(q, t2, pts.a[i], pts.y[i] - t_true + t2, pts.sigma, &Jq, &Jt, &r);
    Eigen::Matrix<double, 3, 6> J;
    J << Jq, Jt;
    H2 += J.transpose() * J;
    b2 += J.transpose() * r;
  }
  const double e_H2 = (marg2.information() - H2).norm() / H2.norm();
  const double e_b2 = (marg2.gradient() - b2).norm() / b2.norm();
  EXPECT_LT(e_H2, 1e-13);
  EXPECT_LT(e_b2, 1e-13);
  ASSERT_NE(marg2.prior(), nullptr);
  EXPECT_EQ(marg2.prior()->blocks()[0].data, t2.data());
  std::printf("[rotation marginalization] H %.3g, H* %.3g, b* %.3g, r(x0) - r0 %.3g, affine in tangent %.3g, "
              "checker %.3g; chained H %.3g b %.3g\n",
              e_H, e_Hs, e_bs, e_r0, e_affine, res.maximum_relative_error, e_H2, e_b2);
}

TEST(Marginalization, RankDeficientDroppedBlockUsesThePseudoInverse) {
  // The dropped block d: no factor constrains d[2]. The Schur complement must equal the one over d[0], d[1] only.
  std::mt19937 rng(9u);
  const auto randn = [&](int r, int c) { return gaussian_matrix(&rng, r, c); };
  Eigen::VectorXd d = randn(3, 1), k = randn(3, 1);
  std::vector<std::unique_ptr<LinearFactor>> factors;
  fgo::Marginalizer marg;
  Eigen::MatrixXd A_all(0, 6);
  Eigen::VectorXd c_all(0);
  for (int f = 0; f < 2; ++f) {
    Eigen::MatrixXd Ad = 1e3 * randn(4, 3), Ak = randn(4, 3);  // badly scaled on purpose
    Ad.col(2).setZero();
    const Eigen::VectorXd c = randn(4, 1);
    factors.push_back(std::make_unique<LinearFactor>(std::vector<Eigen::MatrixXd>{Ad, Ak}, c));
    marg.add_factor(factors.back().get(), nullptr, {d.data(), k.data()});
    A_all.conservativeResize(A_all.rows() + 4, 6);
    A_all.bottomRows(4) << Ad, Ak;
    c_all.conservativeResize(c_all.size() + 4);
    c_all.tail(4) = c;
  }
  marg.add_block({d.data(), 3, 3, nullptr});
  marg.add_block({k.data(), 3, 3, nullptr});
  std::string why;
  ASSERT_TRUE(marg.marginalize({d.data()}, &why)) << why;
  // Reference: drop the unconstrained column, invert the 2x2.
  Eigen::VectorXd x(6);
  x << d, k;
  const Eigen::VectorXd r = A_all * x - c_all;
  Eigen::MatrixXd A_red(A_all.rows(), 5);
  A_red << A_all.leftCols(2), A_all.rightCols(3);
  const Eigen::MatrixXd H = A_red.transpose() * A_red;
  const Eigen::VectorXd b = A_red.transpose() * r;
  const Eigen::Matrix2d Hmm_inv = H.topLeftCorner(2, 2).inverse();
  const Eigen::Matrix3d H_star = H.bottomRightCorner(3, 3) - H.bottomLeftCorner(3, 2) * Hmm_inv * H.topRightCorner(2, 3);
  const Eigen::Vector3d b_star = b.tail(3) - H.bottomLeftCorner(3, 2) * Hmm_inv * b.head(2);
  const fgo::MarginalizationPrior& prior = *marg.prior();
  const double e_H = (prior.J0().transpose() * prior.J0() - H_star).norm() / H_star.norm();
  const double e_b = (prior.J0().transpose() * prior.r0() - b_star).norm() / b_star.norm();
  std::printf("[rank-deficient drop] prior rank %d, H* %.3g, b* %.3g\n", prior.num_residuals(), e_H, e_b);
  EXPECT_EQ(prior.num_residuals(), 3);
  EXPECT_LT(e_H, 1e-9);
  EXPECT_LT(e_b, 1e-9);
}

namespace {
// rho(s) = s + s^2 / 4: rho'' > 0, where Ceres applies Triggs' full correction.
class GrowingLoss final : public ceres::LossFunction {
 public:
  void Evaluate(double s, double rho[3]) const override {
    rho[0] = s + 0.25 * s * s;
    rho[1] = 1.0 + 0.5 * s;
    rho[2] = 0.5;
  }
};
}  // namespace

TEST(Marginalization, RobustLossesLineariseAsCeresDoes) {
  std::mt19937 rng(21u);
  const auto randn = [&](int r, int c) { return gaussian_matrix(&rng, r, c); };
  Eigen::VectorXd a = randn(2, 1), c = randn(2, 1);
  ceres::CauchyLoss cauchy(0.5);  // residuals ~ several: outlier region, rho'' < 0
  ceres::HuberLoss huber(100.0);  // inlier region: rho'' = 0
  GrowingLoss growing;
  const std::vector<const ceres::LossFunction*> losses = {&cauchy, &huber, &growing, nullptr};
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  std::vector<std::unique_ptr<LinearFactor>> factors;
  fgo::Marginalizer marg;
  for (const ceres::LossFunction* loss : losses) {
    factors.push_back(std::make_unique<LinearFactor>(std::vector<Eigen::MatrixXd>{randn(3, 2), randn(3, 2)}, 3.0 * randn(3, 1)));
    marg.add_factor(factors.back().get(), loss, {a.data(), c.data()});
    problem.AddResidualBlock(factors.back().get(), const_cast<ceres::LossFunction*>(loss), a.data(), c.data());
  }
  marg.add_block({a.data(), 2, 2, nullptr});
  marg.add_block({c.data(), 2, 2, nullptr});
  std::string why;
  ASSERT_TRUE(marg.marginalize({a.data()}, &why)) << why;

  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = {a.data(), c.data()};
  double cost = 0.0;
  std::vector<double> residuals, gradient;
  ceres::CRSMatrix crs;
  ASSERT_TRUE(problem.Evaluate(eo, &cost, &residuals, &gradient, &crs));
  const Eigen::MatrixXd J = dense(crs);
  const Eigen::MatrixXd H = J.transpose() * J;
  const Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(gradient.data(), 4);
  const double e_H = (marg.information() - H).norm() / H.norm();
  const double e_b = (marg.gradient() - b).norm() / b.norm();
  // Without the losses H would differ: the check sees them.
  ceres::Problem::EvaluateOptions plain = eo;
  plain.apply_loss_function = false;
  ceres::CRSMatrix crs_plain;
  ASSERT_TRUE(problem.Evaluate(plain, &cost, nullptr, nullptr, &crs_plain));
  const Eigen::MatrixXd Jp = dense(crs_plain);
  const double loss_effect = (Jp.transpose() * Jp - H).norm() / H.norm();
  std::printf("[robust losses] H vs Ceres %.3g, b vs Ceres %.3g (the losses change H by %.3g)\n", e_H, e_b, loss_effect);
  EXPECT_LT(e_H, 1e-14);
  EXPECT_LT(e_b, 1e-14);
  EXPECT_GT(loss_effect, 0.1);
}

TEST(Marginalization, RejectsInconsistentInputWithAReason) {
  Eigen::VectorXd d = Eigen::VectorXd::Ones(2), k = Eigen::VectorXd::Ones(2), other = Eigen::VectorXd::Ones(2);
  const LinearFactor on_d({Eigen::MatrixXd::Identity(2, 2)}, Eigen::VectorXd::Zero(2));
  const LinearFactor on_dk({Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(2, 2)}, Eigen::VectorXd::Zero(2));
  const LinearFactor blind_k({Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Zero(2, 2)}, Eigen::VectorXd::Zero(2));
  const LinearFactor on_k({Eigen::MatrixXd::Identity(2, 2)}, Eigen::VectorXd::Zero(2));
  const auto run = [&](const std::vector<std::pair<const ceres::CostFunction*, std::vector<double*>>>& fs, bool add_blocks) {
    fgo::Marginalizer m;
    for (const auto& [f, blocks] : fs) {
      m.add_factor(f, nullptr, blocks);
      if (add_blocks)
        for (double* p : blocks) m.add_block({p, 2, 2, nullptr});
    }
    std::string why;
    EXPECT_FALSE(m.marginalize({d.data()}, &why));
    EXPECT_EQ(m.prior(), nullptr);
    return why;
  };
  EXPECT_NE(run({{&on_d, {d.data()}}}, true).find("nothing is kept"), std::string::npos);
  EXPECT_NE(run({{&on_dk, {d.data(), k.data()}}}, false).find("not added"), std::string::npos);
  EXPECT_NE(run({{&on_dk, {d.data(), k.data()}}, {&on_k, {other.data()}}}, true).find("touches no dropped block"), std::string::npos);
  EXPECT_NE(run({{&blind_k, {d.data(), k.data()}}}, true).find("no information"), std::string::npos);
  d[0] = std::nan("");
  EXPECT_NE(run({{&on_dk, {d.data(), k.data()}}}, true).find("not finite"), std::string::npos);
  d[0] = 1.0;
  // A consistent input succeeds (the cases above fail for their own reason).
  fgo::Marginalizer ok;
  ok.add_factor(&on_dk, nullptr, {d.data(), k.data()});
  ok.add_factor(&on_d, nullptr, {d.data()});
  ok.add_block({d.data(), 2, 2, nullptr});
  ok.add_block({k.data(), 2, 2, nullptr});
  std::string why;
  EXPECT_TRUE(ok.marginalize({d.data()}, &why)) << why;
}
