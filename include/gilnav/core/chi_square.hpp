// Chi-square quantiles for innovation gating (Boost.Math inside the .cpp; dof 1..200 cached).
#pragma once

namespace gilnav {

// Value x with P(X <= x) = p for X ~ chi-square(dof). p in (0, 1), dof >= 1.
// Throws Error for arguments outside that range.
double chi_square_quantile(double p, int dof);

// Fast path for the gating probability used by a filter: a table of quantiles for dof 1..200 at one p.
class ChiSquareGate {
 public:
  explicit ChiSquareGate(double probability = 0.999);
  double probability() const { return p_; }
  double threshold(int dof) const;  // dof > 200 falls back to the slow path
  // True when the normalised innovation squared passes (is below the threshold).
  bool pass(double nis, int dof) const { return nis <= threshold(dof); }

 private:
  double p_;
  double table_[201];
};

}  // namespace gilnav
