// Simulated GNSS observations (sim/gnss_obs_sim): consistency with the project's own models, SPP,
// RINEX round trip, cycle slips, NLOS, and RTKLIB SPP on the written files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "gilnav/core/error.hpp"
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
#include "gilnav/sim/gnss_visibility.hpp"
#include "gilnav/sim/scene.hpp"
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
  // 0.02-0.12 m over seeds 1-7 with the counter-based noise (0.12 m for seed 5).
  EXPECT_LT(e_end, 0.15);
  fs::remove_all(dir);
}


// ---- urban realism: scene-driven visibility and receiver tracking ----

// The street canyon of gnss_visibility_test (block east x 10..30 m, 30 m high; tower west x -30..-10,
// 60 m high; y -100..100) around the static site, antenna at enu0 (0, 0, 2).
struct Canyon {
  Scene scene{0.0, 10.0};
  Eigen::Matrix3d R_ecef_enu0;
  Eigen::Vector3d antenna_ecef;
  Canyon() {
    scene.add_box(SceneBox{Eigen::Vector3d(10, -100, 0), Eigen::Vector3d(30, 100, 30), SurfaceKind::Building});
    scene.add_box(SceneBox{Eigen::Vector3d(-30, -100, 0), Eigen::Vector3d(-10, 100, 60), SurfaceKind::Building});
    scene.build_index();
    const Geodetic g = geodetic_from_ecef(kSite);
    R_ecef_enu0 = R_enu_ecef(g.lat, g.lon).transpose();
    antenna_ecef = kSite + R_ecef_enu0 * Eigen::Vector3d(0, 0, 2);
  }
};

// Code minus the open-sky run (same seed: the counter-based noise is identical) is the reflection's
// extra path by hand for NLOS satellites (image of the antenna in the facade plane x = -10 or x = +10:
// extra = 20 |s_x|), zero for LOS satellites without a reflection, the two-ray error otherwise.
TEST(GnssObsSim, SceneNlosCodeMinusLosModelIsTheReflectionExtraPath) {
  const Canyon cy;
  const SceneGnssVisibility vis(cy.scene, kSite, cy.R_ecef_enu0);
  const GnssObsSimOptions o = sim_options(300.0);
  const TrajectoryFn traj = [&](const GpsTime&) { return cy.antenna_ecef; };
  const auto open = simulate_gnss_obs(constellation(), o, traj);
  const auto urban = simulate_gnss_obs(constellation(), o, traj, vis.fn());
  ASSERT_EQ(open.size(), urban.size());
  int n_nlos = 0, n_los_clean = 0, n_los_mp = 0, n_blocked = 0;
  for (size_t k = 0; k < urban.size(); ++k) {
    EXPECT_EQ(urban[k].blocked.size() + urban[k].obs.sats.size(), open[k].obs.sats.size());
    n_blocked += static_cast<int>(urban[k].blocked.size());
    for (const SatId& b : urban[k].blocked) EXPECT_EQ(urban[k].obs.find(b), nullptr);
    for (const SimSatTruth& tr : urban[k].truth) {
      const std::vector<ObsCode> codes = sim_obs_codes(tr.sat.system);
      const double d1 = *urban[k].obs.value(tr.sat, codes[0]) - *open[k].obs.value(tr.sat, codes[0]);
      const double d2 = *urban[k].obs.value(tr.sat, codes[4]) - *open[k].obs.value(tr.sat, codes[4]);
      const double s_x = std::cos(tr.el_rad) * std::sin(tr.az_rad);
      if (tr.path == SignalPath::Nlos) {
        const double extra = 20.0 * std::fabs(s_x);  // (R - I) . s with I the image of R
        EXPECT_NEAR(d1, extra, 3e-3) << tr.sat.str();
        EXPECT_NEAR(d2, extra, 3e-3) << tr.sat.str();
        EXPECT_NEAR(tr.nlos_delay_m, extra, 1e-5);
        EXPECT_NEAR(*urban[k].obs.value(tr.sat, codes[3]), *open[k].obs.value(tr.sat, codes[3]) - 8.0, 2e-3);
        ++n_nlos;
      } else if (tr.multipath_code_m[0] == 0.0) {
        EXPECT_NEAR(d1, 0.0, 1e-9);
        EXPECT_NEAR(d2, 0.0, 1e-9);
        ++n_los_clean;
      } else {
        EXPECT_NEAR(d1, tr.multipath_code_m[0], 2e-3);
        EXPECT_NEAR(d2, tr.multipath_code_m[1], 2e-3);
        EXPECT_LT(std::fabs(tr.multipath_code_m[0]), 0.3 * 0.05 * 293.1 + 1e-9);  // |alpha| s
        ++n_los_mp;
      }
    }
  }
  std::printf("canyon: %d NLOS, %d LOS clean, %d LOS with two-ray multipath, %d blocked (sat-epochs)\n", n_nlos,
              n_los_clean, n_los_mp, n_blocked);
  EXPECT_GT(n_nlos, 100);
  EXPECT_GT(n_los_clean, 100);
  EXPECT_GT(n_los_mp, 10);
  EXPECT_GT(n_blocked, 100);
}

