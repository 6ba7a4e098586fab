// PPP filter regressions on simulated observations (sim library, GPS only, 1 Hz, kinematic mode).
//
// ReacquiredReflectedSatelliteDoesNotPullTheSolution: a satellite blocked for one epoch (a street
// pole) comes back with LLI, a new ambiguity, and for one epoch on a reflected path (NLOS, +35 m on
// code and phase), as in the open-sky drive of `gilnav sim` (tow 350127 and 350138 of week 2200).
// With the former sequential per-observation gate the outlier, coming early in the processing order,
// was tested against an almost uninformative state (kinematic position, white-noise clock) and taken
// in; the good observations after it then failed the gate, their ambiguities were reset, and the
// position jumped by 18-33 m. The epoch's outlier detection must not depend on that order.
//
// NoFalseSlipsFromLowElevationNoise: clean data (no slips, no multipath, white noise 0.3 m / 3 mm over
// sin(el)) must not trigger the geometry-free / Melbourne-Wubbena detectors. With fixed thresholds
// tuned for high satellites they fired on the noise of low ones, and every false alarm restarted the
// arcs, making the next one likelier (on the simulated drive: 424 GF/MW alarms in 20 min, no slip).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <vector>

#include "gilnav/core/frames.hpp"
#include "gilnav/filter/ppp_filter.hpp"
#include "gilnav/filter/spp.hpp"
#include "gilnav/gnss/satellite_source.hpp"
#include "gilnav/gnss/signal_selection.hpp"
#include "gilnav/io/rinex_obs.hpp"
#include "gilnav/sim/constellation.hpp"
#include "gilnav/sim/gnss_obs_sim.hpp"

namespace gilnav {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The simulator's true orbits and clocks (incl. the relativistic term) as the "precise products".
class TruthSource final : public SatelliteSource {
 public:
  explicit TruthSource(const SimConstellation& c) : c_(c) {}
  std::optional<SatelliteState> state(const SatId& sat, const GpsTime& t_tx) const override {
    const BroadcastState b = c_.true_state(sat, t_tx);
    SatelliteState s;
    s.p_ecef = b.p_ecef_m;
    s.v_ecef = b.v_ecef_m_s;
    s.dt_s = b.dt_sat_s;
    s.ddt_s_s = b.ddt_sat_s_s;
    return s;
  }

