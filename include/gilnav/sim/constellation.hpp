// Synthetic GNSS constellations (simulator, issue 4): nominal Walker-type GPS, Galileo and BeiDou
// (MEO, IGSO, GEO) orbits, satellite clocks, and the products a real run would read: broadcast
// records (RINEX nav), SP3 orbits and RINEX clocks.
//
// Orbits: J2-free Keplerian ellipses from published nominal parameters
//   GPS      Walker 30/6/1 (default; 24/6/2 with 4 a plane), i = 55 deg, a = 26559.7 km  PRN G01..
//   Galileo  Walker 24/3/1, i = 56 deg, a = 29600 km                              PRN E01..E24
//   BeiDou   MEO Walker 24/3/1, i = 55 deg, a = 27906 km                         PRN C19..C37, C41..C45
//            IGSO 3 sats, i = 55 deg, geosynchronous, ground track centred on 118 E, PRN C38..C40
//            GEO at 140, 80, 110.5 E (i = 0), PRN C01..C03 (BeiDou GEO PRNs, so kepler_state and
//            RTKLIB apply the ICD GEO rotation to their records)
// Small eccentricities (<= 0.01, deterministic per satellite) give a non-zero relativistic clock term.
// One KeplerEphemeris per satellite every nav_interval_s (toe = toc on the grid; BeiDou on whole BDT
// hours). All records of a satellite describe the same Keplerian orbit exactly, and the "true" orbit
// IS kepler_state of the (true) record nearest in time (record()). The broadcast records (ephemerides(),
// nav_data()) are these, or, with broadcast_*_sigma > 0, copies with per-record errors: radial (a + dr,
// delta_n keeping the mean motion), along-track (M0 + ds / a), cross-track (i0 + dc1 / a, Omega0 +
// dc2 / (a sin i)), clock (af0 + dt), each drawn N(0, sigma) per record, constant over the record and
// jumping at the next one, as real broadcast errors do at an IODE change; precise products stay exact.
// Harmonic corrections, omega_dot, idot, group delays are 0.
//
// Clocks: satellite clock minus system time = offset + drift (t - t0) + random walk (white frequency
// noise, sigma clock_random_walk_s_sqrt_s * sqrt(dt), sampled on a clock_step_s grid and linearly
// interpolated). The broadcast polynomial is af0 = true clock at toc, af1 = drift, af2 = 0, so the
// broadcast clock error is the random-walk increment since toc (cm level). SP3 / CLK clocks are the true
// clock without the periodic relativistic term (IGS convention); the observable clock adds it
// (kepler_state's dt_rel_s, equal to -2 r.v / c^2 for a Keplerian orbit).
// Satellite antennas (satellite_antennas(), written by the dataset as gnss/satellites.atx): one ANTEX
// satellite entry per PRN, valid from 2000-01-01, with phase-centre offsets of the size of the IGS20
// values (body frame of the IGS yaw-steering convention: x toward the Sun side, z toward the Earth):
//   GPS "BLOCK IIF"   G01 (0.394, 0, 1.25), G02 (0.394, 0, 1.25), G05 (0.394, 0, 1.15) m
//   Galileo "GALILEO-2" E01 (0.125, -0.01, 0.80), E05 (0.125, -0.01, 0.70)
//   BeiDou "BEIDOU-3M" C02 (-0.20, 0, 1.10), C06 (-0.20, 0, 1.05); "BEIDOU-3I" / "BEIDOU-2G" (IGSO/GEO)
//     C02, C06 (0.60, 0, 1.10)
// each z plus a deterministic per-satellite spread of +-5 cm, and a small nadir PCV (NOAZI, 0..17 deg
// step 1 deg, +-3 mm, quadratic). The SP3 and broadcast orbits are the centre of mass; the simulator's
// observations (GnssObsSimOptions::satellite_antenna_offsets) see the phase centres.
// Frames/units: ECEF (the system's Earth-fixed frame, treated as identical) in m, m/s; times GPST; s.
// Deterministic for a seed (std::mt19937_64 + std::normal_distribution of the standard library used).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"
#include "gilnav/gnss/ephemeris.hpp"
#include "gilnav/io/antex.hpp"
#include "gilnav/io/rinex_clock.hpp"
#include "gilnav/io/rinex_nav.hpp"
#include "gilnav/io/sp3.hpp"

