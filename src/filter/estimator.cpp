#include "gilnav/filter/estimator.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>

#include "gilnav/io/lidar_sweep.hpp"
#include "gilnav/io/rinex_obs.hpp"

namespace gilnav {
namespace {

// Two-sided 95 % interval of a chi-square variable with dof degrees of freedom (cached for 1..64).
std::pair<double, double> chi2_interval_95(int dof) {
  struct Table {
    std::pair<double, double> q[65];
    Table() {
      for (int k = 1; k <= 64; ++k) {
        boost::math::chi_squared d(k);
        q[k] = {boost::math::quantile(d, 0.025), boost::math::quantile(d, 0.975)};
      }
    }
  };
  static const Table table;  // thread-safe initialisation
  if (dof >= 1 && dof <= 64) return table.q[dof];
  boost::math::chi_squared d(dof);
  return {boost::math::quantile(d, 0.025), boost::math::quantile(d, 0.975)};
}

}  // namespace

void UpdaterStats::add_nis(double nis, int dof) {
  if (!std::isfinite(nis) || dof <= 0) return;
  nis_sum += nis;
  dof_sum += dof;
  ++nis_count;
  const auto b = chi2_interval_95(dof);
  if (nis >= b.first && nis <= b.second) ++nis_inside_95;
}

void Estimator::feed(const ImuRecord&) { ++ignored_["imu record not used by this mode"]; }
void Estimator::feed(const ObsEpoch&) { ++ignored_["GNSS observation epoch not used by this mode"]; }
void Estimator::feed(const LidarSweep&) { ++ignored_["lidar sweep not used by this mode"]; }
void Estimator::feed(const PositionFix&) { ++ignored_["position fix not used by this mode"]; }

}  // namespace gilnav
