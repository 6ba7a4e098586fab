// Precise point positioning as an EKF with the block-structured state the GIL filter reuses:
// position (static, or kinematic with a random-walk process noise), one receiver clock per system
// (white noise: the inter-system biases are their differences), zenith wet delay (random walk) with
// optional north/east gradients, one ionosphere-free ambiguity per satellite (added when a satellite
// rises or slips, removed when it has set). Ionosphere-free code and phase updates are applied
// sequentially (Joseph form); outliers are found on the post-fit residuals of the whole epoch, one at
// a time (data snooping, independent of the order of the observations); a rejected phase resets that
// satellite's ambiguity. Push-style: feed() one observation epoch at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gilnav/core/chi_square.hpp"
#include "gilnav/core/satellite.hpp"
#include "gilnav/filter/ekf_state.hpp"
#include "gilnav/gnss/cycle_slip.hpp"
#include "gilnav/gnss/ppp_model.hpp"
#include "gilnav/gnss/signal_selection.hpp"
#include "gilnav/io/trajectory.hpp"

namespace gilnav {

class Config;
class SatelliteSource;
class BiasSet;
class AntennaSet;
struct RinexObsHeader;
struct SppSolution;

struct PppOptions {
  std::vector<GnssSystem> systems{GnssSystem::GPS, GnssSystem::Galileo};
  double elevation_mask_deg = 10.0;
  double code_sigma_m = 0.3;      // per-frequency code sigma a: var = a^2 + a^2 / sin^2(el)
  double phase_sigma_m = 0.003;   // per-frequency phase sigma, same form
  double iono_free_noise_factor = 3.0;  // sigma of the IF combination relative to one frequency
  double gate_probability = 0.9999;     // chi-square innovation test (1 dof) per observation
  double initial_position_sigma_m = 30.0;
  double kinematic_position_noise_m_per_sqrt_s = 10.0;  // random walk of the position (kinematic)
  double clock_sigma_m = 3.0e5;                  // receiver clocks re-initialised every epoch
  double zwd_initial_sigma_m = 0.3;
  double zwd_noise_m_per_sqrt_h = 0.006;
  bool estimate_gradients = false;  // north/east troposphere gradients (Chen & Herring)
  double gradient_initial_sigma_m = 0.003;
  double gradient_noise_m_per_sqrt_h = 0.0003;
  double ambiguity_sigma_m = 30.0;
  double max_gap_s = 120.0;           // longer data gap of a satellite: its ambiguity restarts
  bool exclude_eclipsing = false;     // drop satellites in shadow or in a yaw turn (attitude not nominal)
  double eclipse_sigma_factor = 1.0;  // else: inflate their sigmas by this factor
  // Phase sigma factor for satellites without an antenna calibration (e.g. Galileo with a GPS-only
  // ANTEX): their unmodelled PCO/PCV of decimetres would otherwise pull the solution.
  double uncalibrated_satellite_sigma_factor = 2.0;
  std::vector<std::string> exclude_sats;
  PppModelOptions model;
  // Keys ppp.slip_gf_threshold_m, ppp.slip_mw_sigma_factor, ppp.slip_max_gap_s. The detector gets the
  // per-frequency code and phase sigmas of the weighting model (code_sigma_m, phase_sigma_m at the
  // satellite's elevation): GF noise floor (slip.gf_sigma_factor), MW prior sigma.
  CycleSlipOptions slip;
  // Keys: ppp.* of the same names (model: ppp.solid_tide, ppp.satellite_antenna, ppp.galileo_fallback_pco_m,
  // ppp.receiver_antenna, ppp.shapiro, ppp.wind_up, ppp.mapping_function).
  void load(Config& cfg);
};

class PppFilter {
 public:
  // antennas and biases may be null (no antenna model / no code biases); they must outlive the filter.
  PppFilter(const PppOptions& opt, const SignalPriorities& signals, const SatelliteSource& source, const AntennaSet* antennas,
            const BiasSet* biases, const RinexObsHeader& header, bool static_mode);
  ~PppFilter();

  // One epoch; spp: a single-point solution of the same epoch (initialisation and clock priors), may
  // be null. Returns the solution, or nullopt with last_failure() saying why.
  std::optional<TrajectoryEpoch> feed(const ObsEpoch& epoch, const SppSolution* spp);

  const std::string& last_failure() const { return last_failure_; }
  // Satellites whose phase was used in the last epoch, per system letter.
  std::map<std::string, int> last_used_per_system() const;
  // Observations rejected since the start, by reason (also cycle slips by detector).
  std::map<std::string, int> rejections() const;
  const std::vector<std::string>& warnings() const { return warnings_; }
  bool initialized() const { return initialized_; }
  const EkfState& state() const { return state_; }

 private:
  struct SatTrack;
  void initialize(const ObsEpoch& epoch, const SppSolution& spp);
  void time_update(double dt, const SppSolution* spp);
  void warn_once(const std::string& key, const std::string& text);
  struct Row;
  // Restarts the ambiguity of the row's satellite in `state` (nominal value: phase minus code).
  void reset_ambiguity(const Row& r, EkfState* state);

  PppOptions opt_;
  SignalPriorities signals_;
  const SatelliteSource& source_;
  const BiasSet* biases_;
  PppModel model_;
  bool static_mode_;
  std::array<int, 100> glonass_fcn_{};
  std::array<bool, 100> has_glonass_fcn_{};
  ChiSquareGate gate_;
  EkfState state_;
  EkfState prior_;  // state before the epoch's measurement updates (outlier detection restarts from it)
  CycleSlipDetector slips_;
  std::vector<SatTrack> tracks_;  // indexed by SatId::index()
  std::vector<SatId> excluded_;

  bool initialized_ = false;
  GpsTime t_prev_;
  Eigen::Vector3d p_ecef_ = Eigen::Vector3d::Zero();  // nominal marker position
  std::array<double, kNumGnssSystems> clock_m_{};
  double zwd_m_ = 0.0, grad_n_ = 0.0, grad_e_ = 0.0;

  std::string last_failure_;
  // Rejection counters by reason (names in ppp_filter.cpp): fixed arrays, nothing allocated per epoch.
  enum Reason : int { kExcluded, kNoDual, kGloFcn, kFreq, kNoProducts, kModel, kElevation, kEclipse, kCodeChi2, kCodeNum,
                      kPhaseChi2, kPhaseNum, kReasonCount };
  std::vector<Row> rows_;  // per-epoch work buffer, capacity kept
  std::array<int, kNumGnssSystems> used_per_system_{};
  std::array<int, kReasonCount> counts_{};
  std::array<int, 8> slip_counts_{};
  std::vector<std::string> warnings_;
  std::map<std::string, bool> warned_;
  ScalarMeasurement meas_;  // reused buffer
  std::vector<ScalarMeasurement> obs_;  // the epoch's code (2i) and phase (2i+1) updates, capacity kept
  std::vector<char> obs_use_;           // still in the solution
};

}  // namespace gilnav
