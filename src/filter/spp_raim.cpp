// RAIM fault detection and exclusion for the SPP solver: a global chi-square test on the weighted
// residuals (Sturza 1988; Brown 1992), then exclusion of one satellite at a time, either by trying
// each (the exclusion that leaves the smallest chi-square per degree of freedom), by Baarda's data
// snooping (the largest normalized residual) or by the largest positive normalized residual (urban
// NLOS), while the test fails and redundancy remains.
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "gilnav/core/chi_square.hpp"
#include "gilnav/filter/spp.hpp"
#include "spp_meas.hpp"

namespace gilnav {
namespace {

// Measurements used minus unknowns (position and one clock per system present) of a solution.
int redundancy(const SppSolution& s) {
  return s.num_used - 3 - static_cast<int>(std::count(s.has_clock.begin(), s.has_clock.end(), true));
}

}  // namespace

int SppSolver::best_single_exclusion(const std::vector<Meas>& meas, const GpsTime& t, const Eigen::Vector3d& p_start,
                                     const SppSolution& sol_start, int min_dof, SppSolution* best_sol,
                                     Eigen::Vector3d* best_p) const {
  int best = -1;
  double best_norm = 1e300;
  for (size_t i = 0; i < meas.size(); ++i) {
    if (!meas[i].active) continue;
    std::vector<Meas>& trial = trial_meas_;  // (work buffers: no allocation per trial)
    trial = meas;
    trial[i].active = false;
    SppSolution& s2 = trial_sol_;
    s2 = sol_start;
    Eigen::Vector3d p2 = p_start;
    if (!least_squares(trial, t, p2, s2) || redundancy(s2) < min_dof) continue;
    const double norm = s2.chi2 / std::max(1, redundancy(s2));
    if (norm < best_norm) {
      best_norm = norm;
      best = static_cast<int>(i);
      if (best_sol) std::swap(*best_sol, s2);  // (s2 is overwritten by the next trial)
      if (best_p) *best_p = p2;
    }
  }
  return best;
}

bool SppSolver::exclude_for_convergence(std::vector<Meas>& meas, const GpsTime& t, const Eigen::Vector3d& p_start,
                                        const SppSolution& sol_start, Eigen::Vector3d& p, SppSolution& sol) const {
  if (opt_.max_exclusions < 1) return false;
  SppSolution& best_sol = best_sol_;
  Eigen::Vector3d best_p = p_start;
  const int best = best_single_exclusion(meas, t, p_start, sol_start, opt_.min_redundancy, &best_sol, &best_p);
  if (best < 0) {
    sol.failure += " (nor without any one satellite)";
    return false;
  }
  Meas& bad = meas[static_cast<size_t>(best)];
  bad.active = false;
  std::swap(sol, best_sol);  // (both keep their buffers)
  p = best_p;
  sol.excluded.push_back(bad.sat);
  sol.sats[bad.out_index].rejected = "raim";
  sol.sats[bad.out_index].used = false;
  return true;
}

bool SppSolver::fault_exclusion(std::vector<Meas>& meas, const GpsTime& t, Eigen::Vector3d& p, SppSolution& sol) const {
  const ChiSquareGate& gate = raim_gate_;
  int dof = redundancy(sol);
  sol.raim_passed = dof <= 0 || gate.pass(sol.chi2, dof);
  // Exclusions made to reach a first converged solution count against max_exclusions.
  for (int round = static_cast<int>(sol.excluded.size()); opt_.raim_fde && !sol.raim_passed && round < opt_.max_exclusions && dof - 1 >= opt_.min_redundancy; ++round) {
    int best = -1;
    if (opt_.raim_method == "trial") {
      best = best_single_exclusion(meas, t, p, sol, 0, nullptr, nullptr);
    } else {
      // normalized_residual: largest |w|; positive_residual: largest w > 0 (reflected signals only
      // lengthen the code range, so under NLOS the faulty satellites show positive residuals and the
      // good ones, pulled by the biased solution, negative ones).
      const bool positive = opt_.raim_method == "positive_residual";
      double largest = 0.0;
      for (size_t i = 0; i < meas.size(); ++i) {
        if (!meas[i].active || !sol.sats[meas[i].out_index].used) continue;
        const double w = positive ? meas[i].w_test : std::abs(meas[i].w_test);
        if (w > largest) largest = w, best = static_cast<int>(i);
      }
    }
    if (best < 0) break;
    Meas& bad = meas[static_cast<size_t>(best)];
    bad.active = false;
    sol.excluded.push_back(bad.sat);
    if (!least_squares(meas, t, p, sol)) {
      sol.sats[bad.out_index].rejected = "raim";
      sol.sats[bad.out_index].used = false;
      return false;
    }
    sol.sats[bad.out_index].rejected = "raim";
    sol.sats[bad.out_index].used = false;
    dof = redundancy(sol);
    sol.raim_passed = dof <= 0 || gate.pass(sol.chi2, dof);
  }
  return true;
}

}  // namespace gilnav
