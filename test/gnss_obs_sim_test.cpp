// Simulated GNSS observations (sim/gnss_obs_sim): consistency with the project's own models, SPP,
// RINEX round trip, cycle slips, NLOS, and RTKLIB SPP on the written files.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <tuple>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/strings.hpp"
#include "gilnav/filter/spp.hpp"
#include "gilnav/gnss/ephemeris.hpp"
#include "gilnav/gnss/geometry.hpp"
#include "gilnav/gnss/klobuchar.hpp"
#include "gilnav/gnss/ppp_model.hpp"
#include "gilnav/gnss/relativity.hpp"
#include "gilnav/gnss/satellite_attitude.hpp"
#include "gilnav/gnss/solid_tide.hpp"
#include "gilnav/gnss/sun_moon.hpp"
#include "gilnav/gnss/wind_up.hpp"
#include "gilnav/io/antex.hpp"
#include "gilnav/io/antex_writer.hpp"
#include "gilnav/gnss/satellite_source.hpp"
#include "gilnav/gnss/signal_selection.hpp"
#include "gilnav/gnss/signals.hpp"
#include "gilnav/gnss/troposphere.hpp"
#include "gilnav/io/product_writers.hpp"
#include "gilnav/io/rinex_nav_writer.hpp"
#include "gilnav/io/rinex_obs.hpp"
#include "gilnav/io/rinex_obs_writer.hpp"
#include "gilnav/pipeline/dataset_input.hpp"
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

// A static site whose trajectory calls record the epoch being simulated (the visibility hook has no
// time), and the satellites of its first epoch.
struct ClockedSite {
  GpsTime current;
  TrajectoryFn traj = [this](const GpsTime& t) {
    current = t;
    return kSite;
  };
  // Whole seconds since kStart of the epoch being simulated.
  int second() const { return static_cast<int>(std::lround(current - kStart + 1e-3)); }
  std::vector<SatId> first_sats() {
    const std::vector<SimEpoch> run = simulate_gnss_obs(constellation(), sim_options(1.0), traj);
    std::vector<SatId> v;
    for (const SatObs& so : run[0].obs.sats) v.push_back(so.sat);
    return v;
  }
};

