// Receiver velocity from Doppler: the range-rate model as a plain function with its Jacobian (shared by
// the least-squares velocity below, the EKF's Doppler updater and the factor graph), and a weighted
// least-squares velocity and clock drift of one epoch with iterative outlier rejection.
//
// RINEX Doppler D [Hz] is positive for an approaching satellite (RINEX 3 section 3.4), so the measured
// range rate is -lambda D. With u the unit vector receiver -> satellite:
//   rdot = u . (v_sat - v_rcv) + c ddt_rcv - c ddt_sat + Sagnac rate
//   Sagnac rate = w_e / c (v_sat,x p_y + x_sat v_y - v_sat,y p_x - y_sat v_x)  (RTKLIB's form, written from
//   the Sagnac correction's time derivative)
// d rdot / d v_rcv = -u' + w_e / c (-y_sat, x_sat, 0),
// d rdot / d p_rcv = -(v_sat - v_rcv)' (I - u u') / rho + w_e / c (-v_sat,y, v_sat,x, 0)  (rho: the range),
// d rdot / d (c ddt_rcv) = 1. The Sagnac parts are ~1e-5 of the rest; the position part is ~1e-4 m/s
// per metre (the line of sight turning).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <vector>

#include "gilnav/core/satellite.hpp"
#include "gilnav/gnss/satellite_source.hpp"
#include "gilnav/gnss/signal_selection.hpp"

namespace gilnav {

struct RangeRatePrediction {
  double rdot_m_s = 0.0;                               // predicted range rate without the receiver drift
  Eigen::Vector3d d_v_rcv = Eigen::Vector3d::Zero();  // -u (+ Sagnac)
  Eigen::Vector3d d_p_rcv = Eigen::Vector3d::Zero();  // the line of sight turning (+ Sagnac)
  double el_rad = 0.0;
};

// The range rate predicted for a receiver at p_rcv moving with v_rcv (ECEF), without the receiver
// clock drift term (add c ddt_rcv).
RangeRatePrediction predict_range_rate(const SatelliteState& sat, const Eigen::Vector3d& p_rcv_ecef, const Eigen::Vector3d& v_rcv_ecef);

// The Doppler of a satellite on the band of the selected first-band code (select_signals): the one with
// the code's attribute when it has a usable value, else another usable one on the band, else (so that
// the caller can count it) an unusable one (zero or non-finite: the receiver wrote none); nullptr when
// the band has no Doppler at all.
const ObsSignal* first_band_doppler(const ObsEpoch& epoch, const SatObs& sat, const SelectedSignals& sig);
inline bool usable_doppler(const ObsSignal& d) { return d.value != 0.0 && std::isfinite(d.value); }

struct DopplerVelocityOptions {
  double doppler_sigma_m_s = 0.1;   // range-rate sigma at the zenith [m/s]; var = s^2 (1 + 1/sin^2(el))
  double elevation_mask_deg = 10.0;
  double outlier_sigma_factor = 4.0;  // residuals beyond this many sigmas are removed one at a time
  int min_satellites = 5;            // after outlier removal (4 unknowns + 1 redundancy)
};

struct DopplerVelocity {
  Eigen::Vector3d v_ecef = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_v_ecef = Eigen::Matrix3d::Zero();
  double drift_m_s = 0.0;  // c ddt of the receiver
  int num_used = 0;
  int num_rejected = 0;
};

// Velocity of a receiver at p_rcv (a position within tens of metres suffices) from the first-band
// Doppler of every satellite with a state; nullopt when too few satellites remain.
std::optional<DopplerVelocity> solve_doppler_velocity(const ObsEpoch& epoch, const SatelliteSource& source,
                                                      const SignalPriorities& signals, const Eigen::Vector3d& p_rcv_ecef,
                                                      const std::vector<GnssSystem>& systems, const DopplerVelocityOptions& opt);

}  // namespace gilnav
