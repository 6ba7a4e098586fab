// Simulated GNSS observations (sim/gnss_obs_sim): consistency with the project's own models, SPP,
// RINEX round trip, cycle slips, NLOS, and RTKLIB SPP on the written files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include "gilnav/core/frames.hpp"
#include "gilnav/filter/spp.hpp"
#include "gilnav/gnss/ephemeris.hpp"
#include "gilnav/gnss/geometry.hpp"
#include "gilnav/gnss/klobuchar.hpp"
#include "gilnav/gnss/satellite_source.hpp"
#include "gilnav/gnss/signal_selection.hpp"
#include "gilnav/gnss/signals.hpp"
#include "gilnav/gnss/troposphere.hpp"
#include "gilnav/io/product_writers.hpp"
#include "gilnav/io/rinex_nav_writer.hpp"
#include "gilnav/io/rinex_obs.hpp"
#include "gilnav/io/rinex_obs_writer.hpp"
#include "gilnav/sim/gnss_obs_sim.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

const GpsTime kStart = gpst_from_calendar(CalendarTime{2026, 3, 10, 2, 0, 0.0});
const Eigen::Vector3d kSite = ecef_from_geodetic(Geodetic{30.5 * kDegToRad, 114.3 * kDegToRad, 40.0});

const SimConstellation& constellation() {
  static const SimConstellation c([] {
    ConstellationOptions o;
    o.start = kStart;
    o.duration_s = 3600.0;
    o.seed = 11;
    return o;
  }());
  return c;
}

GnssObsSimOptions sim_options(double duration_s = 600.0) {
  GnssObsSimOptions o;
  o.start = kStart;
  o.duration_s = duration_s;
  o.seed = 5;
  return o;
}

const std::vector<SimEpoch>& static_run() {
  static const std::vector<SimEpoch> r =
      simulate_gnss_obs(constellation(), sim_options(), [](const GpsTime&) { return kSite; });
  return r;
}

TEST(GnssObsSim, EpochsAndSignals) {
  const auto& run = static_run();
  ASSERT_EQ(run.size(), 601u);
  for (const SimEpoch& e : run) {
    EXPECT_GE(e.obs.sats.size(), 20u);
    for (const SatObs& s : e.obs.sats) EXPECT_EQ(s.count, 8);
  }
  EXPECT_EQ(run[1].obs.time - run[0].obs.time, 1.0);
}

// Code minus the model recomputed from the project's functions at the true position: the injected
// noise (0.3 m / sin el) within 10 %.
TEST(GnssObsSim, CodeAndPhaseResidualsHaveInjectedStatistics) {
  const auto& run = static_run();
  const SimConstellation& c = constellation();
  EphemerisStore store;
  for (const KeplerEphemeris& r : c.ephemerides()) store.add(r);
  const KlobucharCoefficients k = c.klobuchar();
  const Geodetic g = geodetic_from_ecef(kSite);
  const ZenithDelays zen = a_priori_zenith_delays(g.lat, g.h, 0.5);
  double s2_code = 0, s2_phase = 0, worst_model = 0;
  int n = 0, n_phase = 0;
  std::map<SatId, std::vector<std::pair<double, double>>> phase_res;  // (residual, sigma) per arc
  for (const SimEpoch& e : run) {
    for (size_t i = 0; i < e.obs.sats.size(); ++i) {
      const SatId sat = e.obs.sats[i].sat;
      const GpsTime t_rx = e.obs.time - e.rx_clock_s;
      double tau = 0.07, rho = 0;
      Eigen::Vector3d p;
      for (int it = 0; it < 5; ++it) {
        p = store.state(sat, t_rx - tau)->p_ecef_m;
        rho = geometric_range_m(p, kSite);
        tau = rho / kSpeedOfLightMps;
      }
      const BroadcastState st = kepler_state(*c.record(sat, t_rx - tau), t_rx - tau);
      const double dts = c.true_clock_s(sat, t_rx - tau) + st.dt_rel_s;
      const AzEl ae = azimuth_elevation(kSite, p);
      const MappingFunctions mf = niell(mjd_from_calendar(calendar_from_gpst(e.obs.time)), g.lat, g.h, ae.el_rad);
      const double tropo = zen.zhd_m * mf.hydrostatic + zen.zwd_m * mf.wet;
      const double i1 = klobuchar_delay_l1_m(k.alpha, k.beta, g.lat, g.lon, ae.az_rad, ae.el_rad, e.obs.time);
      const auto bands = sim_bands(sat.system);
      const double f1 = carrier_frequency_hz_or_throw(sat.system, bands.first);
      const double iono = i1 * std::pow(freq::kGpsL1Hz / f1, 2);
      const double model = rho + kSpeedOfLightMps * (e.rx_clock_s - dts) + tropo;
      const std::vector<ObsCode> codes = sim_obs_codes(sat.system);
      const double sigma = 0.3 / std::sin(ae.el_rad);
      const double res = *e.obs.value(sat, codes[0]) - model - iono;
      s2_code += (res / sigma) * (res / sigma);
      ++n;
      worst_model = std::max(worst_model, std::fabs(res - e.truth[i].code_noise_m[0]));
      const double lambda = kSpeedOfLightMps / f1;
      const double lres = *e.obs.value(sat, codes[1]) * lambda - model + iono;
      phase_res[sat].emplace_back(lres, 0.003 / std::sin(ae.el_rad));
    }
  }
  for (auto& [sat, v] : phase_res) {
    // The ambiguity (constant in metres over the single arc of a satellite) is removed by the
    // weighted mean.
    double sw = 0, swx = 0;
    for (const auto& [x, sg] : v) {
      sw += 1.0 / (sg * sg);
      swx += x / (sg * sg);
    }
    const double mean = swx / sw;
    for (const auto& [x, sg] : v) s2_phase += (x - mean) * (x - mean) / (sg * sg);
    n_phase += static_cast<int>(v.size()) - 1;
  }
  const double code_std = std::sqrt(s2_code / n), phase_std = std::sqrt(s2_phase / n_phase);
  std::printf("normalised code residual std %.3f (n = %d), phase %.3f, model agreement %.4f m\n", code_std, n,
              phase_std, worst_model);
  EXPECT_NEAR(code_std, 1.0, 0.1);
  EXPECT_NEAR(phase_std, 1.0, 0.1);
  EXPECT_LT(worst_model, 0.02);  // our model and the simulator agree to the broadcast-clock error
}