 private:
  const SimConstellation& c_;
};

const GpsTime kStart = GpsTime::from_week_tow(2200, 349200.0);

const SimConstellation& gps_constellation() {
  static const SimConstellation c([] {
    ConstellationOptions o;
    o.start = kStart;
    o.duration_s = 900.0;
    o.galileo = false;
    o.beidou = false;
    return o;
  }());
  return c;
}

// GPS only; the effects the simulator leaves out (by default) are not modelled either.
PppOptions sim_ppp_options() {
  PppOptions opt;
  opt.systems = {GnssSystem::GPS};
  opt.model.solid_tide = false;
  opt.model.satellite_antenna = false;
  opt.model.receiver_antenna = false;
  opt.model.shapiro = false;
  opt.model.wind_up = false;
  return opt;
}

Eigen::Vector3d sim_antenna() { return ecef_from_geodetic(Geodetic{30.53 * kDeg, 114.36 * kDeg, 25.0}); }

GnssObsSimOptions sim_options(double duration_s) {
  GnssObsSimOptions so;
  so.start = kStart;
  so.duration_s = duration_s;
  so.systems = {GnssSystem::GPS};
  so.elevation_mask_deg = 10.0;
  so.seed = 3;
  return so;
}

struct ReacquisitionRun {
  double max_error_m = 0.0;  // 3D, over the epochs after the blockage
  double error_before_m = 0.0;  // 3D, at the epoch before the blockage
  int min_phases_used = 1000;   // over the epochs after the blockage
  int satellites = 0;           // observed at the epoch before the blockage
  SatId outlier;
};

// Static antenna, processed in kinematic mode. The satellite `order_index` (0 = first in the epoch's
// order) of the epoch at t_block_s is blocked at t_block_s, reflected (NLOS) at t_block_s + 1, line
// of sight again from t_block_s + 2.
ReacquisitionRun run_reacquisition(int order_index, double t_block_s, double duration_s) {
  const Eigen::Vector3d p = sim_antenna();
  const GnssObsSimOptions so = sim_options(duration_s);
  const SimConstellation& c = gps_constellation();
  const auto trajectory = [&](const GpsTime&) { return p; };
  // Which satellite: the order_index-th one observed at t_block_s (a first pass without blockage).
  const std::vector<SimEpoch> clean = simulate_gnss_obs(c, so, trajectory);
  const size_t kb = static_cast<size_t>(std::lround(t_block_s / so.interval_s));
  ReacquisitionRun out;
  out.outlier = clean.at(kb).obs.sats.at(static_cast<size_t>(order_index)).sat;
  out.satellites = static_cast<int>(clean.at(kb - 1).obs.sats.size());
  const SatId bad = out.outlier;
  // The visibility hook has no time argument: the epoch is the one of the last trajectory call.
  long epoch_index = -1;
  const auto traj_t = [&](const GpsTime& t) {
    epoch_index = std::lround((t - kStart) / so.interval_s);
    return p;
  };
  const VisibilityFn vis = [&](const SatId& sat, const Eigen::Vector3d&, const Eigen::Vector3d&) {
    Visibility v;
    if (sat == bad && epoch_index == static_cast<long>(kb)) v.path = SignalPath::Blocked;
    if (sat == bad && epoch_index == static_cast<long>(kb) + 1) {
      v.path = SignalPath::Nlos;
      v.extra_delay_m = 35.0;
    }
    return v;
  };
  const std::vector<SimEpoch> sim = simulate_gnss_obs(c, so, traj_t, vis);

  TruthSource source(c);
  const RinexObsHeader header = sim_rinex_obs_header(so, p);
  PppFilter filter(sim_ppp_options(), SignalPriorities{}, source, nullptr, nullptr, header, /*static_mode=*/false);
  for (size_t k = 0; k < sim.size(); ++k) {
    // A single-point start 2 m off, with the true receiver clock; no SPP afterwards.
    SppSolution spp;
    spp.valid = true;
    spp.p_ecef = p + Eigen::Vector3d(1.2, -1.0, 1.3);
    spp.clock_m[static_cast<size_t>(GnssSystem::GPS)] = 299792458.0 * sim[k].rx_clock_s;
    spp.has_clock[static_cast<size_t>(GnssSystem::GPS)] = true;
    const auto e = filter.feed(sim[k].obs, k == 0 ? &spp : nullptr);
    EXPECT_TRUE(e.has_value()) << "epoch " << k << ": " << filter.last_failure();
    if (!e) continue;
    const double err = (e->p_ecef - p).norm();
    if (k + 1 == kb) out.error_before_m = err;
    if (k >= kb) {
      out.max_error_m = std::max(out.max_error_m, err);
      out.min_phases_used = std::min(out.min_phases_used, e->num_sats);
    }
  }
  return out;
}

TEST(PppFilterRegression, ReacquiredReflectedSatelliteDoesNotPullTheSolution) {
  // The outlier first, second and third in the processing order: the result must not depend on it.
  for (int order_index = 0; order_index < 3; ++order_index) {
    const ReacquisitionRun r = run_reacquisition(order_index, 240.0, 300.0);
    SCOPED_TRACE("outlier " + r.outlier.str() + ", order index " + std::to_string(order_index));
    std::printf("outlier %s: error before %.3f m, max after %.3f m, fewest phases used %d of %d\n", r.outlier.str().c_str(),
                r.error_before_m, r.max_error_m, r.min_phases_used, r.satellites);
    ASSERT_GE(r.satellites, 7);
    EXPECT_LT(r.error_before_m, 1.0);
    // Before the fix: jumps of tens of metres and 3-4 of 8-9 phases rejected (ambiguities reset).
    EXPECT_LT(r.max_error_m, r.error_before_m + 0.5);
    EXPECT_GE(r.min_phases_used, r.satellites - 2);
  }
}

TEST(PppFilterRegression, NoFalseSlipsFromLowElevationNoise) {
  const Eigen::Vector3d p = sim_antenna();
  const GnssObsSimOptions so = sim_options(1200.0);
  const SimConstellation& c = gps_constellation();
  const std::vector<SimEpoch> sim = simulate_gnss_obs(c, so, [&](const GpsTime&) { return p; });
  TruthSource source(c);
  PppFilter filter(sim_ppp_options(), SignalPriorities{}, source, nullptr, nullptr, sim_rinex_obs_header(so, p), false);
  SppSolution spp;
  spp.valid = true;
  spp.p_ecef = p;
  spp.clock_m[static_cast<size_t>(GnssSystem::GPS)] = 299792458.0 * sim.front().rx_clock_s;
  spp.has_clock[static_cast<size_t>(GnssSystem::GPS)] = true;
  int low = 0;  // satellite-epochs below 20 deg
  for (size_t k = 0; k < sim.size(); ++k) {
    for (const SimSatTruth& t : sim[k].truth) low += t.el_rad < 20.0 * kDeg;
    filter.feed(sim[k].obs, k == 0 ? &spp : nullptr);
  }
  const auto rej = filter.rejections();
  const auto count = [&](const char* key) { return rej.count(key) ? rej.at(key) : 0; };
  const int gf = count("cycle slip (GF)"), mw = count("cycle slip (MW)");
  std::printf("%zu epochs, %d satellite-epochs below 20 deg: GF %d, MW %d false alarms\n", sim.size(), low, gf, mw);
  ASSERT_GT(low, 1000);  // the test needs low satellites
  // Before the noise floors: GF 137, MW 33 on this run. A 4-sigma test on ~10000 values may fire once
  // or twice.
  EXPECT_LE(gf, 2);
  EXPECT_LE(mw, 2);
}

}  // namespace
}  // namespace gilnav
