// Doppler velocity update of the INS error-state EKF (issue 9): one row per satellite with a first-band
// Doppler, the range rate at the antenna against the INS velocity through the lever arm, plus the
// receiver clock drift, which this updater adds to the state ({kBlockClockDrift, 0}, [m/s], common to
// every system) and keeps the nominal value of.
//
// Row of satellite s (RINEX Doppler D [Hz] positive for an approaching satellite, lambda its wavelength):
//   residual = -lambda D - (rdot(p_a, v_a) + drift)       (rdot: predict_range_rate, doppler_velocity.hpp)
//   H_ins    = d_v_rcv' H_v + d_p_rcv' H_p                 (H_v, H_p: body_point_velocity / _position,
//                                                          ins_measurements.hpp: velocity, attitude,
//                                                          gyro-bias and position columns)
//   H_drift  = 1
// with p_a, v_a the antenna point (IMU + R_e_b l_b, and its velocity with the compensated rate w_ib_b).
// Noise: var = s^2 (1 + 1 / sin^2 el) (s: range_rate_sigma_m_s), times 10^((cn0_ref - C/N0) / cn0_scale)
// with weighting "elevation_cn0" (the C/N0 of the Doppler's own signal; none: cn0_ref), as ppp.weighting.
// Drift: a random walk; nominal from the median of the first epoch's residuals when the block starts
// (its initial sigma then only has to cover the INS velocity error, not a TCXO's tens of m/s).
//
// Outliers: data snooping on the post-fit residuals of the epoch (data_snooping.hpp), as the PPP
// updater, because the first rows of a per-row sequential gate would be tested against a drift that
// the epoch alone determines (the drift absorbs a lone outlier, and the rows after it fail instead).
// When more than half of the epoch's rows fail, the prediction rather than the satellites is the
// likely culprit (an INS velocity beyond its covariance): the whole epoch is rejected (state as before)
// and counted, and the caller decides (e.g. reset the velocity from a least-squares Doppler velocity).
//
// Skipped and counted (reasons in rejections()): systems not configured, no first-band code (the
// transmission time needs it), no Doppler on that band, a zero or non-finite Doppler (bad value), no
// satellite state, below the elevation mask, GLONASS FDMA without a known frequency channel (the
// channel comes from the observation header's GLONASS SLOT / FRQ #, set_glonass_channels(); a channel
// from a broadcast record is not taken, because SatelliteState cannot say whether its 0 is a channel
// or "unknown"), and a non-finite prediction. Nothing here produces a NaN in the state: non-finite
// inputs are skipped, a non-finite navigation state updates nothing.
//
// The update leaves its correction in state.dx(), as every updater: the estimator folds the INS part
// (box_plus) and calls fold() for the drift (after ANY update: once correlated with the velocity, the
// drift moves with the PPP or position updates too) before it clears dx.
#pragma once

#include <Eigen/Core>
#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gilnav/core/chi_square.hpp"
#include "gilnav/core/satellite.hpp"
#include "gilnav/filter/ekf_state.hpp"
#include "gilnav/gnss/doppler_velocity.hpp"
#include "gilnav/gnss/satellite_source.hpp"
#include "gilnav/gnss/signal_selection.hpp"
#include "gilnav/ins/ins_measurements.hpp"
#include "gilnav/ins/nav_state.hpp"

