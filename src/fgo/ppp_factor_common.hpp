// What the window's PppFactor and the static graph's PppStaticFactor share: the Jacobians of their clock,
// wet-delay and ambiguity blocks, and the post-fit weight of their outlier tests.
#pragma once

#include <algorithm>
#include <cmath>

#include "gilnav/gnss/ppp_prediction.hpp"

namespace gilnav::fgo {

// Residuals [code, phase] / sigma, r = z - h: blocks 1 (clock), 2 (zenith wet delay), 3 (ambiguity; phase
// only) of a ceres jacobians array, where requested.
inline void ppp_aux_jacobians(const IfPrediction& pred, double sigma_code, double sigma_phase, double** jacobians) {
  if (jacobians[1]) {
    jacobians[1][0] = -pred.d_clock / sigma_code;
    jacobians[1][1] = -pred.d_clock / sigma_phase;
  }
  if (jacobians[2]) {
    jacobians[2][0] = -pred.d_zwd / sigma_code;
    jacobians[2][1] = -pred.d_zwd / sigma_phase;
  }
  if (jacobians[3]) {
    jacobians[3][0] = 0.0;
    jacobians[3][1] = -1.0 / sigma_phase;
  }
}

// The larger of |code| / sigma_code and |phase| / sigma_phase of a PPP factor at its four blocks, and
// whether the phase is the larger; false when the model fails there.
template <class Factor>
bool ppp_post_fit_weight(const Factor& f, double* const* blocks, double* weight, bool* phase_larger) {
  double rc = 0.0, rp = 0.0;
  const double* b[4] = {blocks[0], blocks[1], blocks[2], blocks[3]};
  if (!f.raw_residuals(b, &rc, &rp)) return false;
  const double wc = std::abs(rc) / f.sigma_code(), wp = std::abs(rp) / f.sigma_phase();
  *weight = std::max(wc, wp);
  *phase_larger = wp >= wc;
  return true;
}

}  // namespace gilnav::fgo
