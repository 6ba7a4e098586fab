// Satellite position, velocity and clock at signal transmission time, from broadcast ephemerides or
// from precise products, behind one interface so that SPP, PPP and the fusion filters do not care
// which. Also the transmission-time iteration shared by every range model.
//
// Clock convention: dt_s is the satellite clock offset against GPST [s] INCLUDING the relativistic
// periodic correction, referenced to the products' clock datum: broadcast GPS/QZSS clocks refer to
// the L1/L2 P(Y) ionosphere-free pair, Galileo I/NAV to E1/E5b, F/NAV to E1/E5a, BeiDou to B3I
// (group delays for other signals: broadcast_group_delay_s); IGS-style precise clocks to the
// ionosphere-free pair of the analysis centre (GPS P1/P2, Galileo E1/E5a for GRG).
#pragma once

#include <Eigen/Core>
#include <optional>

#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"

namespace gilnav {

class EphemerisStore;
class PreciseOrbit;
class PreciseClock;
struct KeplerEphemeris;
struct ObsCode;

struct SatelliteState {
  Eigen::Vector3d p_ecef = Eigen::Vector3d::Zero();  // at transmission, ECEF of transmission time [m]
  Eigen::Vector3d v_ecef = Eigen::Vector3d::Zero();  // [m/s]
  double dt_s = 0.0;                                 // clock offset incl. relativity [s]
  double ddt_s_s = 0.0;                              // clock drift [s/s]
  const KeplerEphemeris* eph = nullptr;              // broadcast record used (group delays), if any
  int glonass_channel = 0;                           // FDMA channel (broadcast GLONASS), else 0
};

class SatelliteSource {
 public:
  virtual ~SatelliteSource() = default;
  // State at GPST transmission time t_tx; nullopt when the satellite is not available then.
  virtual std::optional<SatelliteState> state(const SatId& sat, const GpsTime& t_tx) const = 0;
};

class BroadcastSatelliteSource final : public SatelliteSource {
 public:
  explicit BroadcastSatelliteSource(const EphemerisStore& store) : store_(store) {}
  std::optional<SatelliteState> state(const SatId& sat, const GpsTime& t_tx) const override;

 private:
  const EphemerisStore& store_;
};

class PreciseSatelliteSource final : public SatelliteSource {
 public:
  PreciseSatelliteSource(const PreciseOrbit& orbit, const PreciseClock& clock) : orbit_(orbit), clock_(clock) {}
  std::optional<SatelliteState> state(const SatId& sat, const GpsTime& t_tx) const override;

 private:
  const PreciseOrbit& orbit_;
  const PreciseClock& clock_;
};

// Transmission time from the reception time and the pseudorange: t_tx = t_rx - P/c - dt_sat(t_tx),
// two fixed-point steps (the clock changes by < 1e-12 s over a flight time). Returns the state at
// t_tx and t_tx itself; nullopt when the source has no state.
std::optional<SatelliteState> state_at_transmission(const SatelliteSource& src, const SatId& sat, const GpsTime& t_rx,
                                                    double pseudorange_m, GpsTime* t_tx);

// Broadcast group delay [s] to subtract from the broadcast clock for a single-frequency code of
// `code` (IS-GPS-200 20.3.3.3.3.2, Galileo OS SIS ICD 5.1.5, BeiDou ICD 5.2.4.10): GPS/QZSS L1: TGD,
// L2: gamma TGD; Galileo E1: BGD(E1,E5a) or BGD(E1,E5b) per the record's clock pair, E5a/E5b:
// gamma BGD; BeiDou B1I: TGD1, B2I: TGD2, B3I: 0. 0 where undefined (GLONASS, unknown bands).
double broadcast_group_delay_s(const KeplerEphemeris& eph, const ObsCode& code);

}  // namespace gilnav