TEST(GnssObsSim, SppOnStaticDataWithinTwoMetres) {
  const auto& run = static_run();
  EphemerisStore store;
  for (const KeplerEphemeris& r : constellation().ephemerides()) store.add(r);
  const BroadcastSatelliteSource src(store);
  SppOptions opt;
  opt.systems = {GnssSystem::GPS, GnssSystem::Galileo, GnssSystem::BeiDou};
  opt.ionosphere = "iono_free";
  const SppSolver solver(opt, SignalPriorities(), src, constellation().klobuchar());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<double> errs;
  double s2 = 0;
  for (const SimEpoch& e : run) {
    const SppSolution s = solver.solve(e.obs);
    ASSERT_TRUE(s.valid) << s.failure;
    mean += s.p_ecef;
    errs.push_back((s.p_ecef - kSite).norm());
    s2 += errs.back() * errs.back();
  }
  const int n = static_cast<int>(errs.size());
  mean /= n;
  std::sort(errs.begin(), errs.end());
  const double err = (mean - kSite).norm(), p95 = errs[static_cast<size_t>(0.95 * (n - 1))];
  std::printf("SPP (iono-free, G+E+C) over %d epochs: mean position error %.3f m, 3D RMS %.3f m, 95%% %.3f m, "
              "worst %.3f m\n", n, err, std::sqrt(s2 / n), p95, errs.back());
  EXPECT_LT(err, 2.0);
  EXPECT_LT(p95, 4.0);   // iono-free code noise: ~3 x 0.3 m / sin(el) a satellite
  EXPECT_LT(errs.back(), 10.0);
}

TEST(GnssObsSim, RinexRoundTrip) {
  namespace fs = std::filesystem;
  const auto& run = static_run();
  const fs::path dir = test::temp_dir("gnss_obs_sim_rt");
  const std::string path = (dir / "sim.obs").string();
  const std::vector<ObsEpoch> epochs = observation_epochs(run);
  write_rinex_obs(path, sim_rinex_obs_header(sim_options(), kSite), epochs);
  const RinexObsData back = read_rinex_obs(path);
  EXPECT_TRUE(back.warnings.empty());
  ASSERT_EQ(back.epochs.size(), epochs.size());
  for (size_t k = 0; k < epochs.size(); ++k) {
    const ObsEpoch& a = epochs[k];
    const ObsEpoch& b = back.epochs[k];
    ASSERT_EQ(a.time, b.time);
    ASSERT_EQ(a.sats.size(), b.sats.size());
    for (size_t i = 0; i < a.sats.size(); ++i) {
      ASSERT_EQ(a.sats[i].sat, b.sats[i].sat);
      for (const ObsSignal* s = a.begin(a.sats[i]); s != a.end(a.sats[i]); ++s) {
        const ObsSignal* t = b.find(a.sats[i].sat, s->code);
        ASSERT_NE(t, nullptr);
        EXPECT_NEAR(s->value, t->value, 1e-6);
        EXPECT_EQ(s->lli, t->lli);
        EXPECT_EQ(s->ssi, t->ssi);
      }
    }
  }
  fs::remove_all(dir);
}

