// Internal to the SPP solver (spp.cpp, spp_raim.cpp): one code measurement of an epoch.
#pragma once

#include <cstddef>

#include "gilnav/filter/spp.hpp"
#include "gilnav/gnss/satellite_source.hpp"

namespace gilnav {

struct SppSolver::Meas {
  SatId sat;
  SatelliteState st;
  double pr_m = 0.0;          // pseudorange (ionosphere-free or single) corrected for the group delay
  double f1_hz = 0.0;         // frequency of the single-frequency code (iono scaling)
  double cn0_dbhz = 0.0;      // C/N0 of the first-band code, 0 when absent
  bool iono_free = false;
  bool active = true;
  double w_test = 0.0;        // normalized residual r / sigma_r after the final iteration
  size_t out_index = 0;       // index into SppSolution::sats
};

}  // namespace gilnav
