// Single point positioning: weighted least squares on code pseudoranges (single frequency with the
// broadcast group delay and Klobuchar, or the ionosphere-free pair), one receiver clock per system,
// with residual-based fault detection and exclusion (RAIM FDE). Used to initialise PPP and the fusion
// filters and as a mode of its own.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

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
  double code_sigma_m = 0.3;             // sigma^2 = a^2 + a^2 / sin^2(el) (RTKLIB-style), [m]
  double iono_model_error = 0.5;         // share of the Klobuchar delay taken as its 1-sigma
  double glonass_sigma_factor = 1.5;
  bool raim_fde = true;
  int max_exclusions = 3;
  double raim_probability = 0.999;  // chi-square test of the weighted residuals
  double max_pdop = 30.0;
  std::vector<std::string> exclude_sats;  // "G05", ...
  // Keys: spp.systems, spp.elevation_mask_deg, spp.ionosphere, spp.code_sigma_m, spp.iono_model_error,
  // spp.glonass_sigma_factor, spp.raim_fde, spp.max_exclusions, spp.raim_probability, spp.max_pdop,
  // spp.exclude_sats
  void load(Config& cfg);
};

struct SppSatellite {
  SatId sat;
  double el_rad = 0.0, az_rad = 0.0;
  double residual_m = 0.0;  // after the final iteration
  double sigma_m = 0.0;
  bool used = false;
  std::string rejected;  // reason when not used: "no ephemeris", "elevation", "raim", "no code", ...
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
  // Solves one epoch. prior: a position to start from (else the Earth's centre). Never throws for
  // bad data: an unsolvable epoch comes back with valid = false and the reason.
  SppSolution solve(const ObsEpoch& epoch, const Eigen::Vector3d* prior = nullptr) const;

 private:
  struct Meas;
  bool least_squares(std::vector<Meas>& m, const GpsTime& t, Eigen::Vector3d& p, SppSolution& sol) const;

  SppOptions opt_;
  SignalPriorities signals_;
  const SatelliteSource& source_;
  KlobucharCoefficients klobuchar_;
  std::vector<SatId> excluded_;
};

}  // namespace gilnav
