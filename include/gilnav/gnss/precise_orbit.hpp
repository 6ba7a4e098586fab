// Precise satellite orbits from SP3: position by Lagrange polynomial interpolation (Neville's scheme)
// of the ECEF samples, velocity by differentiating the same interpolant; SP3 clock by linear
// interpolation.
//
// Frames and units: positions [m] of the satellite centre of mass in the SP3 terrestrial frame
// (ITRF/IGS realisation, ECEF), velocities [m/s] in the same rotating frame, clocks [s] without the
// relativistic periodic term (the caller adds it). Times GPST.
//
// Availability (never an exception): a satellite absent from the SP3, a query inside a data gap
// (consecutive samples more than max_gap_factor * interval apart), or further than
// max_extrapolation_s beyond the first/last sample of a contiguous run returns nullopt. The window of
// num_points samples is centred on the query and stays inside the contiguous run containing it;
// runs shorter than num_points use all their samples down to min_points, below that nullopt.
//
// Accuracy measured on GRG 15-min orbits (test/precise_orbit_test.cpp): leave-one-out (30-min hole)
// RMS 1.4 mm GPS away from the day seam (up to 3 cm at the seam, where the daily arcs disagree),
// 3 mm GLONASS, 2 mm Galileo, but 9 cm (max 23 cm) for the eccentric Galileo E14/E18; in the first/
// last interval of a single file about 1 cm; extrapolating a full interval beyond the last sample is
// only decimetre-level (GPS median 0.35 m, worst 3 m): join the neighbouring day where possible.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <unordered_map>
#include <vector>

#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"
#include "gilnav/io/sp3.hpp"

namespace gilnav {

struct PreciseOrbitOptions {
  int num_points = 11;               // polynomial order + 1 (order 10, IGS practice for 15-min SP3)
  int min_points = 9;                // shortest usable contiguous run (fewer: dm-level errors)
  double max_gap_factor = 1.5;       // spacing > factor * interval is a gap
  double max_extrapolation_s = -1;   // beyond a run's ends; < 0: one sample interval
  double max_clock_gap_factor = 1.5; // SP3 clock: linear interpolation only between samples this close
};

struct OrbitState {
  Eigen::Vector3d p_ecef_m{0, 0, 0};
  Eigen::Vector3d v_ecef_mps{0, 0, 0};
  // Query before the first or after the last sample of its contiguous run: extrapolated, accuracy
  // decimetre-level at one interval (the caller may down-weight or drop the satellite).
  bool extrapolated = false;
};

class PreciseOrbit {
 public:
  PreciseOrbit() = default;
  explicit PreciseOrbit(const Sp3Data& sp3, const PreciseOrbitOptions& opt = {});

  // Position and velocity at GPST t; nullopt when not available (see above).
  std::optional<OrbitState> state(SatId sat, const GpsTime& t) const;
  std::optional<Eigen::Vector3d> position_ecef_m(SatId sat, const GpsTime& t) const;
  // SP3 clock bias [s] by linear interpolation between adjacent valid samples; exact at samples;
  // nullopt across a gap, at a clock event flag between the samples, or outside the data.
  std::optional<double> sp3_clock_s(SatId sat, const GpsTime& t) const;

  bool has(SatId sat) const { return series_.count(sat) != 0; }
  std::vector<SatId> satellites() const;
  std::vector<SatId> missing(const std::vector<SatId>& wanted) const;
  double interval_s() const { return interval_s_; }
  // Time span covered by any satellite (first/last sample); nullopt when empty.
  std::optional<std::pair<GpsTime, GpsTime>> span() const;

 private:
  struct Series {
    std::vector<GpsTime> t;
    std::vector<Eigen::Vector3d> p_ecef_m;
    std::vector<double> clock_s;  // NaN when missing
    std::vector<char> clock_event;
  };
  std::unordered_map<SatId, Series> series_;
  PreciseOrbitOptions opt_;
  double interval_s_ = 900.0;
};

// Lagrange interpolation at x of the polynomial through (x[i], y[i]), i < n (distinct x), by
// Neville's scheme; also its derivative d/dx. Exposed for tests. n <= 32.
void neville_interpolate(const double* x, const Eigen::Vector3d* y, int n, double at, Eigen::Vector3d* value,
                         Eigen::Vector3d* derivative);

}  // namespace gilnav