// slip_on_path_switch: LLI on both bands at every LOS <-> NLOS switch, nowhere else.
TEST(GnssObsSim, SlipOnPathSwitch) {
  GnssObsSimOptions o = sim_options(60.0);
  o.slip_on_path_switch = true;
  ClockedSite site;
  const SatId e = site.first_sats().front();
  const TrajectoryFn& traj = site.traj;
  const VisibilityFn fn = [&](const SatId& sat, const Eigen::Vector3d&, const Eigen::Vector3d&) {
    Visibility v;
    const int decade = site.second() / 10;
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

// A ray diffracted at an edge continues the direct one (no slip LOS <-> diffracted); switching between
// either and a reflection slips.
TEST(GnssObsSim, NoSlipIntoTheDiffractedShadowSlipOntoAReflection) {
  GnssObsSimOptions o = sim_options(60.0);
  o.slip_on_path_switch = true;
  ClockedSite site;
  const SatId e = site.first_sats().front();
  const TrajectoryFn& traj = site.traj;
  // 0-19 s LOS, 20-39 s diffracted, 40-59 s reflected, 60 s LOS again
  const VisibilityFn fn = [&](const SatId& sat, const Eigen::Vector3d&, const Eigen::Vector3d&) {
    Visibility v;
    const int t = site.second();
    if (sat == e && t >= 20 && t < 60) {
      v.path = SignalPath::Nlos;
      v.diffracted = t < 40;
      v.extra_delay_m = t < 40 ? 0.05 : 9.0;
    }
    return v;
  };
  const auto run = simulate_gnss_obs(constellation(), o, traj, fn);
  const std::vector<ObsCode> codes = sim_obs_codes(e.system);
  int n_diffracted = 0;
  for (const SimEpoch& ep : run) {
    const int t = static_cast<int>(std::lround(ep.obs.time - kStart));
    const bool sw = t == 40 || t == 60;
    EXPECT_EQ(ep.obs.find(e, codes[1])->lli, sw ? 1 : 0) << t;
    for (const SimSatTruth& tr : ep.truth)
      if (tr.sat == e && tr.diffracted) ++n_diffracted;
  }
  EXPECT_EQ(n_diffracted, 20);
}

// Acquisition hysteresis: a signal that weakens below the acquisition threshold (but above the tracking
// one) stays tracked; once lost, or when it first appears that weak, it is not picked up until it is
// back above the acquisition threshold.
TEST(GnssObsSim, AcquisitionNeedsMoreCn0ThanTracking) {
  GnssObsSimOptions o = sim_options(80.0);
  o.cn0_zenith_dbhz = 45.0;
  o.cn0_horizon_dbhz = 45.0;  // every satellite at 45 dB-Hz before the visibility's loss
  o.code_track_min_cn0_dbhz = 20.0;
  o.code_acquire_min_cn0_dbhz = 30.0;
  ClockedSite site;
  const std::vector<SatId> first = site.first_sats();
  ASSERT_GE(first.size(), 2u);
  const SatId a = first[0], w = first[1];
  const TrajectoryFn& traj = site.traj;
  // a: 0-19 s 45 dB-Hz, 20-39 s 25 (tracked on), 40-44 s blocked, 45-59 s 25 (not reacquired),
  //    60-80 s 35 (reacquired). w: 25 dB-Hz from the start (never acquired).
  const VisibilityFn fn = [&](const SatId& sat, const Eigen::Vector3d&, const Eigen::Vector3d&) {
    Visibility v;
    const int t = site.second();
    if (sat == w) {
      v.path = SignalPath::Nlos;
      v.cn0_loss_db = 20.0;
    }
    if (sat == a && t >= 20) {
      v.path = t >= 40 && t < 45 ? SignalPath::Blocked : SignalPath::Nlos;
      v.cn0_loss_db = t >= 60 ? 10.0 : 20.0;
    }
    return v;
  };
  const auto run = simulate_gnss_obs(constellation(), o, traj, fn);
  const std::vector<ObsCode> ca = sim_obs_codes(a.system), cw = sim_obs_codes(w.system);
  for (const SimEpoch& ep : run) {
    const int t = static_cast<int>(std::lround(ep.obs.time - kStart));
    const bool a_tracked = t < 40 || t >= 60;
    EXPECT_EQ(ep.obs.find(a, ca[0]) != nullptr, a_tracked) << t;
    EXPECT_EQ(ep.obs.find(w, cw[0]), nullptr) << t;
    const bool a_untracked = std::find(ep.untracked.begin(), ep.untracked.end(), a) != ep.untracked.end();
    EXPECT_EQ(a_untracked, t >= 45 && t < 60) << t;
  }
  // Without hysteresis both are tracked at 25 dB-Hz.
  o.code_acquire_min_cn0_dbhz = 0.0;
  const auto plain = simulate_gnss_obs(constellation(), o, traj, fn);
  EXPECT_NE(plain[50].obs.find(a, ca[0]), nullptr);
  EXPECT_NE(plain[50].obs.find(w, cw[0]), nullptr);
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


// ---- physical effects a PPP corrects for: solid tide, Shapiro, wind-up, satellite antenna ----

GnssObsSimOptions noiseless(double duration_s, double interval_s) {
  GnssObsSimOptions o = sim_options(duration_s);
  o.interval_s = interval_s;
  o.code_sigma_m = o.phase_sigma_m = o.doppler_sigma_hz = 0.0;
  return o;
}

// Pairs (satellite index in a, in b) of the same satellite at an epoch.
std::vector<std::pair<size_t, size_t>> common_sats(const SimEpoch& a, const SimEpoch& b) {
  std::vector<std::pair<size_t, size_t>> v;
  for (size_t i = 0; i < a.truth.size(); ++i)
    for (size_t j = 0; j < b.truth.size(); ++j)
      if (a.truth[i].sat == b.truth[j].sat) v.emplace_back(i, j);
  return v;
}

double lambda_of(const SatId& sat, int b) {
  const auto bands = sim_bands(sat.system);
  return kSpeedOfLightMps / carrier_frequency_hz_or_throw(sat.system, b == 0 ? bands.first : bands.second);
}

// Code and phase difference (on - off) of band b [m] of a satellite at an epoch.
struct ObsDiff {
  double code_m = 0.0, phase_m = 0.0;
};
ObsDiff obs_diff(const SimEpoch& on, size_t i, const SimEpoch& off, size_t j, int b) {
  const SatId sat = on.truth[i].sat;
  const std::vector<ObsCode> codes = sim_obs_codes(sat.system);
  const double lam = lambda_of(sat, b);
  ObsDiff d;
  d.code_m = *on.obs.value(sat, codes[static_cast<size_t>(4 * b)]) - *off.obs.value(sat, codes[static_cast<size_t>(4 * b)]);
  const double l_on = *on.obs.value(sat, codes[static_cast<size_t>(4 * b + 1)]) - on.truth[i].ambiguity_cycles[b];
  const double l_off = *off.obs.value(sat, codes[static_cast<size_t>(4 * b + 1)]) - off.truth[j].ambiguity_cycles[b];
  d.phase_m = (l_on - l_off) * lam;
  return d;
}

// Observations are written to 1 mm (and 1e-3 cycle): a difference of two holds up to ~1 mm.
constexpr double kQuant = 1.2e-3;

TEST(GnssObsSim, EffectsDefaultOff) {
  const GnssObsSimOptions o;
  EXPECT_FALSE(o.solid_tide || o.shapiro || o.phase_wind_up || o.satellite_antenna_offsets);
  for (const SimSatTruth& t : static_run()[10].truth) {
    EXPECT_EQ(t.shapiro_m, 0.0);
    EXPECT_EQ(t.wind_up_cycles, 0.0);
    EXPECT_EQ(t.sat_antenna_m[0], 0.0);
  }
  EXPECT_EQ(static_run()[10].tide_ecef_m.norm(), 0.0);
}

// Shapiro: the truth is IERS 2010 eq. 11.17 by hand at the true geometry, 1.2-2.5 cm, and on code and
// phase alike.
TEST(GnssObsSim, ShapiroDelayOnCodeAndPhase) {
  const GnssObsSimOptions off = noiseless(1800.0, 300.0);
  GnssObsSimOptions on = off;
  on.shapiro = true;
  const auto a = simulate_gnss_obs(constellation(), on, [](const GpsTime&) { return kSite; });
  const auto b = simulate_gnss_obs(constellation(), off, [](const GpsTime&) { return kSite; });
  ASSERT_EQ(a.size(), b.size());
  int n = 0;
  for (size_t k = 0; k < a.size(); ++k)
    for (const auto& [i, j] : common_sats(a[k], b[k])) {
      const SimSatTruth& t = a[k].truth[i];
      const double tau = t.range_m / kSpeedOfLightMps;
      const Eigen::Vector3d ps = rotate_to_reception_frame(t.p_sat_ecef, tau);
      const double rs = ps.norm(), rr = kSite.norm(), rho = (ps - kSite).norm();
      const double hand = 2.0 * 3.986004418e14 / (kSpeedOfLightMps * kSpeedOfLightMps) * std::log((rs + rr + rho) / (rs + rr - rho));
      EXPECT_NEAR(t.shapiro_m, hand, 1e-5) << t.sat.str();
      EXPECT_GT(t.shapiro_m, 0.012);  // 1.3 cm (GPS at the zenith) .. 2.3 cm (IGSO at the horizon)
      EXPECT_LT(t.shapiro_m, 0.025);
      for (int band = 0; band < 2; ++band) {
        const ObsDiff d = obs_diff(a[k], i, b[k], j, band);
        EXPECT_NEAR(d.code_m, t.shapiro_m, kQuant);
        EXPECT_NEAR(d.phase_m, t.shapiro_m, kQuant);
      }
      ++n;
    }
  EXPECT_GT(n, 100);
}

// Solid tide: the displacement is solid_earth_tide_ecef at the conventional position (decimetre level),
// and code and phase see the displaced antenna: the change is -los . dr (by hand) on both (plus the
// troposphere's change with the height).
TEST(GnssObsSim, SolidTideDisplacesTheAntenna) {
  const GnssObsSimOptions off = noiseless(6 * 3600.0, 900.0);
  GnssObsSimOptions on = off;
  on.solid_tide = true;
  ConstellationOptions co = constellation().options();
  co.duration_s = 6 * 3600.0;
  const SimConstellation c(co);
  const auto a = simulate_gnss_obs(c, on, [](const GpsTime&) { return kSite; });
  const auto b = simulate_gnss_obs(c, off, [](const GpsTime&) { return kSite; });
  double up_min = 1e9, up_max = -1e9;
  const Geodetic g = geodetic_from_ecef(kSite);
  const Eigen::Vector3d up = R_enu_ecef(g.lat, g.lon).row(2).transpose();
  int n = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    const SunMoonEcef sm = sun_moon_ecef(a[k].t_rx);
    const Eigen::Vector3d dr = solid_earth_tide_ecef(kSite, sm.p_sun_ecef, sm.p_moon_ecef, a[k].t_rx);
    EXPECT_LT((a[k].tide_ecef_m - dr).norm(), 1e-9);
    EXPECT_EQ(a[k].p_rcv_ecef, kSite);  // the conventional position stays the trajectory's
    EXPECT_LT(dr.norm(), 0.45);
    up_min = std::min(up_min, dr.dot(up));
    up_max = std::max(up_max, dr.dot(up));
    for (const auto& [i, j] : common_sats(a[k], b[k])) {
      const SimSatTruth& t = a[k].truth[i];
      const Eigen::Vector3d los = (rotate_to_reception_frame(t.p_sat_ecef, t.range_m / kSpeedOfLightMps) - kSite).normalized();
      const double hand = -los.dot(dr);
      EXPECT_NEAR(t.range_m - b[k].truth[j].range_m, hand, 1e-5);
      // (the troposphere follows the antenna height: < 1 mm)
      const double dtropo = t.tropo_m - b[k].truth[j].tropo_m;
      EXPECT_LT(std::fabs(dtropo), 1e-3);
      for (int band = 0; band < 2; ++band) {
        const ObsDiff d = obs_diff(a[k], i, b[k], j, band);
        EXPECT_NEAR(d.code_m, hand + dtropo, kQuant);
        EXPECT_NEAR(d.phase_m, hand + dtropo, kQuant);
      }
      ++n;
    }
  }
  std::printf("solid tide up component over 6 h: %.3f .. %.3f m\n", up_min, up_max);
  EXPECT_GT(up_max - up_min, 0.05);  // semi-diurnal: decimetres
  EXPECT_GT(n, 100);
}

// Wind-up: the truth is the project's model at the true geometry (nominal yaw at t_tx, static antenna
// x north / y west) up to whole cycles, continuous over the arc, on the phase of both bands (in cycles)
// and not on the code; rotating the antenna by +90 deg about up lowers it by 1/4 cycle (wind_up.hpp).
TEST(GnssObsSim, PhaseWindUpOnPhaseOnly) {
  const GnssObsSimOptions off = noiseless(3600.0, 30.0);
  GnssObsSimOptions on = off;
  on.phase_wind_up = true;
  const auto a = simulate_gnss_obs(constellation(), on, [](const GpsTime&) { return kSite; });
  const auto b = simulate_gnss_obs(constellation(), off, [](const GpsTime&) { return kSite; });
  const Geodetic g = geodetic_from_ecef(kSite);
  const AntennaAxes nw = receiver_axes_north_west(g.lat, g.lon);
  // Antenna turned by +90 deg (counter-clockwise from above): x = west, y = south.
  AntennaAxes turned;
  turned.ex = nw.ey;
  turned.ey = -nw.ex;
  const auto c = simulate_gnss_obs(constellation(), on, [](const GpsTime&) { return kSite; }, {},
                                   [&](const GpsTime&) { return turned; });
  std::map<SatId, double> prev;
  double span = 0.0;
  int n = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    const SunMoonEcef sm = sun_moon_ecef(a[k].t_rx);
    for (const auto& [i, j] : common_sats(a[k], b[k])) {
      const SimSatTruth& t = a[k].truth[i];
      const double tau = t.range_m / kSpeedOfLightMps;
      const SatelliteAxes ax = nominal_yaw_attitude(t.p_sat_ecef, t.v_sat_ecef, sm.p_sun_ecef);
      SatelliteAxes rx;  // into the reception frame
      rx.ex = rotate_to_reception_frame(ax.ex, tau);
      rx.ey = rotate_to_reception_frame(ax.ey, tau);
      rx.ez = rotate_to_reception_frame(ax.ez, tau);
      const double frac = wind_up_fraction_cycles(rotate_to_reception_frame(t.p_sat_ecef, tau), kSite, rx, nw);
      const double dn = t.wind_up_cycles - frac;
      EXPECT_NEAR(dn, std::round(dn), 1e-9) << t.sat.str();
      // Without the reception-frame rotation (as the PPP model has it): < 1e-4 cycle apart.
      const double frac_tx = wind_up_fraction_cycles(t.p_sat_ecef, kSite, ax, nw);
      EXPECT_NEAR(frac_tx - frac, std::round(frac_tx - frac), 1e-4);
      const bool nominal = satellite_attitude_status(t.p_sat_ecef, t.v_sat_ecef, sm.p_sun_ecef).attitude_nominal();
      if (prev.count(t.sat) && nominal) {
        EXPECT_LT(std::fabs(t.wind_up_cycles - prev[t.sat]), 0.1) << t.sat.str();
        span = std::max(span, std::fabs(t.wind_up_cycles - prev[t.sat]));
      }
      prev[t.sat] = t.wind_up_cycles;
      for (int band = 0; band < 2; ++band) {
        const ObsDiff d = obs_diff(a[k], i, b[k], j, band);
        EXPECT_NEAR(d.code_m, 0.0, 1e-9);
        EXPECT_NEAR(d.phase_m / lambda_of(t.sat, band), t.wind_up_cycles, 2e-3);
      }
      ASSERT_EQ(c[k].truth[i].sat, t.sat);
      double dt = c[k].truth[i].wind_up_cycles - t.wind_up_cycles;
      dt -= std::round(dt + 0.25);  // whole cycles (arc start) aside
      EXPECT_NEAR(dt, -0.25, 1e-6) << t.sat.str();
      ++n;
    }
  }
  EXPECT_GT(n, 1000);
  EXPECT_GT(span, 0.0);
}

// Satellite antenna: the range change of band f is (by hand) PCO_f(ECEF) . los + PCV_f(nadir), with the
// PCO of satellite_antennas() in the nominal yaw axes; on code and phase alike. The ANTEX written for
// the constellation reads back identically (the dataset's gnss/satellites.atx).
TEST(GnssObsSim, SatelliteAntennaOffsetsAndAntex) {
  namespace fs = std::filesystem;
  const GnssObsSimOptions off = noiseless(1800.0, 300.0);
  GnssObsSimOptions on = off;
  on.satellite_antenna_offsets = true;
  const auto a = simulate_gnss_obs(constellation(), on, [](const GpsTime&) { return kSite; });
  const auto b = simulate_gnss_obs(constellation(), off, [](const GpsTime&) { return kSite; });
  const AntennaSet ants = constellation().satellite_antennas();
  ASSERT_EQ(ants.antennas.size(), constellation().satellites().size());
  int n = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    const SunMoonEcef sm = sun_moon_ecef(a[k].t_rx);
    for (const auto& [i, j] : common_sats(a[k], b[k])) {
      const SimSatTruth& t = a[k].truth[i];
      const AntennaCalibration* cal = ants.find_satellite(t.sat, a[k].t_rx);
      ASSERT_NE(cal, nullptr);
      const SatelliteAxes ax = nominal_yaw_attitude(t.p_sat_ecef, t.v_sat_ecef, sm.p_sun_ecef);
      const auto bands = sim_bands(t.sat.system);
      const Eigen::Vector3d ps = rotate_to_reception_frame(t.p_sat_ecef, t.range_m / kSpeedOfLightMps);
      const Eigen::Vector3d los = (ps - kSite).normalized();
      const double nadir = std::acos((kSite - ps).normalized().dot(-ps.normalized())) * kRadToDeg;
      EXPECT_LT(nadir, 14.5);
      for (int band = 0; band < 2; ++band) {
        const std::string fc = std::string(1, system_letter(t.sat.system)) + "0" +
                               std::to_string(band == 0 ? bands.first : bands.second);
        const AntennaFrequency* f = cal->frequency(fc);
        ASSERT_NE(f, nullptr) << fc;
        const Eigen::Vector3d pco = f->pco_m.x() * ax.ex + f->pco_m.y() * ax.ey + f->pco_m.z() * ax.ez;
        EXPECT_LT((t.sat_pco_ecef_m[band] - pco).norm(), 1e-9);
        // PCV by hand: linear in the 1-degree grid.
        const double x = nadir, fl = std::floor(x);
        const size_t m = static_cast<size_t>(fl);
        const double pcv = f->noazi_m[m] + (x - fl) * (f->noazi_m[m + 1] - f->noazi_m[m]);
        const double hand = pco.dot(los) + pcv;  // |p + pco - p_rcv| = rho + pco . los to 1e-7 m
        EXPECT_NEAR(t.sat_antenna_m[band], hand, 2e-5) << t.sat.str() << " " << fc;
        EXPECT_GT(-t.sat_antenna_m[band], 0.5);  // z toward the Earth: the phase centre is nearer
        const ObsDiff d = obs_diff(a[k], i, b[k], j, band);
        EXPECT_NEAR(d.code_m, t.sat_antenna_m[band], kQuant);
        EXPECT_NEAR(d.phase_m, t.sat_antenna_m[band], kQuant);
      }
      ++n;
    }
  }
  EXPECT_GT(n, 100);
  // ANTEX round trip.
  const fs::path dir = test::temp_dir("gnss_obs_sim_atx");
  const std::string path = (dir / "satellites.atx").string();
  write_antex(path, ants, {"test"});
  const AntennaSet back = read_antex(path);
  EXPECT_TRUE(back.warnings.empty());
  ASSERT_EQ(back.antennas.size(), ants.antennas.size());
  for (size_t k = 0; k < ants.antennas.size(); ++k) {
    const AntennaCalibration& x = ants.antennas[k];
    const AntennaCalibration& y = back.antennas[k];
    ASSERT_TRUE(y.sat.has_value());
    EXPECT_EQ(*y.sat, *x.sat);
    EXPECT_EQ(y.type, x.type);
    EXPECT_EQ(y.svn, x.svn);
    EXPECT_EQ(y.num_zenith(), x.num_zenith());
    ASSERT_TRUE(y.valid_from.has_value());
    EXPECT_EQ(*y.valid_from, *x.valid_from);
    ASSERT_EQ(y.frequencies.size(), x.frequencies.size());
    for (size_t f = 0; f < x.frequencies.size(); ++f) {
      EXPECT_EQ(y.frequencies[f].code, x.frequencies[f].code);
      EXPECT_LT((y.frequencies[f].pco_m - x.frequencies[f].pco_m).norm(), 1e-9);
      ASSERT_EQ(y.frequencies[f].noazi_m.size(), x.frequencies[f].noazi_m.size());
      for (size_t z = 0; z < x.frequencies[f].noazi_m.size(); ++z)
        EXPECT_NEAR(y.frequencies[f].noazi_m[z], x.frequencies[f].noazi_m[z], 1e-9);
    }
  }
  fs::remove_all(dir);
}

