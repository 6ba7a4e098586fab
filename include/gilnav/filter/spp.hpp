// Single point positioning: weighted least squares on code pseudoranges (single frequency with the
// broadcast group delay and Klobuchar, or the ionosphere-free pair), one receiver clock per system,
// with residual-based fault detection and exclusion (RAIM FDE). Used to initialise PPP and the fusion
// filters and as a mode of its own.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "gilnav/core/chi_square.hpp"
#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"
#include "gilnav/gnss/signal_selection.hpp"
#include "gilnav/io/rinex_nav.hpp"

namespace gilnav {

class Config;
class SatelliteSource;
struct RinexObsHeader;

struct SppOptions {
  std::vector<GnssSystem> systems{GnssSystem::GPS, GnssSystem::Galileo};
  double elevation_mask_deg = 10.0;
  std::string ionosphere = "klobuchar";  // klobuchar | iono_free | auto (iono_free where both codes exist)
  // Code weighting: elevation: sigma^2 = a^2 + a^2 / sin^2(el) (RTKLIB-style); cn0: sigma^2 =
  // a^2 10^((cn0_ref - C/N0) / cn0_scale) (sigma-epsilon, Hartinger & Brunner 1999: scale 10 dB);
  // elevation_cn0: the product of the two shapes. a = code_sigma_m. Signals without a C/N0 count
  // as cn0_ref.
  std::string weighting = "elevation";
  double code_sigma_m = 0.3;      // [m]
  double cn0_ref_dbhz = 45.0;     // C/N0 at which the cn0 factor is 1 [dB-Hz]
  double cn0_scale_db = 10.0;     // C/N0 drop that multiplies the variance by 10 [dB]
  double cn0_mask_dbhz = 0.0;     // signals below are not used; 0: no mask [dB-Hz]
  double iono_model_error = 0.5;  // share of the Klobuchar delay taken as its 1-sigma
  // 1-sigma of the unmodelled vertical L1 ionospheric delay when there are no Klobuchar
  // coefficients, scaled by the obliquity factor of the satellite [m].
  double iono_unmodelled_sigma_m = 5.0;
  double glonass_sigma_factor = 1.5;
  // The ionosphere-free code combination amplifies the code noise by about 3 (GPS L1/L2: 2.98,
  // Galileo E1/E5a: 2.59): its variance is the one-code variance times this factor squared.
  double iono_free_noise_factor = 3.0;
  // Troposphere model error (the a priori zenith delays and Niell mapping), 1-sigma
  // troposphere_sigma_m / (sin(el) + 0.1) [m]: 0.27 m at the zenith, 1.1 m at 10 deg. The 0.1 keeps
  // the term finite at the horizon; it is a shape constant of the model, not an option.
  double troposphere_sigma_m = 0.3;
  bool raim_fde = true;
  // trial: exclude the satellite whose removal gives the smallest chi-square per degree of freedom
  // (tries each); normalized_residual: exclude the largest normalized residual (Baarda w-test);
  // positive_residual: the largest positive normalized residual (NLOS only lengthens code ranges).
  std::string raim_method = "trial";
  int max_exclusions = 3;
  int min_redundancy = 1;  // an exclusion must leave at least this many degrees of freedom
  double raim_probability = 0.999;  // chi-square test of the weighted residuals
  // Epochs whose final a posteriori unit-weight sigma sqrt(chi2 / dof) exceeds this are rejected
  // (truly inconsistent even after FDE); 0: never rejected for it.
  double max_unit_weight_sigma = 0.0;
  // Reject epochs that still fail the chi-square test after FDE (RTKLIB behaviour).
  bool reject_raim_failure = false;
  double max_pdop = 30.0;
  std::vector<std::string> exclude_sats;  // "G05", ...
  // Keys: spp.systems, spp.elevation_mask_deg, spp.ionosphere, spp.weighting, spp.code_sigma_m,
  // spp.cn0_ref_dbhz, spp.cn0_scale_db, spp.cn0_mask_dbhz, spp.iono_model_error, spp.iono_unmodelled_sigma_m,
  // spp.glonass_sigma_factor, spp.iono_free_noise_factor, spp.troposphere_sigma_m, spp.raim_fde, spp.raim_method, spp.max_exclusions, spp.min_redundancy,
  // spp.raim_probability, spp.max_unit_weight_sigma, spp.reject_raim_failure, spp.max_pdop,
  // spp.exclude_sats
  void load(Config& cfg);
};

struct SppSatellite {
  SatId sat;
  double el_rad = 0.0, az_rad = 0.0;
  double residual_m = 0.0;  // after the final iteration
  double sigma_m = 0.0;
  double cn0_dbhz = 0.0;  // of the first-band code; 0 when the file has none
  bool used = false;
  // Reason when not used ("elevation", "raim", "no orbit/clock", ...; a static string), "" when used.
  const char* rejected = "";
};

struct SppSolution {
  bool valid = false;
  bool raim_passed = false;  // the chi-square test passed on the final satellite set
  std::string failure;       // why not valid
  GpsTime t;
  Eigen::Vector3d p_ecef = Eigen::Vector3d::Zero();
  std::array<double, kNumGnssSystems> clock_m{};  // receiver clock per system, c * dt [m]
  std::array<bool, kNumGnssSystems> has_clock{};
  Eigen::Matrix3d cov_ecef = Eigen::Matrix3d::Zero();
  double pdop = 0.0, gdop = 0.0;
  double chi2 = 0.0;
  int num_used = 0;
  std::vector<SppSatellite> sats;
  std::vector<SatId> excluded;  // by RAIM
};

class SppSolver {
 public:
  SppSolver(const SppOptions& opt, const SignalPriorities& signals, const SatelliteSource& source,
            const KlobucharCoefficients& klobuchar);
  ~SppSolver();
  // Solves one epoch. prior: a position to start from (else the Earth's centre). Never throws for
  // bad data: an unsolvable epoch comes back with valid = false and the reason.
  SppSolution solve(const ObsEpoch& epoch, const Eigen::Vector3d* prior = nullptr) const;
  // The same into `out`, whose buffers are reused (no allocation once they have grown to the epoch
  // size: the real-time loop's path). prior must not point into out.
  void solve_into(const ObsEpoch& epoch, const Eigen::Vector3d* prior, SppSolution& out) const;