namespace gilnav {

struct ConstellationOptions {
  GpsTime start;                 // first epoch of interest (GPST)
  double duration_s = 86400.0;   // records / products cover [start - margin, start + duration + margin]
  bool gps = true, galileo = true, beidou = true;
  int gps_sats_per_plane = 5;    // 6 planes; 4 -> Walker 24/6/2, else Walker 6n/6/1 (5: 30 sats, as flown)
  bool beidou_igso = true, beidou_geo = true;
  uint64_t seed = 1;
  double nav_interval_s = 7200.0;            // one broadcast record per satellite per interval
  double clock_step_s = 30.0;                // random-walk grid (also the CLK interval)
  double clock_offset_max_s = 5e-4;          // |offset| drawn uniformly up to this
  double clock_drift_max_s_s = 1e-11;        // |drift| drawn uniformly up to this
  double clock_random_walk_s_sqrt_s = 2e-12; // white frequency noise [s/sqrt(s)]
  // Broadcast ephemeris errors, 1-sigma per record (0 = exact broadcast). Of the size of GPS/Galileo
  // (Montenbruck et al. 2015, GPS Solut. 19:321): radial 0.3, along 1.0, cross 0.6 m, clock 1.5 ns.
  double broadcast_radial_sigma_m = 0.0;
  double broadcast_along_sigma_m = 0.0;
  double broadcast_cross_sigma_m = 0.0;
  double broadcast_clock_sigma_s = 0.0;
  bool broadcast_errors() const {
    return broadcast_radial_sigma_m > 0 || broadcast_along_sigma_m > 0 || broadcast_cross_sigma_m > 0 ||
           broadcast_clock_sigma_s > 0;
  }
};

// Nominal orbit of one satellite. Angles rad, lengths m.
struct SimOrbit {
  SatId sat;
  double a_m = 0.0, e = 0.0, i_rad = 0.0;
  double node_lon_rad = 0.0;  // Earth-fixed longitude of the ascending node at t0 (MEO/IGSO)
  double arg_perigee_rad = 0.0;
  double m0_rad = 0.0;        // mean anomaly at t0
  bool geo = false;           // BeiDou GEO (circular, equatorial)
  double geo_lon_rad = 0.0;   // GEO: fixed longitude
  double clock_offset_s = 0.0, clock_drift_s_s = 0.0;
};

class SimConstellation {
 public:
  explicit SimConstellation(const ConstellationOptions& opt = {});

  const ConstellationOptions& options() const { return opt_; }
  const std::vector<SimOrbit>& orbits() const { return orbits_; }
  std::vector<SatId> satellites() const;
  // The broadcast records (what nav_data() writes; with errors when broadcast_*_sigma > 0).
  const std::vector<KeplerEphemeris>& ephemerides() const { return broadcast_; }
  // True record of sat with toe nearest to t (nullptr for an unknown satellite): the true orbit.
  const KeplerEphemeris* record(const SatId& sat, const GpsTime& t) const;

  // True state at GPST t: ECEF position/velocity, dt_sat_s = true clock + relativistic term (the
  // clock an observation sees), dt_rel_s, ddt_sat_s_s. Throws Error for an unknown satellite.
  BroadcastState true_state(const SatId& sat, const GpsTime& t) const;
  // True satellite clock minus system time, without the relativistic term [s].
  double true_clock_s(const SatId& sat, const GpsTime& t) const;

  KlobucharCoefficients klobuchar() const;  // the coefficients the simulated ionosphere uses
  RinexNavData nav_data() const;            // all records + Klobuchar (GPS and BeiDou) + leap seconds
  Sp3Data sp3(double interval_s = 900.0) const;          // true orbit + clock, whole covered span
  RinexClockData clock_data(double interval_s = 30.0) const;
  AntennaSet satellite_antennas() const;   // the satellites' antenna calibrations (see above)

  GpsTime first_time() const { return t_begin_; }  // span covered by records and clocks
  GpsTime last_time() const { return t_end_; }

 private:
  KeplerEphemeris make_record(const SimOrbit& o, const GpsTime& toe) const;
  int index_of(const SatId& sat) const;

  ConstellationOptions opt_;
  GpsTime t0_, t_begin_, t_end_;
  std::vector<SimOrbit> orbits_;
  std::vector<KeplerEphemeris> records_;              // grouped by satellite, toe ascending
  std::vector<KeplerEphemeris> broadcast_;            // records_ with the broadcast errors
  std::vector<std::pair<size_t, size_t>> rec_range_;  // per orbit: [first, last) in records_
  std::vector<std::vector<double>> clock_rw_s_;       // per orbit: random walk on the clock grid
};

}  // namespace gilnav
