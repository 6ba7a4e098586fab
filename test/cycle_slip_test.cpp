// Cycle-slip detection: synthetic dual- and single-frequency series with known slips, and a day of
// real data (ESBC, Septentrio PolaRx5, 30 s).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <vector>

#include "gilnav/core/error.hpp"
#include "gilnav/gnss/cycle_slip.hpp"
#include "gilnav/gnss/signal_selection.hpp"
#include "gilnav/gnss/signals.hpp"
#include "gilnav/io/rinex_obs.hpp"

using namespace gilnav;

namespace {

constexpr double kTwoPi = 6.283185307179586;
const double kLambda1M = wavelength_m(freq::kGpsL1Hz);
const double kLambda2M = wavelength_m(freq::kGpsL2Hz);
const SatId kG07{GnssSystem::GPS, 7};

// A smooth GPS L1/L2 pass: range and slant L1 ionosphere with their rates, plus white noise on code
// (metres), phase (metres) and Doppler (Hz). Phase in cycles follows the RINEX convention
// L = (rho - I) / lambda + N, Doppler D = -dL/dt.
struct Synthetic {
  double interval_s = 30.0;
  double code_sigma_m = 0.3;
  double phase_sigma_m = 0.003;
  double doppler_sigma_hz = 0.01;
  double iono_walk_m = 0.001;  // random walk of the L1 ionosphere per epoch [m]
  std::mt19937 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  double iono_walk_state_m = 0.0;
  double n1_cycles = 12345678.0, n2_cycles = 9876543.0;  // ambiguities; a slip adds to them

  explicit Synthetic(unsigned seed) : rng(seed) {}

  static double range_m(double t) { return 2.3e7 - 2.6e6 * std::sin(kTwoPi * t / 43082.0 + 0.3); }
  static double range_rate_mps(double t) { return -2.6e6 * kTwoPi / 43082.0 * std::cos(kTwoPi * t / 43082.0 + 0.3); }
  static double iono_m(double t) { return 4.0 + 2.5 * std::sin(kTwoPi * t / 21600.0) + 0.4 * std::sin(kTwoPi * t / 3000.0); }
  static double iono_rate_mps(double t) {
    return 2.5 * kTwoPi / 21600.0 * std::cos(kTwoPi * t / 21600.0) + 0.4 * kTwoPi / 3000.0 * std::cos(kTwoPi * t / 3000.0);
  }

  SlipInput epoch(int k, bool dual = true) {
    const double t = k * interval_s;
    iono_walk_state_m += iono_walk_m * normal(rng);
    const double gamma = iono_gamma(freq::kGpsL1Hz, freq::kGpsL2Hz);
    const double i1 = iono_m(t) + iono_walk_state_m;
    SlipInput in;
    in.time = GpsTime::from_week_tow(2111, 345600.0 + t);
    in.f1_hz = freq::kGpsL1Hz;
    in.phase1_cycles = (range_m(t) - i1 + phase_sigma_m * normal(rng)) / kLambda1M + n1_cycles;
    in.code1_m = range_m(t) + i1 + code_sigma_m * normal(rng);
    in.doppler1_hz = -(range_rate_mps(t) - iono_rate_mps(t)) / kLambda1M + doppler_sigma_hz * normal(rng);
    in.elevation_rad = 45.0 * kTwoPi / 360.0;
    if (dual) {
      in.f2_hz = freq::kGpsL2Hz;
      in.phase2_cycles = (range_m(t) - gamma * i1 + phase_sigma_m * normal(rng)) / kLambda2M + n2_cycles;
      in.code2_m = range_m(t) + gamma * i1 + code_sigma_m * normal(rng);
      in.doppler2_hz = -(range_rate_mps(t) - gamma * iono_rate_mps(t)) / kLambda2M + doppler_sigma_hz * normal(rng);
    }
    return in;
  }
};

// Runs `epochs` epochs, adds (dn1, dn2) cycles from epoch `slip_at` on; returns the results.
std::vector<SlipResult> run_series(unsigned seed, int epochs, int slip_at, double dn1, double dn2,
                                   const CycleSlipOptions& opt = {}, bool dual = true) {
  Synthetic syn(seed);
  CycleSlipDetector det(opt);
  std::vector<SlipResult> out;
  for (int k = 0; k < epochs; ++k) {
    if (k == slip_at) {
      syn.n1_cycles += dn1;
      syn.n2_cycles += dn2;
    }
    out.push_back(det.check(kG07, syn.epoch(k, dual)));
  }
  return out;
}

int count_slips(const std::vector<SlipResult>& r, int from, int to, uint32_t mask = ~0u) {
  int n = 0;
  for (int k = from; k < to; ++k) n += (r[static_cast<size_t>(k)].reasons & mask) != 0;
  return n;
}

}  // namespace