 private:
  struct Meas;
  bool least_squares(std::vector<Meas>& m, const GpsTime& t, Eigen::Vector3d& p, SppSolution& sol) const;
  double measurement_variance(const Meas& m, double el_rad) const;
  // RAIM FDE on a converged solution (spp_raim.cpp): excludes satellites while the chi-square test
  // fails; false when a re-solution fails (sol then carries the reason).
  bool fault_exclusion(std::vector<Meas>& m, const GpsTime& t, Eigen::Vector3d& p, SppSolution& sol) const;
  // When the first solution does not converge (spp_raim.cpp): solves from p_start without each
  // satellite in turn (sol_start: the solution before any iteration) and keeps the converged one with
  // the smallest chi-square per degree of freedom, the satellite counting as a RAIM exclusion; false
  // (sol unchanged but for the reason) when none converges.
  bool exclude_for_convergence(std::vector<Meas>& m, const GpsTime& t, const Eigen::Vector3d& p_start,
                               const SppSolution& sol_start, Eigen::Vector3d& p, SppSolution& sol) const;
  // Solves from p_start / sol_start without each active satellite in turn: the index of the one whose
  // solution has the smallest chi-square per degree of freedom among those that converge with at
  // least min_dof degrees of freedom (-1: none), its solution and position in *best_sol, *best_p
  // when given.
  int best_single_exclusion(const std::vector<Meas>& m, const GpsTime& t, const Eigen::Vector3d& p_start,
                            const SppSolution& sol_start, int min_dof, SppSolution* best_sol,
                            Eigen::Vector3d* best_p) const;

  SppOptions opt_;
  SignalPriorities signals_;
  const SatelliteSource& source_;
  KlobucharCoefficients klobuchar_;
  std::vector<SatId> excluded_;
  ChiSquareGate raim_gate_;
  // Work buffers of solve_into (capacity kept between epochs). mutable: solve is const to its callers;
  // a solver is owned by one estimator and is not thread-safe.
  mutable std::vector<Meas> meas_, trial_meas_;
  mutable SppSolution before_, trial_sol_, best_sol_;
  mutable std::vector<int> rows_;
};

}  // namespace gilnav
