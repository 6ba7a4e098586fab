// The PPP observation front end, independent of any estimator: per satellite and epoch it selects the
// two signals, applies the satellite code biases (a table filled once per satellite and signal pair,
// not string look-ups per epoch), forms the ionosphere-free code and phase, finds the satellite state
// at transmission, and, once the caller's model gave the elevation, weights the observation and runs
// the cycle-slip detector. Every observation it drops is counted by reason.
//
// Two stages, because the weights and the slip thresholds depend on the elevation, which needs the
// receiver position: collect() (no position), then accept() per satellite after the model.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "gilnav/core/satellite.hpp"
#include "gilnav/gnss/cycle_slip.hpp"
#include "gilnav/gnss/ppp_model.hpp"
#include "gilnav/gnss/satellite_source.hpp"
#include "gilnav/gnss/signal_selection.hpp"

namespace gilnav {

class BiasSet;
struct RinexObsHeader;

struct PppObservationOptions {
  std::vector<GnssSystem> systems{GnssSystem::GPS, GnssSystem::Galileo};
  double elevation_mask_deg = 10.0;
  double code_sigma_m = 0.3;      // per-frequency code sigma a: var = a^2 + a^2 / sin^2(el)
  double phase_sigma_m = 0.003;   // per-frequency phase sigma, same form
  double iono_free_noise_factor = 3.0;  // sigma of the IF combination relative to one frequency
  // elevation: the form above; elevation_cn0: times 10^((cn0_ref - C/N0) / cn0_scale) where the file
  // has a C/N0 of the first-band code (sigma-epsilon, Hartinger & Brunner 1999): weak, often reflected
  // signals get less weight. Signals without a C/N0 count as cn0_ref.
  std::string weighting = "elevation";
  double cn0_ref_dbhz = 45.0;  // C/N0 at which the factor is 1 [dB-Hz]
  double cn0_scale_db = 10.0;  // C/N0 drop that multiplies the variance by 10 [dB]
  // Time-correlated errors (multipath, NLOS, diffuse scattering) processed as white noise make a
  // filter overconfident: n epochs of an AR(1) error of correlation rho = exp(-dt / tau) carry the
  // information of only n (1 - rho) / (1 + rho) independent ones (Petovello et al. 2009, "Consideration
  // of time-correlated errors in a Kalman filter applicable to GNSS", J. Geodesy 83). The code (phase)
  // variance of a satellite is multiplied by (1 + rho) / (1 - rho), dt the time since its previous
  // accepted observation (the first of an arc: 1). 0: white errors, no inflation. Default 5 s: the
  // diffuse multipath of a moving vehicle; at a 30 s static interval the factor is 1.005.
  double code_correlation_time_s = 5.0;
  double phase_correlation_time_s = 5.0;
  bool exclude_eclipsing = false;     // drop satellites in shadow or in a yaw turn (attitude not nominal)
  double eclipse_sigma_factor = 1.0;  // else: inflate their sigmas by this factor
  // Phase sigma factor for satellites without an antenna calibration (e.g. Galileo with a GPS-only
  // ANTEX): their unmodelled PCO/PCV of decimetres would otherwise pull the solution.
  double uncalibrated_satellite_sigma_factor = 2.0;
  std::vector<std::string> exclude_sats;
  PppModelOptions model;
  // The detector gets the per-frequency code and phase sigmas of the weighting model at the
  // satellite's elevation: GF noise floor (slip.gf_sigma_factor), MW prior sigma.
  CycleSlipOptions slip;
};

// One satellite's ionosphere-free code and phase of an epoch.
struct IfObservation {
  SatId sat;
  SatelliteState st;              // at transmission (the precise products)
  double f1_hz = 0.0, f2_hz = 0.0;
  char band1 = '1', band2 = '2';  // RINEX band digits of the two signals (ANTEX frequency names)
  double code_if_m = 0.0;         // bias-corrected ionosphere-free code [m]
  double phase_if_m = 0.0;        // ionosphere-free phase [m]
  double cn0_dbhz = 0.0;          // C/N0 of the first-band code; 0: not in the file
  SlipInput slip;                 // raw values for the cycle-slip detector
};

// Variances of an accepted observation.
struct IfWeights {
  double var_code = 0.0, var_phase = 0.0;  // [m^2]
};

class PppObservationBuilder {
 public:
  // Rejection reasons (counters; names from reason_name()).
  enum Reason : int { kExcluded, kNoDual, kGloFcn, kFreq, kNoProducts, kModel, kElevation, kEclipse, kCodeChi2, kCodeNum,
                      kPhaseChi2, kPhaseNum, kNoRoom, kReasonCount };
  static const char* reason_name(int reason);

  // biases may be null; source and biases must outlive the builder.
  PppObservationBuilder(const PppObservationOptions& opt, const SignalPriorities& signals, const SatelliteSource& source,
                        const BiasSet* biases, const RinexObsHeader& header);
  ~PppObservationBuilder();
  PppObservationBuilder(const PppObservationBuilder&) = delete;
  PppObservationBuilder& operator=(const PppObservationBuilder&) = delete;

  // Stage 1: the epoch's usable satellites (out is cleared; its capacity is kept).
  void collect(const ObsEpoch& epoch, std::vector<IfObservation>* out);
  // Stage 2, after the model: elevation mask and eclipse policy, weights, cycle-slip test (in this
  // order; the detector only sees accepted satellites). False: dropped and counted.
  bool accept(IfObservation& o, const PppModelOutput& mo, IfWeights* w, SlipResult* slip);
  // The model input of an observation (frequencies, ANTEX names, the previous wind-up of the arc).
  static PppSatelliteInput model_input(const IfObservation& o, double prev_wind_up_cycles, bool have_prev_wind_up);

  void count(Reason r) { ++counts_[static_cast<size_t>(r)]; }
  void count_slip(const SlipResult& s);
  // Observations rejected since the start, by reason (cycle slips by detector too).
  std::map<std::string, int> rejections() const;
  const std::vector<std::string>& warnings() const { return warnings_; }
  void warn_once(const std::string& key, const std::string& text);
  const PppObservationOptions& options() const { return opt_; }

 private:
  struct BiasEntry;
  // Code biases [m] to subtract from the two codes of a satellite at t (cached per satellite and pair).
  void code_biases_m(const SatId& sat, const ObsCode& c1, const ObsCode& c2, const GpsTime& t, double* b1, double* b2);

  PppObservationOptions opt_;
  SignalPriorities signals_;
  const SatelliteSource& source_;
  const BiasSet* biases_;
  std::array<int, 100> glonass_fcn_{};
  std::array<bool, 100> has_glonass_fcn_{};
  std::array<bool, kNumGnssSystems> system_used_{};
  std::vector<char> excluded_;  // by SatId::index()
  CycleSlipDetector slips_;
  std::vector<BiasEntry> bias_table_;  // by SatId::index()
  std::array<int, kReasonCount> counts_{};
  std::array<int, 8> slip_counts_{};
  GpsTime epoch_t_;                    // of the epoch collect() last read
  std::vector<GpsTime> last_accept_t_;  // by SatId::index(): the satellite's previous accepted epoch
  std::vector<char> has_last_accept_;
  std::vector<std::string> warnings_;
  std::map<std::string, bool> warned_;
};

}  // namespace gilnav