// All effects on: the project's PPP model (gnss/ppp_model, all corrections on, the written ANTEX) at
// the conventional position explains the ionosphere-free code minus clocks and troposphere to < 1 mm,
// and the ionosphere-free phase up to its constant (ambiguity) with its wind-up.
TEST(GnssObsSim, AllEffectsMatchTheProjectsPppModel) {
  GnssObsSimOptions o = noiseless(3600.0, 120.0);
  o.solid_tide = o.shapiro = o.phase_wind_up = o.satellite_antenna_offsets = true;
  const auto run = simulate_gnss_obs(constellation(), o, [](const GpsTime&) { return kSite; });
  const AntennaSet ants = constellation().satellite_antennas();
  PppModelOptions mo;  // all on
  const PppModel model(mo, &ants, "", Eigen::Vector3d::Zero());
  std::map<SatId, double> prev_wu;
  std::map<SatId, std::vector<double>> phase_res;
  double worst = 0.0, worst_no_effects = 0.0;
  int n = 0;
  for (const SimEpoch& e : run) {
    const PppEpochGeometry geo = model.begin_epoch(e.obs.time, kSite);
    for (size_t i = 0; i < e.truth.size(); ++i) {
      const SimSatTruth& t = e.truth[i];
      const auto bands = sim_bands(t.sat.system);
      const double f1 = carrier_frequency_hz_or_throw(t.sat.system, bands.first);
      const double f2 = carrier_frequency_hz_or_throw(t.sat.system, bands.second);
      SatelliteState st;
      st.p_ecef = t.p_sat_ecef;
      st.v_ecef = t.v_sat_ecef;
      st.dt_s = t.sat_clock_s;
      PppSatelliteInput in;
      in.sat = t.sat;
      in.state = &st;
      in.f1_hz = f1;
      in.f2_hz = f2;
      in.antex_freq1 = std::string(1, system_letter(t.sat.system)) + "0" + std::to_string(bands.first);
      in.antex_freq2 = std::string(1, system_letter(t.sat.system)) + "0" + std::to_string(bands.second);
      in.have_prev_wind_up = prev_wu.count(t.sat) > 0;
      in.prev_wind_up_cycles = in.have_prev_wind_up ? prev_wu[t.sat] : 0.0;
      PppModelOutput out;
      ASSERT_TRUE(model.evaluate(geo, in, kSite, ZenithDelays{}, &out));
      ASSERT_TRUE(out.satellite_antenna_applied);
      prev_wu[t.sat] = out.wind_up_cycles;
      const std::vector<ObsCode> codes = sim_obs_codes(t.sat.system);
      const double c1 = *e.obs.value(t.sat, codes[0]), c2 = *e.obs.value(t.sat, codes[4]);
      const double l1 = *e.obs.value(t.sat, codes[1]) * kSpeedOfLightMps / f1;
      const double l2 = *e.obs.value(t.sat, codes[5]) * kSpeedOfLightMps / f2;
      const double other = kSpeedOfLightMps * (e.rx_clock_s - t.sat_clock_s) + t.tropo_m;
      const double res = iono_free_m(c1, c2, f1, f2) - other - out.range_m;
      worst = std::max(worst, std::fabs(res));
      const double plain = geometric_range_m(t.p_sat_ecef, kSite);
      worst_no_effects = std::max(worst_no_effects, std::fabs(iono_free_m(c1, c2, f1, f2) - other - plain));
      phase_res[t.sat].push_back(iono_free_m(l1, l2, f1, f2) - other - out.range_m - out.wind_up_m);
      ++n;
    }
  }
  double worst_phase = 0.0;
  for (auto& [sat, v] : phase_res) {
    double mean = 0.0;
    for (double x : v) mean += x / static_cast<double>(v.size());
    for (double x : v) worst_phase = std::max(worst_phase, std::fabs(x - mean));
  }
  std::printf("all effects vs the PPP model: code IF %.4f m, phase IF %.4f m (without the models: %.3f m), n = %d\n",
              worst, worst_phase, worst_no_effects, n);
  EXPECT_LT(worst, 4e-3);        // 3 x 1 mm quantisation of the IF combination at most
  EXPECT_LT(worst_phase, 4e-3);  // ambiguities and wind-up integers are constant per arc
  EXPECT_GT(worst_no_effects, 0.5);
}


