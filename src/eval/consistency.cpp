#include "gilnav/eval/consistency.hpp"

#include <cmath>

#include "gilnav/core/chi_square.hpp"

namespace gilnav {

NeesBounds NeesBounds::at_95(int dof) {
  NeesBounds b;
  b.dof = dof;
  b.lower = chi_square_quantile(0.025, dof);
  b.upper = chi_square_quantile(0.975, dof);
  b.one_sided = chi_square_quantile(0.95, dof);
  return b;
}

double NeesStats::sigma_scale() const { return bounds.dof > 0 ? std::sqrt(mean / bounds.dof) : 0.0; }

std::optional<double> nees_diagonal(const Eigen::Vector3d& err, const Eigen::Vector3d& sd, int n) {
  double q = 0.0;
  for (int i = 0; i < n; ++i) {
    if (!(sd[i] > 0.0) || !std::isfinite(sd[i])) return std::nullopt;
    const double z = err[i] / sd[i];
    q += z * z;
  }
  if (!std::isfinite(q)) return std::nullopt;
  return q;
}

NeesAccumulator::NeesAccumulator(int n) : n_(n) { s_.bounds = NeesBounds::at_95(n); }

void NeesAccumulator::add(const Eigen::Vector3d& err, const std::optional<Eigen::Vector3d>& sd) {
  const std::optional<double> q = sd ? nees_diagonal(err, *sd, n_) : std::nullopt;
  if (!q) {
    ++s_.no_sigma_epochs;
    return;
  }
  ++s_.epochs;
  sum_ += *q;
  if (*q >= s_.bounds.lower && *q <= s_.bounds.upper) ++inside_;
  if (*q <= s_.bounds.one_sided) ++below_;
}

NeesStats NeesAccumulator::result() const {
  NeesStats r = s_;
  if (r.epochs > 0) {
    r.mean = sum_ / r.epochs;
    r.inside_95 = static_cast<double>(inside_) / r.epochs;
    r.below_95 = static_cast<double>(below_) / r.epochs;
  }
  return r;
}

}  // namespace gilnav
