// ceres::GradientChecker with the tolerance handling the factor tests share: analytic Jacobians against
// Ceres' central differences through the manifolds, compared entry by entry with a relative tolerance on
// entries of size and an absolute one near zero (the checker's own test is relative only: an exact zero
// against 1e-12 of numeric noise fails it). Ceres 2.1's checker differentiates by Ridders' method, starting
// from ridders_initial_step times each ambient parameter's magnitude (Ceres' default 1e-2).
#pragma once

#include <ceres/gradient_checker.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace gilnav::test {

inline bool gradient_check(const ceres::CostFunction& f, const std::vector<const ceres::Manifold*>& manifolds, std::vector<double*> params,
                           double tol, std::string* err, double ridders_initial_step = 1e-2) {
  ceres::NumericDiffOptions nd;
  nd.relative_step_size = 1e-7;
  nd.ridders_relative_initial_step_size = ridders_initial_step;
  ceres::GradientChecker checker(&f, &manifolds, nd);
  ceres::GradientChecker::ProbeResults res;
  checker.Probe(params.data(), tol, &res);
  bool ok = res.return_value;
  for (size_t b = 0; b < res.local_jacobians.size(); ++b) {
    const Eigen::MatrixXd& a = res.local_jacobians[b];
    const Eigen::MatrixXd& nm = res.local_numeric_jacobians[b];
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      for (Eigen::Index j = 0; j < a.cols(); ++j)
        if (std::abs(a(i, j) - nm(i, j)) > tol * std::max(1.0, std::abs(nm(i, j)))) {
          ok = false;
          *err += "block " + std::to_string(b) + " (" + std::to_string(i) + "," + std::to_string(j) + "): analytic " +
                  std::to_string(a(i, j)) + " numeric " + std::to_string(nm(i, j)) + "\n";
        }
  }
  return ok;
}

}  // namespace gilnav::test