GnssObsSimOptions tracking_options(double duration_s) {
  GnssObsSimOptions o = sim_options(duration_s);
  o.cn0_fading_sigma_db = 4.0;
  o.cn0_fading_tau_s = 3.0;
  o.noise_from_cn0 = true;
  o.code_track_min_cn0_dbhz = 27.0;
  o.phase_track_min_cn0_dbhz = 32.0;
  o.phase_lock_time_s = 3.0;
  o.slip_probability_ref = 0.002;  // at 40 dB-Hz, x10 per 10 dB lower
  o.cn0_band2_offset_db = -3.0;
  return o;
}

// With fading and thresholds, the share of code-only observations and of LLI rises as C/N0 drops; no
// observation below the code threshold, no phase below the phase threshold or before 3 s of lock; LLI
// exactly when the ambiguity changed since the last phase written.
TEST(GnssObsSim, TrackingThresholdsCodeOnlyAndLliRiseAsCn0Drops) {
  const GnssObsSimOptions o = tracking_options(1800.0);
  const auto run = simulate_gnss_obs(constellation(), o, [](const GpsTime&) { return kSite; });
  const double edges[] = {27.0, 32.0, 36.0, 40.0, 44.0, 60.0};
  int n[5] = {0}, code_only[5] = {0}, lli[5] = {0};
  std::map<std::pair<SatId, int>, double> last_amb;  // ambiguity of the last phase written
  std::map<std::pair<SatId, int>, int> locked_since;  // first epoch of the current run above phase_min
  int n_untracked = 0, n_band1_only = 0;
  for (size_t k = 0; k < run.size(); ++k) {
    n_untracked += static_cast<int>(run[k].untracked.size());
    std::map<std::pair<SatId, int>, int> still;
    for (const SimSatTruth& tr : run[k].truth) {
      const std::vector<ObsCode> codes = sim_obs_codes(tr.sat.system);
      n_band1_only += tr.band2 ? 0 : 1;
      for (int b = 0; b < (tr.band2 ? 2 : 1); ++b) {
        const double cn0 = tr.cn0_dbhz[b];
        ASSERT_GE(cn0, o.code_track_min_cn0_dbhz);
        const ObsSignal* l = run[k].obs.find(tr.sat, codes[static_cast<size_t>(4 * b + 1)]);
        ASSERT_NE(run[k].obs.find(tr.sat, codes[static_cast<size_t>(4 * b)]), nullptr);
        EXPECT_EQ(l != nullptr, tr.phase[b]);
        const auto key = std::make_pair(tr.sat, b);
        if (cn0 >= o.phase_track_min_cn0_dbhz) {
          auto it = locked_since.find(key);
          still[key] = it != locked_since.end() ? it->second : static_cast<int>(k);
        }
        if (l) {
          EXPECT_GE(cn0, o.phase_track_min_cn0_dbhz);
          ASSERT_TRUE(still.count(key));
          EXPECT_GE(static_cast<int>(k) - still[key], 3) << tr.sat.str() << " " << k;
          const auto prev = last_amb.find(key);
          if (prev != last_amb.end()) {
            EXPECT_EQ(l->lli == 1, prev->second != tr.ambiguity_cycles[b]) << k;
          }
          last_amb[key] = tr.ambiguity_cycles[b];
        }
        if (b != 0) continue;
        for (int i = 0; i < 5; ++i) {
          if (cn0 >= edges[i] && cn0 < edges[i + 1]) {
            ++n[i];
            code_only[i] += l ? 0 : 1;
            lli[i] += (l && l->lli) ? 1 : 0;
          }
        }
      }
    }
    locked_since = still;
  }
  for (int i = 0; i < 5; ++i)
    std::printf("C/N0 %2.0f-%2.0f dB-Hz: %6d obs, code only %.4f, LLI %.4f\n", edges[i], edges[i + 1], n[i],
                static_cast<double>(code_only[i]) / n[i], static_cast<double>(lli[i]) / n[i]);
  std::printf("untracked sat-epochs %d, band 1 only %d\n", n_untracked, n_band1_only);
  for (int i = 0; i < 5; ++i) ASSERT_GT(n[i], 200) << i;
  auto frac = [&](const int* x, int i) { return static_cast<double>(x[i]) / n[i]; };
  EXPECT_EQ(code_only[0], n[0]);  // below the phase threshold: never a phase
  for (int i = 1; i < 4; ++i) {
    EXPECT_GT(frac(code_only, i), frac(code_only, i + 1)) << i;
    EXPECT_GT(frac(lli, i), frac(lli, i + 1)) << i;
  }
  EXPECT_LT(frac(code_only, 4), 0.01);
  EXPECT_GT(frac(code_only, 1), 0.05);
  EXPECT_GT(n_untracked, 0);
  EXPECT_GT(n_band1_only, 0);
}