TEST(GnssObsSim, BlockageGivesCycleSlipAndNlosDelay) {
  GnssObsSimOptions o = sim_options(120.0);
  o.code_sigma_m = o.phase_sigma_m = o.doppler_sigma_hz = 0.0;
  const auto clean = simulate_gnss_obs(constellation(), o, [](const GpsTime&) { return kSite; });
  ASSERT_FALSE(clean.empty());
  // Pick the first GPS and Galileo satellites of the first epoch.
  SatId g, e;
  for (const SatObs& s : clean[0].obs.sats) {
    if (s.sat.system == GnssSystem::GPS && !g.valid()) g = s.sat;
    if (s.sat.system == GnssSystem::Galileo && !e.valid()) e = s.sat;
  }
  ASSERT_TRUE(g.valid() && e.valid());
  // The callback has no time argument: the trajectory records the time it was last asked for.
  const GpsTime t_block0 = kStart + 30.0, t_block1 = kStart + 60.0;
  GpsTime current;
  const TrajectoryFn traj = [&](const GpsTime& t) {
    current = t;
    return kSite;
  };
  const VisibilityFn scene = [&](const SatId& sat, const Eigen::Vector3d&, const Eigen::Vector3d&) {
    Visibility v;
    if (sat == g && current >= t_block0 - 0.1 && current < t_block1 - 0.1) v.path = SignalPath::Blocked;
    if (sat == e) {
      v.path = SignalPath::Nlos;
      v.extra_delay_m = 12.5;
    }
    return v;
  };
  const auto run = simulate_gnss_obs(constellation(), o, traj, scene);
  ASSERT_EQ(run.size(), clean.size());
  const std::vector<ObsCode> gc = sim_obs_codes(GnssSystem::GPS), ec = sim_obs_codes(GnssSystem::Galileo);
  int slips = 0;
  for (size_t k = 0; k < run.size(); ++k) {
    const double t = run[k].obs.time - kStart;
    const ObsSignal* l1 = run[k].obs.find(g, gc[1]);
    if (t >= 30.0 && t < 60.0) {
      EXPECT_EQ(l1, nullptr) << t;
      continue;
    }
    ASSERT_NE(l1, nullptr) << t;
    EXPECT_EQ(l1->lli, t == 60.0 ? 1 : 0) << t;
    slips += l1->lli & 1;
    EXPECT_EQ(run[k].obs.find(g, gc[5])->lli, t == 60.0 ? 1 : 0);
    // Code unchanged (noise-free), NLOS satellite delayed by 12.5 m on code and phase.
    EXPECT_NEAR(*run[k].obs.value(g, gc[0]), *clean[k].obs.value(g, gc[0]), 2e-3);
    EXPECT_NEAR(*run[k].obs.value(e, ec[0]) - *clean[k].obs.value(e, ec[0]), 12.5, 2e-3);
    const double lam = kSpeedOfLightMps / freq::kGalE1Hz;
    const double dl = (*run[k].obs.value(e, ec[1]) - *clean[k].obs.value(e, ec[1])) * lam;
    EXPECT_NEAR(dl, 12.5, 2e-3);
    EXPECT_LT(*run[k].obs.value(e, ec[3]), *clean[k].obs.value(e, ec[3]) - 5.0);
  }
  EXPECT_EQ(slips, 1);
}