TEST(CycleSlip, ReasonNamesAndOptions) {
  EXPECT_EQ(slip_reason_string(0), "");
  EXPECT_EQ(slip_reason_string(slip_reason::kLli | slip_reason::kMelbourneWubbena), "LLI|MW");
  EXPECT_EQ(slip_reason_string(slip_reason::kGap | slip_reason::kNew | slip_reason::kDoppler), "DOPPLER|GAP|NEW");
  CycleSlipOptions bad;
  bad.gf_fit_points = 0;
  EXPECT_THROW(CycleSlipDetector{bad}, Error);
  bad = CycleSlipOptions{};
  bad.max_gap_s = -1.0;
  EXPECT_THROW(CycleSlipDetector{bad}, Error);
  CycleSlipDetector det;
  EXPECT_THROW(det.check(SatId{}, SlipInput{}), Error);
}

TEST(CycleSlip, NoFalseAlarmDualFrequency) {
  // 1000 epochs at 30 s, several noise realisations: only the first epoch (NEW) is flagged.
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto r = run_series(seed, 1000, -1, 0, 0);
    EXPECT_EQ(r[0].reasons, slip_reason::kNew);
    EXPECT_TRUE(r[0].slip_band1 && r[0].slip_band2);
    EXPECT_EQ(count_slips(r, 1, 1000), 0) << "seed " << seed;
    // The statistics are there for logging and behave as modelled.
    double max_gf_jump_m = 0.0, max_mw_dev = 0.0;
    for (size_t k = 1; k < r.size(); ++k) {
      ASSERT_TRUE(r[k].gf_tested && r[k].mw_tested);
      max_gf_jump_m = std::max(max_gf_jump_m, std::abs(r[k].gf_jump_m()));
      max_mw_dev = std::max(max_mw_dev, std::abs(r[k].mw_jump_cycles()));
    }
    EXPECT_LT(max_gf_jump_m, CycleSlipOptions{}.gf_threshold_m);
    EXPECT_GT(r.back().mw_count, 900);
    // MW noise: narrow-lane code 0.3 m * sqrt(f1^2 + f2^2) / (f1 + f2) = 0.214 m = 0.248 wide-lane cycles.
    EXPECT_NEAR(r.back().mw_sigma_cycles, 0.248, 0.03);
    EXPECT_LT(max_mw_dev, r.back().mw_threshold_cycles);
    EXPECT_FALSE(r[1].doppler1_tested);  // dual frequency: Doppler check off by default
  }
}

TEST(CycleSlip, DetectsOneCycleSlips) {
  // (1,0): dGF = lambda1 = 0.190 m; (0,1): -lambda2 = -0.244 m. Wide lane +-1 cycle, below the MW floor.
  for (auto [dn1, dn2, gf_m] : {std::tuple{1.0, 0.0, 0.1903}, std::tuple{0.0, 1.0, -0.2442}, std::tuple{-1.0, 0.0, -0.1903}}) {
    const auto r = run_series(7, 1000, 500, dn1, dn2);
    const SlipResult& s = r[500];
    EXPECT_TRUE(s.has(slip_reason::kGeometryFree)) << dn1 << "," << dn2;
    EXPECT_TRUE(s.slip_band1 && s.slip_band2);
    EXPECT_NEAR(s.gf_jump_m(), gf_m, 0.02);
    EXPECT_NEAR(s.mw_jump_cycles(), dn1 - dn2, 0.8);
    EXPECT_EQ(count_slips(r, 1, 500), 0);
    EXPECT_EQ(count_slips(r, 501, 1000), 0);  // the arcs restarted cleanly
  }
}