namespace gilnav {

class Config;
struct RinexObsHeader;

struct DopplerUpdateOptions {
  bool enabled = false;
  std::vector<GnssSystem> systems{GnssSystem::GPS, GnssSystem::Galileo};
  double range_rate_sigma_m_s = 0.1;   // range-rate sigma at the zenith [m/s]; var = s^2 (1 + 1/sin^2 el)
  std::string weighting = "elevation";  // elevation | elevation_cn0
  double cn0_ref_dbhz = 45.0;           // C/N0 at which the C/N0 factor is 1 [dB-Hz]
  double cn0_scale_db = 10.0;           // C/N0 drop that multiplies the variance by 10 [dB]
  double gate_probability = 0.9999;     // w-test of the post-fit residuals (1 dof) per satellite
  double drift_initial_sigma_m_s = 10.0;  // receiver clock drift around its first-epoch median [m/s]
  double drift_noise_m_s_per_sqrt_s = 0.1;  // random walk of the drift [m/s / sqrt(s)]
  // Not a key: the estimator copies its GNSS mask (ppp.elevation_mask_deg in ppp_ins).
  double elevation_mask_deg = 10.0;
  // Keys doppler.enabled (this EKF update; the least-squares Doppler velocity of the alignment runs
  // regardless), doppler.systems, doppler.range_rate_sigma_m_s,
  // doppler.weighting, doppler.cn0_ref_dbhz, doppler.cn0_scale_db, doppler.gate_probability,
  // doppler.drift_initial_sigma_m_s, doppler.drift_noise_m_s_per_sqrt_s.
  void load(Config& cfg);
};

// What one epoch did (also the input of the estimator's updater statistics).
struct DopplerEpochResult {
  int rows = 0;          // satellites that made a row (before outlier detection)
  int applied = 0;       // rows in the applied update
  int outliers = 0;      // rows excluded by data snooping (incl. numerically unusable ones)
  int bad_values = 0;    // zero or non-finite Doppler
  int skipped = 0;       // other reasons (no code, no Doppler, no orbit, mask, GLONASS channel, ...)
  bool epoch_rejected = false;  // more than half of the rows failed: nothing applied
  bool drift_started = false;   // the drift block was (re)started at this epoch
  double nis = 0.0;      // sum of the sequential NIS of the applied rows (the batch NIS)
  int dof = 0;           // its degrees of freedom: applied, one less when the drift started
  double drift_m_s = 0.0;  // drift after the update (nominal + its unfolded correction) [m/s]
  // Applied: something was applied; else why not (RejectedChiSquare for a rejected epoch,
  // RejectedMissingBlock when the state has no room for the drift, RejectedNumerics for a
  // non-finite navigation state or no usable row).
  UpdateOutcome outcome = UpdateOutcome::RejectedNumerics;
};

// The row of one satellite at the antenna of a navigation state (for the updater and the tests):
// predicted range rate including the drift, and the Jacobian over the INS error state (n columns) and
// the drift (1). Returns false (H untouched) for a non-finite prediction.
struct DopplerRow {
  double rdot_pred_m_s = 0.0;  // rdot(p_a, v_a) + drift
  double el_rad = 0.0;
  Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, ins_idx::kWithScale> H_ins;
  double H_drift = 1.0;
};
bool doppler_row(const SatelliteState& sat, const NavState& nav, int n_ins, const Eigen::Vector3d& l_b,
                 const Eigen::Vector3d& w_ib_b, double drift_m_s, DopplerRow* row);

class DopplerUpdater {
 public:
  explicit DopplerUpdater(const DopplerUpdateOptions& opt);
  ~DopplerUpdater();
  DopplerUpdater(const DopplerUpdater&) = delete;
  DopplerUpdater& operator=(const DopplerUpdater&) = delete;

  // GLONASS FDMA channels from the observation header (GLONASS SLOT / FRQ #).
  void set_glonass_channels(const RinexObsHeader& header);

  // One epoch at the state's time. INS block {kBlockIns, 0} of n_ins (15 or 21) error states; l_b: IMU
  // -> antenna (body); w_ib_b: compensated angular rate; dt_since_last: time since the previous call
  // [s] (the drift's random walk; ignored when the drift block is new; not finite or negative: no
  // noise). Adds the drift block when absent (returns RejectedMissingBlock, nothing changed, when the
  // state has no room). Leaves the correction in state.dx() (fold() it, see above).
  DopplerEpochResult update(EkfState& state, const NavState& nav, int n_ins, const Eigen::Vector3d& l_b,
                            const Eigen::Vector3d& w_ib_b, const ObsEpoch& epoch, const SatelliteSource& source,
                            const SignalPriorities& signals, double dt_since_last);

  // Adds the drift's part of state.dx() to the nominal drift (the caller then clears dx). A state
  // without the drift block (a restart cleared it): nothing; the next update starts the drift again.
  void fold(const EkfState& state);

  double drift_m_s() const { return drift_m_s_; }  // nominal receiver clock drift c ddt [m/s]
  const DopplerUpdateOptions& options() const { return opt_; }
  // Satellites skipped or rejected since the start, by reason ("doppler: ..." keys).
  std::map<std::string, int> rejections() const;

 private:
  struct Candidate {
    SatId sat;
    SatelliteState st;
    double rdot_obs_m_s = 0.0;  // -lambda D
    double cn0_dbhz = 0.0;
  };
  enum Reason : int { kNoCode, kNoDoppler, kBadValue, kNoOrbit, kGloChannel, kFreq, kElevation, kModel,
                      kOutlier, kNumerics, kEpochRejected, kNoRoom, kReasonCount };
  void count(Reason r, int n = 1) { counts_[static_cast<size_t>(r)] += n; }

  DopplerUpdateOptions opt_;
  ChiSquareGate gate_;
  std::array<bool, kNumGnssSystems> system_used_{};
  std::array<int, 100> glonass_fcn_{};
  std::array<bool, 100> has_glonass_fcn_{};
  double drift_m_s_ = 0.0;
  std::array<int, kReasonCount> counts_{};
  std::unique_ptr<EkfState> prior_;  // the state before the epoch (data snooping)
  std::vector<Candidate> cand_;      // per-epoch work buffers (capacity kept)
  std::vector<ScalarMeasurement> obs_;
  std::vector<char> use_;
};

}  // namespace gilnav