TEST(GnssObsSim, DopplerMatchesPhaseRate) {
  GnssObsSimOptions o = sim_options(20.0);
  o.phase_sigma_m = 0.0;
  o.rx_clock_random_walk_s_sqrt_s = 0.0;
  const auto run = simulate_gnss_obs(constellation(), o, [](const GpsTime&) { return kSite; });
  double worst = 0;
  for (size_t k = 1; k < run.size(); ++k) {
    for (const SatObs& s : run[k].obs.sats) {
      const std::vector<ObsCode> codes = sim_obs_codes(s.sat.system);
      const auto l0 = run[k - 1].obs.value(s.sat, codes[1]), l1 = run[k].obs.value(s.sat, codes[1]);
      const auto d0 = run[k - 1].obs.value(s.sat, codes[2]), d1 = run[k].obs.value(s.sat, codes[2]);
      if (!l0 || !l1 || !d0 || !d1) continue;
      // Phase rate in cycles/s = -Doppler (RINEX sign convention).
      worst = std::max(worst, std::fabs((*l1 - *l0) + 0.5 * (*d0 + *d1)));
    }
  }
  EXPECT_LT(worst, 0.5);  // cycles over 1 s (Doppler noise 0.05 Hz, iono rate ignored)
}

// Base + rover (separate runs over the same constellation): double-differenced phase minus the
// double-differenced true range is an integer number of cycles (clocks cancel; the atmosphere nearly
// does over 2 km), double-differenced code minus range is the noise.
TEST(GnssObsSim, BaseRoverDoubleDifferences) {
  const Geodetic gs = geodetic_from_ecef(kSite);  // 1.5 km east, 1 km north, same height
  const Eigen::Vector3d base = kSite + R_enu_ecef(gs.lat, gs.lon).transpose() * Eigen::Vector3d(1500.0, 1000.0, 0.0);
  GnssObsSimOptions ob = sim_options(60.0);
  ob.seed = 99;
  ob.rx_clock_offset_s = -3e-6;
  const auto rov = simulate_gnss_obs(constellation(), sim_options(60.0), [](const GpsTime&) { return kSite; });
  const auto bas = simulate_gnss_obs(constellation(), ob, [&](const GpsTime&) { return base; });
  ASSERT_EQ(rov.size(), bas.size());
  const std::vector<ObsCode> codes = sim_obs_codes(GnssSystem::GPS);
  const double lambda = kSpeedOfLightMps / freq::kGpsL1Hz;
  double worst_frac = 0, s2 = 0;
  int n = 0;
  for (size_t k = 0; k < rov.size(); ++k) {
    // Single differences rover - base per satellite above 30 deg at the rover.
    std::vector<std::tuple<SatId, double, double, double>> sd;  // sat, phase [cyc], code [m], range [m]
    for (size_t i = 0; i < rov[k].truth.size(); ++i) {
      const SimSatTruth& tr = rov[k].truth[i];
      if (tr.sat.system != GnssSystem::GPS || tr.el_rad < 30.0 * kDegToRad) continue;
      const SatObs* so = bas[k].obs.find(tr.sat);
      if (!so) continue;
      const size_t j = static_cast<size_t>(so - bas[k].obs.sats.data());
      sd.emplace_back(tr.sat, *rov[k].obs.value(tr.sat, codes[1]) - *bas[k].obs.value(tr.sat, codes[1]),
                      *rov[k].obs.value(tr.sat, codes[0]) - *bas[k].obs.value(tr.sat, codes[0]),
                      tr.range_m - bas[k].truth[j].range_m);
    }
    ASSERT_GE(sd.size(), 4u);
    for (size_t i = 1; i < sd.size(); ++i) {
      const double dd_phase = std::get<1>(sd[i]) - std::get<1>(sd[0]);
      const double dd_code = std::get<2>(sd[i]) - std::get<2>(sd[0]);
      const double dd_range = std::get<3>(sd[i]) - std::get<3>(sd[0]);
      const double x = dd_phase - dd_range / lambda;
      worst_frac = std::max(worst_frac, std::fabs(x - std::round(x)));
      s2 += (dd_code - dd_range) * (dd_code - dd_range);
      ++n;
    }
  }
  EXPECT_LT(worst_frac, 0.25);                  // phase noise 4 x (3 mm / sin el)^2 -> < 0.06 cycles 1-sigma
  EXPECT_LT(std::sqrt(s2 / n), 4 * 0.3 / 0.5);  // code: 2 sigma of 0.3 m / sin(el) at el >= 30 deg
  EXPECT_GT(std::sqrt(s2 / n), 0.3);
}

// rnx2rtkp "xyz" solution file: (time of day string, ECEF position).
std::vector<std::pair<std::string, Eigen::Vector3d>> read_xyz_pos(const std::string& path) {
  std::vector<std::pair<std::string, Eigen::Vector3d>> v;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream is(line);
    std::string date, time;
    Eigen::Vector3d p;
    is >> date >> time >> p.x() >> p.y() >> p.z();
    if (is) v.emplace_back(time, p);
  }
  return v;
}

