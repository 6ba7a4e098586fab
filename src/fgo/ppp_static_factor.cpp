#include "ppp_static_factor.hpp"

#include <cmath>

namespace gilnav::fgo {

PppStaticFactor::PppStaticFactor(const PppModel* model, const PppEpochGeometry& geo, const IfObservation& obs, double prev_wind_up_cycles,
                                 bool have_prev_wind_up, const ZenithDelays& zenith_apriori, const IfWeights& w)
    : model_(model),
      geo_(geo),
      obs_(obs),
      in_(PppObservationBuilder::model_input(obs, prev_wind_up_cycles, have_prev_wind_up)),
      zenith_(zenith_apriori),
      sigma_code_(std::sqrt(w.var_code)),
      sigma_phase_(std::sqrt(w.var_phase)) {
  in_.state = &obs_.st;  // the factor's own copy
}

bool PppStaticFactor::predict(double const* const* x, IfPrediction* pred) const {
  const Eigen::Vector3d p_marker(x[0][0], x[0][1], x[0][2]);
  TroposphereState trop;
  trop.zwd_m = x[2][0];
  return predict_iono_free(*model_, geo_, in_, p_marker, nullptr, zenith_, trop, x[1][0], pred);
}

bool PppStaticFactor::raw_residuals(double const* const* x, double* code_m, double* phase_m) const {
  IfPrediction pred;
  if (!predict(x, &pred)) return false;
  *code_m = obs_.code_if_m - pred.code_m;
  *phase_m = obs_.phase_if_m - (pred.phase_m + x[3][0]);
  return std::isfinite(*code_m) && std::isfinite(*phase_m);
}

bool PppStaticFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  IfPrediction pred;
  if (!predict(x, &pred)) return false;
  residuals[0] = (obs_.code_if_m - pred.code_m) / sigma_code_;
  residuals[1] = (obs_.phase_if_m - (pred.phase_m + x[3][0])) / sigma_phase_;
  if (!std::isfinite(residuals[0]) || !std::isfinite(residuals[1])) return false;
  if (!jacobians) return true;
  // r = z - h: d r / d x = -d h / d x.
  if (jacobians[0]) {
    for (int i = 0; i < 3; ++i) {
      jacobians[0][i] = -pred.d_p_marker[i] / sigma_code_;
      jacobians[0][3 + i] = -pred.d_p_marker[i] / sigma_phase_;
    }
  }
  ppp_aux_jacobians(pred, sigma_code_, sigma_phase_, jacobians);
  return true;
}

bool PositionPriorFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  for (int i = 0; i < 3; ++i) residuals[i] = (x[0][i] - p0_[i]) * inv_sigma_;
  if (jacobians && jacobians[0])
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) jacobians[0][3 * r + c] = r == c ? inv_sigma_ : 0.0;
  return true;
}

}  // namespace gilnav::fgo
