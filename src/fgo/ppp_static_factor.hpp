// The ionosphere-free code and phase of one satellite at one epoch for a static antenna without an
// attitude (the EKF's ppp_static: R_e_b = nullptr, "a static antenna pointing north"): blocks marker
// position (3, ECEF), clock of the satellite's system (1), zenith wet delay (1), ambiguity of the arc (1);
// residuals [code, phase] / sigma. It calls predict_iono_free as the EKF's PPP updater and fgo::PppFactor do.
#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "gilnav/gnss/ppp_model.hpp"
#include "gilnav/gnss/ppp_observations.hpp"
#include "gilnav/gnss/ppp_prediction.hpp"
#include "ppp_factor_common.hpp"

namespace gilnav::fgo {

class PppStaticFactor final : public ceres::SizedCostFunction<2, 3, 1, 1, 1> {
 public:
  PppStaticFactor(const PppModel* model, const PppEpochGeometry& geo, const IfObservation& obs, double prev_wind_up_cycles,
                  bool have_prev_wind_up, const ZenithDelays& zenith_apriori, const IfWeights& w);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  // Unwhitened code / phase residuals at the given blocks [m] (for outlier tests); false when the model fails.
  bool raw_residuals(double const* const* parameters, double* code_m, double* phase_m) const;
  double sigma_code() const { return sigma_code_; }
  double sigma_phase() const { return sigma_phase_; }
  const SatId& sat() const { return obs_.sat; }

 private:
  bool predict(double const* const* parameters, IfPrediction* pred) const;
  const PppModel* model_;
  PppEpochGeometry geo_;
  IfObservation obs_;
  PppSatelliteInput in_;
  ZenithDelays zenith_;
  double sigma_code_, sigma_phase_;
};

// A Gaussian prior on the marker position, (p - p0) / sigma per axis.
class PositionPriorFactor final : public ceres::SizedCostFunction<3, 3> {
 public:
  PositionPriorFactor(const Eigen::Vector3d& p0, double sigma_m) : p0_(p0), inv_sigma_(1.0 / sigma_m) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d p0_;
  double inv_sigma_;
};

}  // namespace gilnav::fgo