// slip_on_path_switch: LLI on both bands at every LOS <-> NLOS switch, nowhere else.
TEST(GnssObsSim, SlipOnPathSwitch) {
  GnssObsSimOptions o = sim_options(60.0);
  o.slip_on_path_switch = true;
  GpsTime current;
  const TrajectoryFn traj = [&](const GpsTime& t) {
    current = t;
    return kSite;
  };
  const auto first = simulate_gnss_obs(constellation(), sim_options(1.0), traj);
  const SatId e = first[0].obs.sats.front().sat;
  const VisibilityFn fn = [&](const SatId& sat, const Eigen::Vector3d&, const Eigen::Vector3d&) {
    Visibility v;
    const int decade = static_cast<int>(std::floor((current - kStart + 0.5) / 10.0));
    if (sat == e && decade % 2 == 1) {
      v.path = SignalPath::Nlos;
      v.extra_delay_m = 7.0;
    }
    return v;
  };
  const auto run = simulate_gnss_obs(constellation(), o, traj, fn);
  const std::vector<ObsCode> codes = sim_obs_codes(e.system);
  for (const SimEpoch& ep : run) {
    const int t = static_cast<int>(std::lround(ep.obs.time - kStart));
    const bool sw = t > 0 && t % 10 == 0;
    EXPECT_EQ(ep.obs.find(e, codes[1])->lli, sw ? 1 : 0) << t;
    EXPECT_EQ(ep.obs.find(e, codes[5])->lli, sw ? 1 : 0) << t;
    for (const SatObs& so : ep.obs.sats)
      if (so.sat != e) {
        EXPECT_EQ(ep.obs.find(so.sat, sim_obs_codes(so.sat.system)[1])->lli, 0);
      }
  }
}

bool same_epochs(const std::vector<SimEpoch>& a, const std::vector<SimEpoch>& b) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k) {
    const ObsEpoch &x = a[k].obs, &y = b[k].obs;
    if (x.sats.size() != y.sats.size() || x.signals.size() != y.signals.size()) return false;
    for (size_t i = 0; i < x.sats.size(); ++i)
      if (x.sats[i].sat != y.sats[i].sat || x.sats[i].count != y.sats[i].count) return false;
    for (size_t i = 0; i < x.signals.size(); ++i) {
      const ObsSignal &s = x.signals[i], &t = y.signals[i];
      if (!(s.code == t.code) || s.value != t.value || s.lli != t.lli || s.ssi != t.ssi) return false;
    }
  }
  return true;
}

