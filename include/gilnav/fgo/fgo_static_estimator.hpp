// The GNSS-only static factor graph (fgo_ss with fgo.motion: static): the EKF's ppp_static problem as a
// sliding window over GNSS epochs on Ceres, fed by the same PPP front end (PppObservationBuilder,
// PppModel, predict_iono_free) as the EKF and the INS-driven graph:
//   - one marker position block (3, ECEF), static for the whole run and never marginalised, with a prior
//     of ppp.initial_position_sigma_m about the first epoch's single-point solution;
//   - per epoch one receiver clock per system (white: no factor links the epochs, as the EKF re-initialises
//     its clocks) and a zenith wet delay (random walk ppp.zwd_noise_m_per_sqrt_h between epochs, the first
//     one with ppp.zwd_initial_sigma_m about the a priori model);
//   - one ionosphere-free ambiguity per satellite arc (new at a rise, a slip, a gap of ppp.max_gap_s or an
//     outlier phase, exactly as the INS-driven graph's GNSS keyframes);
//   - the ionosphere-free code and phase factors of the static antenna (no attitude: R_e_b = nullptr, "a
//     static antenna pointing north", as the EKF's ppp_static), robust loss fgo.loss.
// A window of fgo.window_size epochs is solved at each epoch; a post-fit test on the newest epoch removes
// the worst observation beyond fgo.gnss_outlier_sigmas and re-solves (an outlier phase restarts its arc);
// then the oldest epoch is marginalised into a prior (its clocks, its wet delay, ambiguities whose arcs
// ended and whose factors all go). The position of each epoch is published (status Ppp, the satellites
// whose phase was used, the position sd from the window's covariance).
//
// Robustness: non-finite observations are dropped by the front end (counted); an epoch without a usable
// satellite, an epoch not after the previous one, a solver failure or a marginalisation failure is counted
// and the run goes on; a window solution that is not finite restarts the graph from the next epoch's
// single-point solution (counted, warned); nothing non-finite is published. IMU records and LiDAR sweeps
// are ignored (counted). Memory is bounded by the window.
#pragma once

#include <memory>

#include "gilnav/fgo/fgo_estimator.hpp"
#include "gilnav/filter/estimator.hpp"
#include "gilnav/filter/gnss_estimator.hpp"
#include "gilnav/filter/ins_estimator.hpp"

namespace gilnav {

class FgoStaticEstimator final : public Estimator {
 public:
  // fgo: window, loss, solver and outlier options (mode must be fgo_ss); gnss: the PPP, SPP and signal
  // options and the IMU -> antenna lever arm as for GnssEstimator (mode ignored); inputs: broadcast and
  // precise products, antennas, biases and the observation header (broadcast, precise and header required).
  // Throws Error otherwise.
  FgoStaticEstimator(const FgoOptions& fgo, const GnssEstimatorOptions& gnss, const InsGnssInputs& inputs);
  ~FgoStaticEstimator() override;

  using Estimator::feed;
  void feed(const ObsEpoch& epoch) override;
  EstimatorStats stats() const override;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace gilnav