TEST(CycleSlip, OneOneSlipIsMarginalForGf) {
  // (1,1): dGF = lambda1 - lambda2 = -0.0539 m, just above the 0.05 m default; dMW = 0, so MW cannot see it.
  // With 3 mm phase noise the GF prediction residual has a sigma of ~6 mm: at 0.05 m the slip is caught
  // most of the time, not always; at 0.035 m always, still without false alarms on a long arc.
  EXPECT_NEAR(kLambda1M - kLambda2M, -0.0539, 1e-4);
  int caught_default = 0, caught_tight = 0, mw_flags = 0, false_tight = 0, early_tight = 0;
  CycleSlipOptions tight;
  tight.gf_threshold_m = 0.035;
  const int trials = 40;
  for (int i = 0; i < trials; ++i) {
    const auto r = run_series(100 + static_cast<unsigned>(i), 400, 300, 1.0, 1.0);
    caught_default += r[300].has(slip_reason::kGeometryFree);
    mw_flags += r[300].has(slip_reason::kMelbourneWubbena);
    EXPECT_NEAR(r[300].gf_jump_m(), -0.0539, 0.025);
    const auto t = run_series(100 + static_cast<unsigned>(i), 400, 300, 1.0, 1.0, tight);
    caught_tight += t[300].has(slip_reason::kGeometryFree);
    false_tight += count_slips(t, 10, 300);
    early_tight += count_slips(t, 1, 10);
  }
  std::printf("[ info ] (1,1) slip: GF caught %d/%d at 0.05 m, %d/%d at 0.035 m (false alarms in the first 10 epochs"
              " of the arcs: %d); MW %d\n", caught_default, trials, caught_tight, trials, early_tight, mw_flags);
  EXPECT_GT(caught_default, trials / 2);
  EXPECT_EQ(caught_tight, trials);
  EXPECT_EQ(false_tight, 0);
  EXPECT_EQ(mw_flags, 0);
}

TEST(CycleSlip, GfInsensitivePairCaughtByMw) {
  // lambda1 / lambda2 = 120 / 154 = 60 / 77: 77 L1 cycles and 60 L2 cycles are the same length, so GF
  // does not move, but the wide lane jumps by 17 cycles.
  EXPECT_NEAR(77.0 * kLambda1M - 60.0 * kLambda2M, 0.0, 1e-9);
  const auto r = run_series(11, 1000, 500, 77.0, 60.0);
  EXPECT_FALSE(r[500].has(slip_reason::kGeometryFree));
  EXPECT_TRUE(r[500].has(slip_reason::kMelbourneWubbena));
  EXPECT_NEAR(r[500].mw_jump_cycles(), 17.0, 1.0);
  EXPECT_NEAR(r[500].gf_jump_m(), 0.0, 0.03);
  EXPECT_EQ(count_slips(r, 1, 500) + count_slips(r, 501, 1000), 0);
  // (9,7): dGF = 3 mm, dMW = 2 cycles: also MW only.
  const auto q = run_series(12, 600, 300, 9.0, 7.0);
  EXPECT_EQ(q[300].reasons, slip_reason::kMelbourneWubbena);
}

TEST(CycleSlip, GfOnlySlip) {
  // (2,2): dGF = -0.108 m, dMW = 0: only GF flags it.
  const auto r = run_series(13, 600, 300, 2.0, 2.0);
  EXPECT_EQ(r[300].reasons, slip_reason::kGeometryFree);
  EXPECT_EQ(count_slips(r, 1, 300) + count_slips(r, 301, 600), 0);
}

