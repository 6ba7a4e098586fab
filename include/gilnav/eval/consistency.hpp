// Filter consistency: the normalised estimation error squared (NEES) of an estimate against a truth,
// from the estimate's reported standard deviations. The trajectory files carry only the ENU sigmas (no
// cross terms), so the covariance is taken as diagonal in ENU: NEES = sum_i (err_i / sd_i)^2. The truth is
// taken as exact. For a consistent estimator NEES ~ chi-square(dof): mean dof, and 95 % of the epochs
// inside the two-sided 95 % interval [chi2(0.025), chi2(0.975)] (and 95 % below the one-sided chi2(0.95)).
#pragma once

#include <Eigen/Core>
#include <optional>

namespace gilnav {

// Quantiles of chi-square(dof) that bound a consistent NEES (Boost.Math through chi_square_quantile).
struct NeesBounds {
  int dof = 0;
  double lower = 0.0;      // chi2(0.025): two-sided 95 %, lower
  double upper = 0.0;      // chi2(0.975): two-sided 95 %, upper
  double one_sided = 0.0;  // chi2(0.95)
  static NeesBounds at_95(int dof);
};

struct NeesStats {
  NeesBounds bounds;
  int epochs = 0;           // epochs with usable sigmas
  int no_sigma_epochs = 0;  // epochs left out: no sigmas, or a sigma that is zero or not finite
  double mean = 0.0;        // mean NEES (0 when epochs == 0)
  double inside_95 = 0.0;   // share of epochs with lower <= NEES <= upper
  double below_95 = 0.0;    // share of epochs with NEES <= one_sided
  // The factor the sigmas would need to be multiplied by for the mean NEES to equal dof: sqrt(mean / dof).
  double sigma_scale() const;
};

// NEES of the first n components of err with a diagonal covariance sd^2; nullopt when a sigma is not
// positive or not finite (or the result is not finite).
std::optional<double> nees_diagonal(const Eigen::Vector3d& err, const Eigen::Vector3d& sd, int n = 3);

// Accumulates per-epoch NEES of one quantity (n components: 3 for position or velocity, 2 for the
// horizontal position).
class NeesAccumulator {
 public:
  explicit NeesAccumulator(int n);
  // One epoch: err with its sigmas, or without them (counted as left out).
  void add(const Eigen::Vector3d& err, const std::optional<Eigen::Vector3d>& sd);
  NeesStats result() const;

 private:
  int n_;
  NeesStats s_;
  double sum_ = 0.0;
  int inside_ = 0, below_ = 0;
};

}  // namespace gilnav