// Same seed: identical; another seed: different; blocking one satellite changes no other satellite.
TEST(GnssObsSim, DeterministicPerSatellite) {
  const Canyon cy;
  GnssVisibilityOptions vo;
  vo.diffuse_code_sigma_m = 0.3;
  vo.diffuse_phase_sigma_m = 0.003;
  const SceneGnssVisibility vis(cy.scene, kSite, cy.R_ecef_enu0, vo);
  const TrajectoryFn traj = [&](const GpsTime&) { return cy.antenna_ecef; };
  GnssObsSimOptions o = tracking_options(300.0);
  const auto a = simulate_gnss_obs(constellation(), o, traj, vis.fn());
  const auto b = simulate_gnss_obs(constellation(), o, traj, vis.fn());
  EXPECT_TRUE(same_epochs(a, b));
  o.seed = 6;
  EXPECT_FALSE(same_epochs(a, simulate_gnss_obs(constellation(), o, traj, vis.fn())));
  o.seed = 5;
  // Block one more satellite: all the others are unchanged, signal by signal.
  const SatId victim = a[0].obs.sats[a[0].obs.sats.size() / 2].sat;
  const VisibilityFn fewer = [&](const SatId& sat, const Eigen::Vector3d& pr, const Eigen::Vector3d& ps) {
    Visibility v = vis(sat, pr, ps);
    if (sat == victim) v.path = SignalPath::Blocked;
    return v;
  };
  const auto c = simulate_gnss_obs(constellation(), o, traj, fewer);
  ASSERT_EQ(c.size(), a.size());
  int compared = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(c[k].obs.find(victim), nullptr);
    for (const SatObs& so : a[k].obs.sats) {
      if (so.sat == victim) continue;
      const SatObs* t = c[k].obs.find(so.sat);
      ASSERT_NE(t, nullptr);
      ASSERT_EQ(t->count, so.count);
      for (uint16_t i = 0; i < so.count; ++i) {
        const ObsSignal &x = a[k].obs.signals[so.first + i], &y = c[k].obs.signals[t->first + i];
        ASSERT_EQ(x.value, y.value);
        ASSERT_EQ(x.lli, y.lli);
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 10000);
}

// Code-only observations (blank L fields) survive the RINEX round trip and RTKLIB reads the file.
TEST(GnssObsSim, CodeOnlyObservationsRoundTripAndRtklib) {
  namespace fs = std::filesystem;
  const GnssObsSimOptions o = tracking_options(600.0);
  const auto run = simulate_gnss_obs(constellation(), o, [](const GpsTime&) { return kSite; });
  const fs::path dir = test::temp_dir("gnss_obs_sim_track");
  const std::string obs = (dir / "sim.obs").string(), nav = (dir / "sim.nav").string();
  const std::vector<ObsEpoch> epochs = observation_epochs(run);
  write_rinex_obs(obs, sim_rinex_obs_header(o, kSite), epochs);
  const RinexObsData back = read_rinex_obs(obs);
  EXPECT_TRUE(back.warnings.empty());
  ASSERT_EQ(back.epochs.size(), epochs.size());
  int code_only = 0;
  for (size_t k = 0; k < epochs.size(); ++k) {
    ASSERT_EQ(back.epochs[k].signals.size(), epochs[k].signals.size()) << k;
    for (const SatObs& so : epochs[k].sats) {
      for (const ObsSignal* s = epochs[k].begin(so); s != epochs[k].end(so); ++s) {
        const ObsSignal* t = back.epochs[k].find(so.sat, s->code);
        ASSERT_NE(t, nullptr);
        EXPECT_NEAR(s->value, t->value, 1e-6);
        EXPECT_EQ(s->lli, t->lli);
        EXPECT_EQ(s->ssi, t->ssi);
      }
      code_only += epochs[k].find(so.sat, sim_obs_codes(so.sat.system)[1]) ? 0 : 1;
    }
  }
  EXPECT_GT(code_only, 50);
  if (test::run("command -v rnx2rtkp").status != 0) GTEST_SKIP() << "rnx2rtkp not installed";
  write_rinex_nav(nav, constellation().nav_data());
  const std::string out = (dir / "sim.pos").string();
  const std::string conf = test::write_file(dir / "spp.conf",
                                            "pos1-posmode       =single\n"
                                            "pos1-navsys        =41\n"
                                            "pos1-elmask        =10\n"
                                            "pos1-ionoopt       =brdc\n"
                                            "pos1-tropopt       =saas\n"
                                            "out-solformat      =xyz\n");
  const auto res = test::run("rnx2rtkp -k '" + conf + "' -o '" + out + "' '" + obs + "' '" + nav + "' 2>/dev/null");
  ASSERT_EQ(res.status, 0) << res.out;
  const auto sol = read_xyz_pos(out);
  ASSERT_GT(sol.size(), 500u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& [time, p] : sol) mean += p;
  mean /= static_cast<double>(sol.size());
  EXPECT_LT((mean - kSite).norm(), 3.0);
  fs::remove_all(dir);
}

std::string sim_error_of(const GnssObsSimOptions& o) {
  try {
    validate(o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(GnssObsSim, BadOptionsNamed) {
  EXPECT_EQ(sim_error_of(sim_options()), "");
  GnssObsSimOptions o = sim_options();
  o.cn0_fading_sigma_db = -1;
  EXPECT_EQ(sim_error_of(o), "gnss_obs_sim.cn0_fading_sigma_db must be >= 0");
  o = sim_options();
  o.phase_lock_time_s = -1;
  EXPECT_NE(sim_error_of(o).find("gnss_obs_sim.phase_lock_time_s"), std::string::npos);
  o = sim_options();
  o.slip_probability_ref = 1.5;
  EXPECT_NE(sim_error_of(o).find("gnss_obs_sim.slip_probability_ref"), std::string::npos);
  o = sim_options();
  o.cn0_fading_tau_s = 0;
  EXPECT_NE(sim_error_of(o).find("gnss_obs_sim.cn0_fading_tau_s"), std::string::npos);
  o = sim_options();
  o.interval_s = 0;
  EXPECT_THROW(simulate_gnss_obs(constellation(), o, [](const GpsTime&) { return kSite; }), Error);
}

}  // namespace
}  // namespace gilnav
