// Simulated GNSS observations (simulator, issue 4) on two frequencies per system:
//   GPS      C1C L1C D1C S1C + C2W L2W D2W S2W   (or C5Q L5Q D5Q S5Q with gps_l5)
//   Galileo  C1C L1C D1C S1C + C5Q L5Q D5Q S5Q
//   BeiDou   C2I L2I D2I S2I + C6I L6I D6I S6I
//
// Model, per epoch time tag T (receiver time, on the interval grid) and satellite:
//   t_rx = T - dtr(T) (true GPST of reception), p_rcv = trajectory(t_rx);
//   t_tx iterated from the flight time tau: rho = |R3(we tau) p_sat(t_tx) - p_rcv| (exact Sagnac);
//   P_f = rho + c (dtr - dts) + T_trop + I_f + d_nlos + e_P          [m]
//   L_f = (rho + c (dtr - dts) + T_trop - I_f + d_nlos) / lambda_f + N_f + e_L / lambda_f   [cycles]
//   D_f = -(rho_dot + c (ddtr - ddts)) / lambda_f + e_D              [Hz]
//   S_f = C/N0 [dB-Hz] = cn0_zenith - (cn0_zenith - cn0_horizon) (1 - sin el) - cn0 loss (NLOS)
// with dts the constellation's true clock incl. the relativistic term (SimConstellation::true_state),
// dtr = offset + drift (T - start) + random walk, T_trop = ZHD m_h + ZWD m_w (a_priori_zenith_delays
// and the Niell mapping function of gnss/troposphere.hpp, as the SPP uses), I_f = Klobuchar L1 delay
// (SimConstellation::klobuchar) * (f_L1 / f)^2, N_f a random integer per arc, noise e white Gaussian
// with sigma = sigma_zenith / sin(el) (code, phase; Doppler constant). Group delays, antenna offsets,
// phase wind-up, Shapiro delay and tides are NOT simulated (zero).
// Visibility: a satellite is observed above the elevation mask unless the callback says Blocked; an
// Nlos result adds extra_delay_m to code and phase and lowers C/N0; multipath_code_m /
// multipath_phase_m are added to code / phase on any visible path. An arc starts at the first epoch of
// visibility: new ambiguities, and (except at the first epoch of the run) LLI bit 0 on the phases.
// Units: ECEF m, m/s; GPST; s. Deterministic for a seed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"
#include "gilnav/io/rinex_obs.hpp"
#include "gilnav/sim/constellation.hpp"

namespace gilnav {

enum class SignalPath : uint8_t { LineOfSight, Blocked, Nlos };

struct Visibility {
  SignalPath path = SignalPath::LineOfSight;
  double extra_delay_m = 0.0;  // Nlos: excess path length of the reflected signal [m]
  double cn0_loss_db = 0.0;    // Nlos: C/N0 attenuation (default 8 dB when 0)
  // Multipath (any visible path): errors added to the code and phase of both bands [m].
  double multipath_code_m = 0.0;
  double multipath_phase_m = 0.0;
};

// (satellite, receiver ECEF position, satellite ECEF position at transmission in the reception frame)
using VisibilityFn = std::function<Visibility(const SatId&, const Eigen::Vector3d&, const Eigen::Vector3d&)>;
using TrajectoryFn = std::function<Eigen::Vector3d(const GpsTime&)>;  // t (GPST) -> p_ecef [m]

// GPS, Galileo, BeiDou (out of line: an inlined initializer list trips GCC 12 -Wmaybe-uninitialized).
std::vector<GnssSystem> sim_default_systems();

struct GnssObsSimOptions {
  GpsTime start;                 // first epoch time tag (GPST receiver time)
  double duration_s = 600.0;     // epochs start, start + interval, ... <= start + duration
  double interval_s = 1.0;
  std::vector<GnssSystem> systems = sim_default_systems();
  bool gps_l5 = false;           // GPS second frequency L5 (C5Q/L5Q) instead of L2 (C2W/L2W)
  double elevation_mask_deg = 5.0;
  uint64_t seed = 2;
  // Noise (1-sigma at zenith, scaled by 1 / sin(el)); 0 disables.
  double code_sigma_m = 0.3;
  double phase_sigma_m = 0.003;
  double doppler_sigma_hz = 0.05;
  double cn0_zenith_dbhz = 50.0, cn0_horizon_dbhz = 35.0;
  // Receiver clock: offset [s], drift [s/s], random walk [s/sqrt(s)].
  double rx_clock_offset_s = 2e-7;
  double rx_clock_drift_s_s = 5e-10;
  double rx_clock_random_walk_s_sqrt_s = 1e-11;
  bool troposphere = true;
  bool ionosphere = true;
  double rel_humidity = 0.5;
};

// Truth of one simulated satellite at one epoch (for tests and evaluation).
struct SimSatTruth {
  SatId sat;
  double el_rad = 0.0, az_rad = 0.0;
  double range_m = 0.0;         // rho incl. Earth rotation
  double sat_clock_s = 0.0;     // dts incl. relativistic term
  double tropo_m = 0.0;
  double iono_l1_m = 0.0;       // at 1575.42 MHz; I_f = iono_l1 (1575.42e6 / f)^2
  double nlos_delay_m = 0.0;
  double code_noise_m[2] = {0.0, 0.0};   // the noise drawn (band 1, band 2)
  double code_sigma_m = 0.0;    // sigma used for the code of this satellite (band 1 and 2)
  SignalPath path = SignalPath::LineOfSight;
  Eigen::Vector3d p_sat_ecef = Eigen::Vector3d::Zero();  // at t_tx, ECEF of t_tx
  GpsTime t_tx;
};

struct SimEpoch {
  ObsEpoch obs;              // time = time tag T; rx clock not written into the record
  GpsTime t_rx;              // true reception time (GPST)
  double rx_clock_s = 0.0;   // dtr
  Eigen::Vector3d p_rcv_ecef = Eigen::Vector3d::Zero();
  std::vector<SimSatTruth> truth;  // the observed satellites, in obs.sats order
};

// Observation codes written for a system (header order): C L D S of band 1, then of band 2.
std::vector<ObsCode> sim_obs_codes(GnssSystem sys, bool gps_l5 = false);
// The two carrier bands (RINEX band digits) simulated for a system.
std::pair<int, int> sim_bands(GnssSystem sys, bool gps_l5 = false);

// RINEX 3.04 header for the simulated file: mixed, GPS time, obs types per system, interval,
// approximate position, SIGNAL STRENGTH UNIT "DBHZ", marker name.
RinexObsHeader sim_rinex_obs_header(const GnssObsSimOptions& opt, const Eigen::Vector3d& approx_ecef_m,
                                    const std::string& marker_name = "SIM");

// Runs the whole interval. visibility may be empty (all line of sight above the mask).
std::vector<SimEpoch> simulate_gnss_obs(const SimConstellation& constellation, const GnssObsSimOptions& opt,
                                        const TrajectoryFn& trajectory, const VisibilityFn& visibility = {});

std::vector<ObsEpoch> observation_epochs(const std::vector<SimEpoch>& sim);

}  // namespace gilnav
