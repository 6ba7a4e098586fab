// GLIO's GNSS measurement models (Liu et al., GLIO, IEEE T-IV, sec. IV-B): the double-differenced (DD)
// pseudorange of a rover against a base station at a known, fixed position, and the rover's Doppler as a
// range rate. Plain functions with Jacobians; the factor graph (src/fgo/dd_factors.hpp) calls them.
//
// DD pseudorange (GLIO eq. 4-6), per system, on the first-band code (select_signals' code1 of the rover;
// the base must carry the same code, so that the receivers' code biases cancel):
//   z_s = (P_r^s - P_b^s) - (P_r^w - P_b^w)             w: the reference ("master") satellite
//   h_s(p) = (rho(p, s) - rho_b^s) - (rho(p, w) - rho_b^w)
//   r_s = z_s - h_s(p),   d r_s / d p = (u^s - k^s) - (u^w - k^w)
// rho(p, s) = |p_s - p| + w_e / c (x_s y - y_s x) (geometric_range_m: Sagnac to first order), p_s the
// satellite at the rover's own transmission time (from its pseudorange), rho_b^s likewise for the base,
// u the unit vector receiver -> satellite, k = w_e / c (-y_s, x_s, 0) the Sagnac term's gradient.
// The receiver clocks cancel between satellites, the satellite clocks and orbit errors, the ionosphere
// and troposphere (mostly: short baseline) between receivers; none of them is modelled. The reference is
// the satellite of highest rover elevation (GLIO) among those usable at both receivers.
// Noise: each undifferenced code has var = a^2 + b^2 / sin^2(el) (el at that receiver; a, b the
// options); the between-receiver single difference SD_s has var_s = var_r^s + var_b^s; the DD rows
// SD_s - SD_w share SD_w, so their covariance is C = diag(var_s) + var_w 1 1' (full, not diagonal: the
// correlation is 0.5 for equal variances). The rows are whitened by L^-1 with C = L L' (Cholesky).
// GLONASS is left out (FDMA: the receivers' inter-frequency code biases do not cancel between satellites).
//
// Doppler (GLIO eq. 11-13), per satellite, as a range rate [m/s] rather than Hz (the same factor scaled
// by the wavelength): the measured range rate -lambda D (RINEX: D > 0 approaching) against
//   h = u . (v_s - v) - c ddt_s + Sagnac rate + drift      (predict_range_rate, doppler_velocity.hpp)
// with drift = c ddt_r [m/s] of the receiver (one per receiver, shared by all systems), ddt_s the
// broadcast source's satellite clock drift (incl. the relativistic rate), Sagnac rate
// w_e / c (vx_s y + x_s vy - vy_s x - y_s vx). r = -lambda D - h; d r / d v = -d h / d v, d r / d drift = -1,
// d r / d p = -d h / d p (the line of sight turning, ~1e-4 m/s per metre). Variance a^2 + b^2 / sin^2(el)
// (GLIO: sigma_d = sigma_rho / 10). First-band Doppler (first_band_doppler); GLONASS left out as in
// solve_doppler_velocity.
//
// Units: m, m/s, ECEF, GPST. Elevations (weights, mask, reference choice) come from an approximate rover
// position given once (the keyframe's prediction), so the weights stay fixed while the graph iterates.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"
#include "gilnav/gnss/satellite_source.hpp"
#include "gilnav/gnss/signal_selection.hpp"
#include "gilnav/io/rinex_obs.hpp"