TEST(CycleSlip, HalfCycleSlipsAndFlag) {
  // A real half-cycle jump on L1 (0.095 m) or on L2 (0.122 m) is a GF slip.
  EXPECT_TRUE(run_series(21, 400, 200, 0.5, 0.0)[200].has(slip_reason::kGeometryFree));
  EXPECT_TRUE(run_series(22, 400, 200, 0.0, -0.5)[200].has(slip_reason::kGeometryFree));
  // LLI bit 1 = half-cycle ambiguity possible: reported, not a slip. LLI 3 = loss of lock + half cycle.
  Synthetic syn(23);
  CycleSlipDetector det;
  for (int k = 0; k < 10; ++k) det.check(kG07, syn.epoch(k));
  SlipInput in = syn.epoch(10);
  in.lli2 = 2;
  SlipResult r = det.check(kG07, in);
  EXPECT_FALSE(r.slip());
  EXPECT_TRUE(r.half_cycle2);
  EXPECT_FALSE(r.half_cycle1);
  in = syn.epoch(11);
  in.lli1 = 3;
  r = det.check(kG07, in);
  EXPECT_EQ(r.reasons, slip_reason::kLli);
  EXPECT_TRUE(r.half_cycle1);
  EXPECT_TRUE(r.slip_band1);
  EXPECT_FALSE(r.slip_band2);
}

TEST(CycleSlip, LliOnlySlip) {
  Synthetic syn(31);
  CycleSlipDetector det;
  for (int k = 0; k < 50; ++k) ASSERT_EQ(det.check(kG07, syn.epoch(k)).slip(), k == 0);
  SlipInput in = syn.epoch(50);
  in.lli2 = 1;  // loss of lock on L2, phases continuous
  const SlipResult r = det.check(kG07, in);
  EXPECT_EQ(r.reasons, slip_reason::kLli);
  EXPECT_FALSE(r.slip_band1);
  EXPECT_TRUE(r.slip_band2);
  EXPECT_TRUE(r.gf_tested && r.mw_tested);  // the statistics are still computed and logged
  // The arcs restarted: the next epoch is tested against a one-value GF arc and MW mean, no slip.
  const SlipResult next = det.check(kG07, syn.epoch(51));
  EXPECT_FALSE(next.slip());
  EXPECT_EQ(next.mw_count, 1);
  EXPECT_EQ(next.gf_fit_points, 1);
}

TEST(CycleSlip, DataGapAndNewSatellite) {
  Synthetic syn(41);
  CycleSlipDetector det;
  const SlipResult first = det.check(kG07, syn.epoch(0));
  EXPECT_EQ(first.reasons, slip_reason::kNew);
  for (int k = 1; k < 20; ++k) ASSERT_FALSE(det.check(kG07, syn.epoch(k)).slip());
  syn.epoch(20);  // one epoch missing: 60 s = max_gap_s, still continuous
  SlipResult r = det.check(kG07, syn.epoch(21));
  EXPECT_FALSE(r.slip());
  EXPECT_DOUBLE_EQ(r.dt_s, 60.0);
  for (int k = 22; k < 25; ++k) syn.epoch(k);  // 120 s gap
  r = det.check(kG07, syn.epoch(25));
  EXPECT_EQ(r.reasons, slip_reason::kGap);
  EXPECT_TRUE(r.slip_band1 && r.slip_band2);
  EXPECT_FALSE(r.gf_tested || r.mw_tested);
  EXPECT_FALSE(det.check(kG07, syn.epoch(26)).slip());
  // Same epoch again: time not increasing is a gap too.
  EXPECT_TRUE(det.check(kG07, syn.epoch(26)).has(slip_reason::kGap));
  // Another satellite is independent; reset() makes a satellite new.
  const SatId e11{GnssSystem::Galileo, 11};
  EXPECT_EQ(det.check(e11, syn.epoch(27)).reasons, slip_reason::kNew);
  EXPECT_FALSE(det.check(kG07, syn.epoch(27)).slip());
  det.reset(kG07);
  EXPECT_EQ(det.check(kG07, syn.epoch(28)).reasons, slip_reason::kNew);
  // A band appearing later is NEW for that band only.
  CycleSlipDetector det2;
  Synthetic s2(42);
  EXPECT_TRUE(det2.check(kG07, s2.epoch(0, false)).slip_band1);
  EXPECT_FALSE(det2.check(kG07, s2.epoch(1, false)).slip());
  r = det2.check(kG07, s2.epoch(2, true));
  EXPECT_EQ(r.reasons, slip_reason::kNew);
  EXPECT_FALSE(r.slip_band1);
  EXPECT_TRUE(r.slip_band2);
  EXPECT_FALSE(det2.check(kG07, s2.epoch(3, true)).slip());
  // A call without any phase leaves the state alone.
  SlipInput code_only = s2.epoch(4, true);
  code_only.phase1_cycles.reset();
  code_only.phase2_cycles.reset();
  EXPECT_FALSE(det2.check(kG07, code_only).slip());
  EXPECT_FALSE(det2.check(kG07, s2.epoch(5, true)).slip());
}