// RTKLIB rnx2rtkp SPP (broadcast Klobuchar, Saastamoinen) on the written files.
TEST(GnssObsSim, RtklibSppOnWrittenFiles) {
  namespace fs = std::filesystem;
  if (test::run("command -v rnx2rtkp").status != 0) GTEST_SKIP() << "rnx2rtkp not installed";
  const auto& run = static_run();
  const fs::path dir = test::temp_dir("gnss_obs_sim_rtklib");
  const std::string obs = (dir / "sim.obs").string(), nav = (dir / "sim.nav").string();
  const std::string out = (dir / "sim.pos").string();
  write_rinex_obs(obs, sim_rinex_obs_header(sim_options(), kSite), observation_epochs(run));
  write_rinex_nav(nav, constellation().nav_data());
  const std::string conf = test::write_file(dir / "spp.conf",
                                            "pos1-posmode       =single\n"
                                            "pos1-navsys        =41\n"
                                            "pos1-elmask        =10\n"
                                            "pos1-ionoopt       =brdc\n"
                                            "pos1-tropopt       =saas\n"
                                            "out-solformat      =xyz\n");
  const auto res = test::run("rnx2rtkp -k '" + conf + "' -o '" + out + "' '" + obs + "' '" + nav + "' 2>/dev/null");
  ASSERT_EQ(res.status, 0) << res.out;
  int n = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double worst = 0;
  for (const auto& [time, p] : read_xyz_pos(out)) {
    mean += p;
    worst = std::max(worst, (p - kSite).norm());
    ++n;
  }
  ASSERT_GT(n, 500);
  mean /= n;
  std::printf("RTKLIB SPP on simulated files: %d epochs, mean error %.3f m, worst %.3f m\n", n,
              (mean - kSite).norm(), worst);
  EXPECT_LT((mean - kSite).norm(), 3.0);
  EXPECT_LT(worst, 10.0);
  fs::remove_all(dir);
}

// RTKLIB static PPP (GPS L1/L2 iono-free, estimated ZTD) with the simulated SP3 + CLK converges.
TEST(GnssObsSim, RtklibPppWithSimulatedProducts) {
  namespace fs = std::filesystem;
  if (test::run("command -v rnx2rtkp").status != 0) GTEST_SKIP() << "rnx2rtkp not installed";
  GnssObsSimOptions o = sim_options(2 * 3600.0);
  o.interval_s = 30.0;
  o.systems = {GnssSystem::GPS};
  const SimConstellation& c = constellation();
  const auto run = simulate_gnss_obs(c, o, [](const GpsTime&) { return kSite; });
  const fs::path dir = test::temp_dir("gnss_obs_sim_ppp");
  const std::string obs = (dir / "sim.obs").string(), nav = (dir / "sim.nav").string();
  const std::string sp3 = (dir / "sim.sp3").string(), clk = (dir / "sim.clk").string();
  const std::string out = (dir / "ppp.pos").string();
  write_rinex_obs(obs, sim_rinex_obs_header(o, kSite), observation_epochs(run));
  write_rinex_nav(nav, c.nav_data());
  write_sp3(sp3, c.sp3());
  write_rinex_clock(clk, c.clock_data());
  const std::string conf = test::write_file(dir / "ppp.conf",
                                            "pos1-posmode       =ppp-static\n"
                                            "pos1-frequency     =l1+l2\n"
                                            "pos1-navsys        =1\n"
                                            "pos1-elmask        =10\n"
                                            "pos1-ionoopt       =dual-freq\n"
                                            "pos1-tropopt       =est-ztd\n"
                                            "pos1-sateph        =precise\n"
                                            "pos2-armode        =off\n"
                                            "out-solformat      =xyz\n");
  const auto res = test::run("rnx2rtkp -k '" + conf + "' -o '" + out + "' '" + obs + "' '" + nav + "' '" + sp3 +
                             "' '" + clk + "' 2>/dev/null");
  ASSERT_EQ(res.status, 0) << res.out;
  const auto sol = read_xyz_pos(out);
  ASSERT_GT(sol.size(), 200u);
  const double e30 = (sol[60].second - kSite).norm(), e_end = (sol.back().second - kSite).norm();
  std::printf("RTKLIB PPP (GPS, simulated SP3/CLK): error %.3f m at 30 min, %.3f m at %s\n", e30, e_end,
              sol.back().first.c_str());
  EXPECT_LT(e30, 0.3);
  EXPECT_LT(e_end, 0.1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gilnav