// Acceptance: the shipped open_sky scenario (all effects on) for 2 h; its static base station processed by
// `gilnav replay --mode ppp_static` with every PPP model on (the dataset's ANTEX) is < 2 cm 3D after the
// first hour, and without the solid tide model it is clearly worse. RTKLIB static PPP (tides, satellite
// PCO, wind-up on; the dataset's ANTEX) on the same file converges too.
// GILNAV_TEST_QUICK (sanitizer runs): 1 h, scored over the second half hour. Measured (release build):
//   full  2 h, 2nd hour:      3D RMS / max all models 4.2 / 8.1 mm, no tide 71.4 mm RMS, no satellite antenna
//                             64.8 mm, no wind-up 19.4 mm (4.7x); RTKLIB 0.078 m at 1 h, 0.055 m at 2 h (the ratio bounds are
//                             the acceptance criteria, the 2 cm max the acceptance bound).
//   quick 1 h, 2nd half hour: all models 8.9 / 17.1 mm, no tide 70.7 mm, no satellite antenna 79.2 mm, no
//                             wind-up 12.9 mm (1.44x); RTKLIB 0.051 m at 30 min, 0.078 m at the end.
TEST(GnssObsSim, DatasetPppWithAllEffectsAndAllModels) {
  namespace fs = std::filesystem;
  const std::string cli = GILNAV_CLI;
  const bool quick = test::quick();
  const int duration_s = quick ? 3600 : 7200;
  const fs::path dir = test::temp_dir("gnss_obs_sim_effects");
  const std::string ds = (dir / "ds").string();
  const auto sim = test::run("'" + cli + "' sim --scenario open_sky --set scenario.duration_s=" +
                             std::to_string(duration_s) + " --set lidar.enabled=false"
                             " --set gnss.interval_s=30 --set imu.rate_hz=10 --out '" + ds + "'");
  ASSERT_EQ(sim.status, 0) << sim.out;
  ASSERT_TRUE(fs::is_regular_file(fs::path(ds) / "gnss/satellites.atx"));
  const DatasetInput d = read_dataset_manifest(ds);
  for (const char* e : {"solid_tide", "shapiro", "phase_wind_up", "satellite_antenna_offsets"}) {
    ASSERT_TRUE(d.simulated_effects.count(e)) << e;
    EXPECT_TRUE(d.simulated_effects.at(e)) << e;
  }
  EXPECT_EQ(fs::path(d.antex).filename(), "satellites.atx");
  std::ifstream mf(fs::path(ds) / "manifest.yaml");
  std::string text((std::istreambuf_iterator<char>(mf)), std::istreambuf_iterator<char>());
  const size_t at = text.find("p_ecef_m:", text.find("  base:"));
  ASSERT_NE(at, std::string::npos);
  double x = 0, y = 0, z = 0;
  ASSERT_EQ(std::sscanf(text.c_str() + at, "p_ecef_m: [%lf, %lf, %lf]", &x, &y, &z), 3);
  const Eigen::Vector3d base(x, y, z);
  const std::string truth = strprintf("%.5f,%.5f,%.5f", x, y, z);
  auto ppp = [&](const std::string& name, const std::string& extra) {
    const std::string out = (dir / name).string();
    const auto r = test::run("'" + cli + "' replay --dataset '" + ds + "' --mode ppp_static --set input.obs='" + ds +
                             "/gnss/base.obs' --set 'extrinsics.p_b_antenna_m=[0,0,0]' " + extra + " --out '" + out + "'");
    EXPECT_EQ(r.status, 0) << r.out;
    const auto e = test::run("'" + cli + "' eval --json --skip " + std::to_string(duration_s / 2) + " --truth-xyz " + truth +
                             " --est '" + out + "/trajectory.csv'");
    EXPECT_EQ(e.status, 0) << e.out;
    const auto j = nlohmann::json::parse(e.out.substr(e.out.find('{')));
    return std::make_pair(j["rms_3d"].get<double>(), j["max_3d"].get<double>());
  };
  const auto all = ppp("all", "");
  const auto no_tide = ppp("no_tide", "--set ppp.solid_tide=false");
  const auto no_pco = ppp("no_pco", "--set ppp.satellite_antenna=false");
  const auto no_wu = ppp("no_wu", "--set ppp.wind_up=false");
  std::printf("PPP static base (%d s), 2nd half 3D RMS / max [m]: all models %.4f / %.4f, no tide %.4f / %.4f, no satellite "
              "antenna %.4f / %.4f, no wind-up %.4f / %.4f\n", duration_s, all.first, all.second, no_tide.first, no_tide.second,
              no_pco.first, no_pco.second, no_wu.first, no_wu.second);
  EXPECT_LT(all.second, 0.02);
  EXPECT_GT(no_tide.first, 3.0 * all.first);
  EXPECT_GT(no_tide.first, 0.02);
  EXPECT_GT(no_pco.first, 3.0 * all.first);
  EXPECT_GT(no_wu.first, (quick ? 1.3 : 1.5) * all.first);  // wind-up grows with the geometry change
  if (test::run("command -v rnx2rtkp").status == 0) {
    const std::string conf = test::write_file(dir / "ppp.conf",
                                              "pos1-posmode       =ppp-static\n"
                                              "pos1-frequency     =l1+l2\n"
                                              "pos1-navsys        =1\n"
                                              "pos1-elmask        =10\n"
                                              "pos1-ionoopt       =dual-freq\n"
                                              "pos1-tropopt       =est-ztd\n"
                                              "pos1-sateph        =precise\n"
                                              "pos1-tidecorr      =on\n"
                                              "pos1-posopt1       =on\n"
                                              "pos1-posopt3       =on\n"
                                              "pos2-armode        =off\n"
                                              "out-solformat      =xyz\n"
                                              "file-satantfile    =" + ds + "/gnss/satellites.atx\n");
    const std::string out = (dir / "rtk.pos").string();
    const auto r = test::run("rnx2rtkp -k '" + conf + "' -o '" + out + "' '" + ds + "/gnss/base.obs' '" + ds +
                             "/gnss/nav.rnx' '" + ds + "/gnss/orbit.sp3' '" + ds + "/gnss/clock.clk' 2>/dev/null");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto sol = read_xyz_pos(out);
    ASSERT_GT(sol.size(), quick ? 100u : 200u);
    const double e_mid = (sol[sol.size() / 2].second - base).norm(), e_end = (sol.back().second - base).norm();
    std::printf("RTKLIB PPP (GPS, all effects, satellites.atx): %.3f m half way, %.3f m at the end\n", e_mid, e_end);
    EXPECT_LT(e_mid, 0.15);
    EXPECT_LT(e_end, 0.15);
  }
  fs::remove_all(dir);
}