TEST(CycleSlip, BandGapElevationScalingAndFrequencyChange) {
  // L2 missing for 90 s while L1 continues: GAP for band 2 only; the GF arc is not extrapolated across.
  Synthetic syn(71);
  CycleSlipDetector det;
  for (int k = 0; k < 20; ++k) ASSERT_EQ(det.check(kG07, syn.epoch(k)).slip(), k == 0);
  for (int k = 20; k < 23; ++k) ASSERT_FALSE(det.check(kG07, syn.epoch(k, false)).slip());
  SlipResult r = det.check(kG07, syn.epoch(23));
  EXPECT_EQ(r.reasons, slip_reason::kGap);
  EXPECT_FALSE(r.slip_band1);
  EXPECT_TRUE(r.slip_band2);
  EXPECT_FALSE(r.gf_tested);
  EXPECT_FALSE(det.check(kG07, syn.epoch(24)).slip());

  // GF threshold: gf_threshold_m above 15 deg, * sin(15 deg) / sin(el) below, at most 3 times.
  SlipInput in = syn.epoch(25);
  r = det.check(kG07, in);
  EXPECT_DOUBLE_EQ(r.gf_threshold_m, 0.05);
  in = syn.epoch(26);
  in.elevation_rad = 5.0 * kTwoPi / 360.0;
  r = det.check(kG07, in);
  EXPECT_NEAR(r.gf_threshold_m, 0.05 * std::sin(15.0 * kTwoPi / 360.0) / std::sin(5.0 * kTwoPi / 360.0), 1e-12);
  in = syn.epoch(27);
  in.elevation_rad = 1.0 * kTwoPi / 360.0;
  EXPECT_DOUBLE_EQ(det.check(kG07, in).gf_threshold_m, 0.15);
  EXPECT_FALSE(det.check(kG07, syn.epoch(28)).slip());

  // Another carrier on a band (e.g. a GLONASS channel or another signal): the satellite starts anew.
  in = syn.epoch(29);
  in.f2_hz = freq::kGpsL5Hz;
  r = det.check(kG07, in);
  EXPECT_EQ(r.reasons, slip_reason::kNew);
  EXPECT_TRUE(r.slip_band1 && r.slip_band2);
}

