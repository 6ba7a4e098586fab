#include "gilnav/core/chi_square.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <string>

#include "gilnav/core/error.hpp"

namespace gilnav {

double chi_square_quantile(double p, int dof) {
  if (!(p > 0.0 && p < 1.0)) throw Error("chi-square quantile: probability must be in (0, 1), got " + std::to_string(p));
  if (dof < 1) throw Error("chi-square quantile: degrees of freedom must be >= 1, got " + std::to_string(dof));
  return boost::math::quantile(boost::math::chi_squared_distribution<double>(dof), p);
}

ChiSquareGate::ChiSquareGate(double probability) : p_(probability) {
  table_[0] = 0.0;
  for (int k = 1; k <= 200; ++k) table_[k] = chi_square_quantile(p_, k);
}

double ChiSquareGate::threshold(int dof) const {
  if (dof >= 1 && dof <= 200) return table_[dof];
  return chi_square_quantile(p_, dof);
}

}  // namespace gilnav