namespace gilnav {

struct DdOptions {
  double elevation_mask_deg = 10.0;     // at the rover and at the base
  double code_sigma_a_m = 0.0;          // undifferenced code: var = a^2 + b^2 / sin^2(el)
  double code_sigma_b_m = 0.3;
  double doppler_sigma_a_m_s = 0.0;     // range rate: var = a^2 + b^2 / sin^2(el)
  double doppler_sigma_b_m_s = 0.03;    // GLIO: a tenth of the code's
  double max_time_diff_s = 0.005;       // rover and base epoch time tags must agree to this
};

// Variance a^2 + b^2 / sin^2(el), sin(el) floored at 0.05.
double elevation_variance(double a, double b, double el_rad);

// One satellite of a DD group: its rover state and code, and the base's part (constant: base fixed).
struct DdSatellite {
  SatId sat;
  SatelliteState rover_state;  // at the rover's transmission time
  double rover_code_m = 0.0;
  double base_code_m = 0.0;
  double base_range_m = 0.0;   // rho_b (with Sagnac) from the fixed base
  double el_rover_rad = 0.0, el_base_rad = 0.0;
  double sd_var_m2 = 0.0;      // variance of the between-receiver single difference
};

// The DD rows of one system at one epoch: row i is satellite sats[i] against ref.
struct DdGroup {
  GnssSystem system = GnssSystem::Unknown;
  ObsCode code;                 // the code of every row (rover and base)
  DdSatellite ref;
  std::vector<DdSatellite> sats;
  Eigen::VectorXd z_m;          // observed DD [m]
  Eigen::MatrixXd cov_m2;       // DD covariance (full)
  Eigen::MatrixXd sqrt_info;    // L^-1 (lower triangular), C = L L'
  int rows() const { return static_cast<int>(sats.size()); }
};

struct DdEpoch {
  GpsTime time;                 // the rover's epoch time
  std::vector<DdGroup> groups;  // one per system with >= 1 row
  // Satellites of the rover left out, by reason (system not used, no code, missing at the base / other
  // code at the base, no state, below the mask, non-finite values), and notes of whole-epoch problems.
  int no_code = 0, missing_at_base = 0, no_state = 0, below_mask = 0, not_finite = 0, single_satellite = 0;
  std::vector<std::string> notes;
  int rows() const;
};

// The DD groups of a rover epoch and the base epoch of the same time. p_rover_approx_ecef: for the
// elevations (weights, mask, reference); within tens of metres suffices. Epochs further apart than
// max_time_diff_s, a non-finite approximate position, or epochs with flags other than 0/1 give no
// groups and a note. Throws Error when the base position is not finite or near the geocentre (a
// configuration error). systems: the ones to use (GLONASS is skipped in any case).
DdEpoch build_double_differences(const ObsEpoch& rover, const ObsEpoch& base, const SatelliteSource& source,
                                 const SignalPriorities& signals, const std::vector<GnssSystem>& systems,
                                 const Eigen::Vector3d& p_base_ecef, const Eigen::Vector3d& p_rover_approx_ecef,
                                 const DdOptions& opt);

// The group's unwhitened residuals z - h(p) [m] at the rover antenna position p (ECEF), and (when J is
// given) their Jacobian d r / d p (rows x 3).
void dd_residuals(const DdGroup& g, const Eigen::Vector3d& p_rover_antenna_ecef, Eigen::VectorXd* r,
                  Eigen::Matrix<double, Eigen::Dynamic, 3>* J = nullptr);
// The same whitened by sqrt_info (unit covariance).
void dd_whitened_residuals(const DdGroup& g, const Eigen::Vector3d& p_rover_antenna_ecef, Eigen::VectorXd* r,
                           Eigen::Matrix<double, Eigen::Dynamic, 3>* J = nullptr);

// One satellite's Doppler as a range rate.
struct RangeRateRow {
  SatId sat;
  SatelliteState state;  // at the rover's transmission time
  double rdot_obs_m_s = 0.0;  // -lambda D
  double sigma_m_s = 0.0;
  double el_rad = 0.0;
};

struct RangeRateRowCounts {
  int no_doppler = 0, no_state = 0, below_mask = 0, not_finite = 0;
};

// The Doppler rows of a rover epoch (satellites of `systems` with a first-band code and a usable
// Doppler on its band, above the mask at p_rover_approx_ecef). Nothing for a non-finite position.
std::vector<RangeRateRow> doppler_rows(const ObsEpoch& rover, const SatelliteSource& source, const SignalPriorities& signals,
                                     const std::vector<GnssSystem>& systems, const Eigen::Vector3d& p_rover_approx_ecef,
                                     const DdOptions& opt, RangeRateRowCounts* counts = nullptr);

// r = rdot_obs - h(p, v, drift) [m/s] (unwhitened) and its Jacobians (each optional): d r / d v (1x3),
// d r / d drift, d r / d p (1x3).
double doppler_residual(const RangeRateRow& row, const Eigen::Vector3d& p_rover_antenna_ecef, const Eigen::Vector3d& v_rover_antenna_ecef,
                        double clock_drift_m_s, Eigen::RowVector3d* d_v = nullptr, double* d_drift = nullptr,
                        Eigen::RowVector3d* d_p = nullptr);

}  // namespace gilnav