TEST(CycleSlip, SingleFrequencyDoppler) {
  // Single frequency, Doppler noise 0.01 Hz. At 1 s (threshold 0.5 + 0.3 * 1 = 0.8 cycles) a 1-cycle
  // slip of either sign is caught; at 30 s (9.5 cycles, sized for real receiver clocks and Doppler
  // noise, see RealDataEsbcGps) it is not, a 20-cycle slip is; no false alarm on the smooth pass.
  struct Case {
    double interval_s, dn1;
    bool detected;
  };
  for (const Case& c : {Case{1.0, 1.0, true}, Case{1.0, -1.0, true}, Case{30.0, 1.0, false}, Case{30.0, -20.0, true}}) {
    Synthetic syn(51);
    syn.interval_s = c.interval_s;
    CycleSlipDetector det;
    int false_alarms = 0;
    double max_residual = 0.0;
    for (int k = 0; k < 1000; ++k) {
      if (k == 600) syn.n1_cycles += c.dn1;
      const SlipResult r = det.check(kG07, syn.epoch(k, false));
      if (k == 0) continue;
      ASSERT_TRUE(r.doppler1_tested);
      EXPECT_FALSE(r.gf_tested || r.mw_tested);
      if (k == 600) {
        EXPECT_EQ(r.reasons, c.detected ? slip_reason::kDoppler : 0u) << "dt " << c.interval_s << " slip " << c.dn1;
        EXPECT_EQ(r.slip_band1, c.detected);
        EXPECT_NEAR(r.doppler1_residual_cycles, c.dn1, 0.8);
      } else {
        false_alarms += r.slip();
        max_residual = std::max(max_residual, std::abs(r.doppler1_residual_cycles));
      }
    }
    EXPECT_EQ(false_alarms, 0) << "dt " << c.interval_s;
    // Residual sigma: phase 3 mm * sqrt(2) / lambda1 = 0.022 cycles, Doppler 0.01 Hz / sqrt(2) * dt.
    EXPECT_LT(max_residual, 4.5 * std::hypot(0.0223, 0.0071 * c.interval_s));
  }
  // The opposite sign (dL/dt = +D) would leave residuals of 2 D dt.
  Synthetic syn(52);
  const SlipInput a = syn.epoch(0, false), b = syn.epoch(1, false);
  const double wrong_sign = (*b.phase1_cycles - *a.phase1_cycles) - 0.5 * (*a.doppler1_hz + *b.doppler1_hz) * 30.0;
  EXPECT_GT(std::abs(wrong_sign), 100.0);
}

TEST(CycleSlip, DopplerReceiverClockTerm) {
  // Five satellites at 1 s whose phases share a receiver-clock wander the Dopplers do not show
  // (f1 * dclk of about +-2 cycles per second). Without the epoch clock term the check fires all the
  // time; with doppler_clock_term_s() it is quiet, and still catches a 1-cycle slip on one satellite.
  std::vector<Synthetic> syn;
  std::vector<SatId> sats;
  for (int i = 0; i < 5; ++i) {
    syn.emplace_back(60 + static_cast<unsigned>(i));
    syn.back().interval_s = 1.0;
    syn.back().n1_cycles += 1000.0 * i;
    sats.push_back(SatId{GnssSystem::GPS, 3 + 2 * i});
  }
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  CycleSlipDetector with_term, without_term;
  double clock_s = 0.0;
  int false_with = 0, false_without = 0;
  std::vector<SlipInput> in(sats.size());
  for (int k = 0; k < 300; ++k) {
    clock_s += 2.0 / freq::kGpsL1Hz * normal(rng);
    for (size_t i = 0; i < sats.size(); ++i) {
      if (k == 200 && i == 2) syn[i].n1_cycles += 1.0;
      in[i] = syn[i].epoch(k, false);
      *in[i].phase1_cycles += freq::kGpsL1Hz * clock_s;
    }
    const std::optional<double> term = with_term.doppler_clock_term_s(sats.data(), in.data(), in.size());
    EXPECT_EQ(term.has_value(), k > 0);
    for (size_t i = 0; i < sats.size(); ++i) {
      const SlipResult raw = without_term.check(sats[i], in[i]);
      in[i].doppler_clock_term_s = term;
      const SlipResult r = with_term.check(sats[i], in[i]);
      if (k == 0) continue;
      if (k == 200 && i == 2) {
        EXPECT_EQ(r.reasons, slip_reason::kDoppler);
        EXPECT_NEAR(r.doppler1_residual_cycles, 1.0, 0.2);
      } else {
        false_with += r.slip();
      }
      false_without += raw.slip();
    }
  }
  EXPECT_EQ(false_with, 0);
  EXPECT_GT(false_without, 300);
}

namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(i), v.end());
  return v[i];
}

}  // namespace

TEST(CycleSlip, RealDataEsbcGps) {
  const std::string path =
      std::string(GILNAV_SHARED_DATA) + "/esbc-2020-177/obs/ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  RinexObsReader reader(path);
  const SignalPriorities prio;   // GPS C1W/L1C + C2W/L2W on this file
  CycleSlipDetector dual_det;    // dual frequency: LLI, GF, MW
  CycleSlipDetector single_det;  // L1C + D1C only: LLI, Doppler (with the epoch clock term)
  ObsEpoch ep;
  long dual_obs = 0, single_obs = 0, half_cycle = 0, single_tested = 0;
  long dual_reasons[slip_reason::kCount] = {}, single_reasons[slip_reason::kCount] = {};
  long sign_pairs = 0, sign_minus_better = 0, gf_mw_flagged = 0;
  std::vector<bool> sats_seen(kMaxSatIndex, false);
  std::vector<double> gf_jump_m, mw_dev_cycles, dop_res_cycles, dop_raw_cycles;
  std::vector<SatId> sats;
  std::vector<SlipInput> dual_in, single_in;
  struct Prev {
    bool valid = false;
    GpsTime time;
    double phase_cycles = 0.0, doppler_hz = 0.0;
  };
  std::vector<Prev> prev(kMaxSatIndex);
  while (reader.next(ep)) {
    if (ep.flag > 1) continue;
    sats.clear();
    dual_in.clear();
    single_in.clear();
    for (const SatObs& so : ep.sats) {
      if (so.sat.system != GnssSystem::GPS) continue;
      const SelectedSignals sel = select_signals(ep, so, prio);
      if (!sel.phase1) continue;
      ASSERT_EQ(sel.phase1->code, ObsCode("L1C"));
      SlipInput in;
      in.time = ep.time;
      in.f1_hz = freq::kGpsL1Hz;
      in.phase1_cycles = sel.phase1->value;
      in.lli1 = sel.phase1->lli;
      const ObsSignal* d1 = ep.find(so.sat, ObsCode("D1C"));
      if (d1 && d1->value != 0.0) in.doppler1_hz = d1->value;
      single_in.push_back(in);
      if (sel.code1) in.code1_m = sel.code1->value;
      if (sel.phase2) {
        in.f2_hz = freq::kGpsL2Hz;
        in.phase2_cycles = sel.phase2->value;
        in.lli2 = sel.phase2->lli;
        if (sel.code2) in.code2_m = sel.code2->value;
      }
      dual_in.push_back(in);
      sats.push_back(so.sat);
    }
    const std::optional<double> clock_s = single_det.doppler_clock_term_s(sats.data(), single_in.data(), sats.size());
    const std::optional<double> dual_clock_s = dual_det.doppler_clock_term_s(sats.data(), dual_in.data(), sats.size());
    for (size_t i = 0; i < sats.size(); ++i) {
      dual_in[i].doppler_clock_term_s = dual_clock_s;  // used in epochs where L2 is missing
      const SlipResult r = dual_det.check(sats[i], dual_in[i]);
      dual_obs += dual_in[i].phase2_cycles.has_value();
      for (int b = 0; b < slip_reason::kCount; ++b) dual_reasons[b] += (r.reasons >> b) & 1u;
      gf_mw_flagged += (r.reasons & (slip_reason::kGeometryFree | slip_reason::kMelbourneWubbena)) != 0;
      sats_seen[static_cast<size_t>(sats[i].index())] = true;
      half_cycle += r.half_cycle1 || r.half_cycle2;
      if (r.gf_tested) gf_jump_m.push_back(std::abs(r.gf_jump_m()));
      if (r.mw_tested) mw_dev_cycles.push_back(std::abs(r.mw_jump_cycles()));

      SlipInput& in = single_in[i];
      in.doppler_clock_term_s = clock_s;
      const SlipResult s = single_det.check(sats[i], in);
      ++single_obs;
      for (int b = 0; b < slip_reason::kCount; ++b) single_reasons[b] += (s.reasons >> b) & 1u;
      if (s.doppler1_tested) {
        ++single_tested;
        dop_res_cycles.push_back(std::abs(s.doppler1_residual_cycles));
        dop_raw_cycles.push_back(std::abs(s.doppler1_residual_cycles + freq::kGpsL1Hz * clock_s.value_or(0.0)));
      }
      // Sign convention, checked without the detector: over 30 s, L(t2) - L(t1) against -+ mean(D) dt.
      Prev& p = prev[static_cast<size_t>(sats[i].index())];
      if (p.valid && in.doppler1_hz && ep.time - p.time == 30.0 && !(in.lli1 & 1)) {
        const double dl = *in.phase1_cycles - p.phase_cycles;
        const double integrated = 0.5 * (*in.doppler1_hz + p.doppler_hz) * 30.0;
        ++sign_pairs;
        sign_minus_better += std::abs(dl + integrated) < 0.01 * std::abs(dl - integrated);
      }
      p.valid = in.doppler1_hz.has_value();
      p.time = ep.time;
      p.phase_cycles = *in.phase1_cycles;
      p.doppler_hz = in.doppler1_hz.value_or(0.0);
    }
  }
  std::printf("[ info ] Doppler sign: |dL + mean(D) dt| < 1 %% of |dL - mean(D) dt| in %ld of %ld pairs\n",
              sign_minus_better, sign_pairs);
  std::printf("[ info ] ESBC GPS L1C/L2W + C1W/C2W: %ld dual-frequency observations; flags:", dual_obs);
  for (int b = 0; b < slip_reason::kCount; ++b) std::printf(" %s %ld", slip_reason_name(b), dual_reasons[b]);
  std::printf("; half-cycle %ld; GF or MW %ld (%.2f %%)\n", half_cycle, gf_mw_flagged,
              100.0 * static_cast<double>(gf_mw_flagged) / static_cast<double>(std::max(dual_obs, 1L)));
  std::printf("[ info ] ESBC GPS L1C + D1C single frequency: %ld observations, %ld Doppler-tested; flags:", single_obs,
              single_tested);
  for (int b = 0; b < slip_reason::kCount; ++b) std::printf(" %s %ld", slip_reason_name(b), single_reasons[b]);
  std::printf("\n");
  for (double p : {0.5, 0.9, 0.99, 0.999})
    std::printf("[ info ] p%g: |GF jump| %.4f m, |MW - mean| %.3f cyc, |Doppler res| %.3f cyc (no clock term %.3f)\n",
                p * 100, percentile(gf_jump_m, p), percentile(mw_dev_cycles, p), percentile(dop_res_cycles, p),
                percentile(dop_raw_cycles, p));
  const long n_sats = std::count(sats_seen.begin(), sats_seen.end(), true);
  ASSERT_GT(dual_obs, 25000);  // 2880 epochs x ~11 GPS satellites
  // RINEX sign convention: phase runs like the range, Doppler is positive when approaching.
  EXPECT_GT(sign_minus_better, 0.99 * static_cast<double>(sign_pairs));
  // A geodetic station: GF/MW slips (real ones at rising satellites, the rest low-elevation noise, no
  // elevation given here) stay well below 1 % of the observations; every satellite starts NEW once.
  EXPECT_LT(gf_mw_flagged, 0.01 * static_cast<double>(dual_obs));
  EXPECT_EQ(single_reasons[5], n_sats);
  EXPECT_GE(dual_reasons[5], n_sats);  // + L2 appearing after L1 on some rising satellites
  // Doppler at 30 s: the epoch clock term removes most of the residual; few flags remain.
  EXPECT_LT(percentile(dop_res_cycles, 0.5), percentile(dop_raw_cycles, 0.5) / 3.0);
  EXPECT_LT(single_reasons[3], 0.01 * static_cast<double>(single_tested));
  EXPECT_GT(single_tested, 0.95 * static_cast<double>(single_obs));
}