// Broadcast errors: the nav records deviate from the true orbit and clock by the configured sigmas
// (radial / along / cross-track RMS within 25 %, clock likewise), the precise products stay exact, and
// the default constellation has none.
TEST(GnssObsSim, BroadcastOrbitAndClockErrors) {
  ConstellationOptions co = constellation().options();
  co.duration_s = 6 * 3600.0;
  co.broadcast_radial_sigma_m = 0.3;
  co.broadcast_along_sigma_m = 1.0;
  co.broadcast_cross_sigma_m = 0.6;
  co.broadcast_clock_sigma_s = 1.5e-9;
  const SimConstellation c(co);
  ConstellationOptions exact = co;
  exact.broadcast_radial_sigma_m = exact.broadcast_along_sigma_m = exact.broadcast_cross_sigma_m = 0.0;
  exact.broadcast_clock_sigma_s = 0.0;
  const SimConstellation e(exact);
  EphemerisStore store, store_exact;
  for (const KeplerEphemeris& r : c.ephemerides()) store.add(r);
  for (const KeplerEphemeris& r : e.ephemerides()) store_exact.add(r);
  double s2[4] = {0, 0, 0, 0}, worst_exact = 0.0;
  int n = 0;
  for (const SatId& sat : c.satellites()) {
    if (sat.system == GnssSystem::BeiDou && sat.prn <= 5) continue;  // GEO: the ICD frame (checked below)
    for (double dt = 0; dt < 6 * 3600.0; dt += 1800.0) {
      const GpsTime t = co.start + dt;
      const BroadcastState tru = c.true_state(sat, t);
      EXPECT_LT((tru.p_ecef_m - e.true_state(sat, t).p_ecef_m).norm(), 1e-9);  // the truth is unchanged
      const auto b = store.state(sat, t);
      const auto x = store_exact.state(sat, t);
      ASSERT_TRUE(b && x);
      worst_exact = std::max(worst_exact, (x->p_ecef_m - tru.p_ecef_m).norm());
      const Eigen::Vector3d r = tru.p_ecef_m.normalized();
      const Eigen::Vector3d h = tru.p_ecef_m.cross(tru.v_ecef_m_s + Eigen::Vector3d(0, 0, wgs84::kOmegaE).cross(tru.p_ecef_m)).normalized();
      const Eigen::Vector3d a = h.cross(r);
      const Eigen::Vector3d d = b->p_ecef_m - tru.p_ecef_m;
      s2[0] += d.dot(r) * d.dot(r);
      s2[1] += d.dot(a) * d.dot(a);
      s2[2] += d.dot(h) * d.dot(h);
      const double dclk = (b->dt_sat_s - b->dt_rel_s) - (x->dt_sat_s - x->dt_rel_s);  // the exact broadcast's own (cm) error aside
      s2[3] += dclk * dclk;
      ++n;
    }
  }
  const double rr = std::sqrt(s2[0] / n), ra = std::sqrt(s2[1] / n), rc = std::sqrt(s2[2] / n), rk = std::sqrt(s2[3] / n);
  std::printf("broadcast errors (n = %d): radial %.2f m, along %.2f m, cross %.2f m, clock %.2f ns\n", n, rr, ra, rc, rk * 1e9);
  EXPECT_LT(worst_exact, 1e-6);
  EXPECT_NEAR(rr, 0.3, 0.075);
  EXPECT_NEAR(ra, std::hypot(1.0, 0.6 * std::cos(55 * kDegToRad)), 0.3);  // the node shift adds a cos(i) along
  EXPECT_NEAR(rc, 0.6, 0.15);
  EXPECT_NEAR(rk, 1.5e-9, 0.4e-9);
  // Precise products: the truth itself.
  const Sp3Data sp3 = c.sp3(900.0);
  const SatId g1{GnssSystem::GPS, 1};
  for (const Sp3Sample& smp : sp3.samples.at(g1)) {
    EXPECT_LT((smp.p_ecef_m - c.true_state(g1, smp.t).p_ecef_m).norm(), 1e-9);
    EXPECT_EQ(smp.clock_s, c.true_clock_s(g1, smp.t));
  }
  EXPECT_FALSE(constellation().options().broadcast_errors());
}

}  // namespace
}  // namespace gilnav
