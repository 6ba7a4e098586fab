// GLIO's DD pseudorange and Doppler models (gnss/double_difference.hpp) and the base station's epochs
// (io/base_obs_buffer.hpp) on a simulated open-sky drive with its base station: residuals at the truth
// within the simulated noise, the DD covariance whitening the rows, Jacobians against central
// differences, a satellite missing at the base, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/gnss/double_difference.hpp"
#include "gilnav/gnss/ephemeris.hpp"
#include "gilnav/gnss/signals.hpp"
#include "gilnav/io/base_obs_buffer.hpp"
#include "gilnav/io/rinex_nav.hpp"
#include "gilnav/io/trajectory.hpp"
#include "gilnav/pipeline/dataset_input.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

namespace fs = std::filesystem;

// The simulated open-sky drive (120 s, base station 300 m east, 200 m north, 30 m up of the origin) and its
// truth, read once.
struct Drive {
  DatasetInput d;
  Eigen::Vector3d p_base = Eigen::Vector3d::Zero();  // manifest gnss.base.p_ecef_m
  EphemerisStore eph;
  std::unique_ptr<BroadcastSatelliteSource> src;
  Trajectory truth;
  std::vector<ObsEpoch> rover;
  std::vector<GnssSystem> systems{GnssSystem::GPS, GnssSystem::Galileo, GnssSystem::BeiDou};
  SignalPriorities signals;

  // The antenna position (and velocity by central differences over the 200 Hz truth) at a rover epoch.
  bool antenna(const GpsTime& t, Eigen::Vector3d* p, Eigen::Vector3d* v) const {
    const size_t n = truth.epochs.size();
    for (size_t i = 0; i < n && n >= 2; ++i) {
      if (std::abs(truth.epochs[i].t - t) > 1e-6) continue;
      auto at = [&](size_t k) {
        const TrajectoryEpoch& e = truth.epochs[k];
        const Geodetic g = geodetic_from_ecef(e.p_ecef);
        return Eigen::Vector3d(e.p_ecef + R_ned_ecef(g.lat, g.lon).transpose() * R_n_b_from_euler(*e.attitude) * d.p_b_antenna_m);
      };
      *p = at(i);
      const size_t a = i > 0 ? i - 1 : i, b = i + 1 < n ? i + 1 : i;  // one-sided at the ends
      *v = (at(b) - at(a)) / (truth.epochs[b].t - truth.epochs[a].t);
      return true;
    }
    return false;
  }
};

const Drive& drive() {
  static const Drive* dr = [] {
    auto* x = new Drive;
    const fs::path dir = test::simulated_dataset("dd_open_sky", "open_sky", 5, 120, "--set lidar.enabled=false");
    x->d = read_dataset_manifest(dir.string());
    Config m = Config::from_file((dir / "manifest.yaml").string());
    m.get("gnss.base.p_ecef_m", x->p_base);
    x->eph.add(read_rinex_nav(x->d.nav));
    x->src = std::make_unique<BroadcastSatelliteSource>(x->eph);
    x->truth = read_trajectory(x->d.truth);
    RinexObsReader r(x->d.rover_obs);
    ObsEpoch ep;
    while (r.next(ep)) x->rover.push_back(ep);
    return x;
  }();
  return *dr;
}

// Rover epoch i, the base epoch of its time (from a buffer of its own) and the antenna's truth.
struct Sample {
  BaseObsBuffer buffer;
  const ObsEpoch& rover;
  const ObsEpoch* base;
  Eigen::Vector3d p, v;
  bool ok;
  Sample(const Drive& dr, size_t i)
      : buffer(dr.d.base_obs), rover(dr.rover.at(i)), base(buffer.at(rover.time)), ok(base && dr.antenna(rover.time, &p, &v)) {}
};

// The simulator's noise: code sigma 0.3 m / sin(el) at both receivers (open_sky.yaml), Doppler 0.05 Hz.
DdOptions sim_options() {
  DdOptions o;
  o.code_sigma_a_m = 0.0;
  o.code_sigma_b_m = 0.3;
  return o;
}

// A copy of an epoch without one satellite.
ObsEpoch without(const ObsEpoch& ep, const SatId& sat) {
  ObsEpoch out = ep;
  out.sats.clear();
  out.signals.clear();
  for (const SatObs& so : ep.sats) {
    if (so.sat == sat) continue;
    SatObs s = so;
    s.first = static_cast<uint32_t>(out.signals.size());
    out.signals.insert(out.signals.end(), ep.begin(so), ep.end(so));
    out.sats.push_back(s);
  }
  return out;
}

// Sets every signal of `type` of a satellite to v.
void set_values(ObsEpoch* ep, const SatId& sat, char type, double v) {
  const SatObs* so = ep->find(sat);
  ASSERT_NE(so, nullptr);
  for (uint32_t i = so->first; i < so->first + so->count; ++i)
    if (ep->signals[i].code.type == type) ep->signals[i].value = v;
}

TEST(DoubleDifference, ResidualsAtTruthWithinSimulatedNoiseAndWhitened) {
  const Drive& dr = drive();
  ASSERT_FALSE(dr.d.base_obs.empty());
  BaseObsBuffer base(dr.d.base_obs);
  // The base file's header carries the manifest's base position (the position the factors hold fixed).
  EXPECT_LT((base.header_position_ecef_m() - dr.p_base).norm(), 1e-3);
  const DdOptions opt = sim_options();
  double sum_w2 = 0.0, sum_r2 = 0.0, max_abs_w = 0.0;
  int rows = 0, epochs = 0, groups = 0;
  // Mean products of neighbouring rows of a group: raw rows normalised by their own sigma (correlated
  // through the reference, ~0.5) against the whitened rows (~0).
  double raw_corr = 0.0, white_corr = 0.0, model_corr = 0.0;
  int pairs = 0;
  for (const ObsEpoch& ep : dr.rover) {
    const ObsEpoch* b = base.at(ep.time);
    ASSERT_NE(b, nullptr) << to_string(ep.time);
    Eigen::Vector3d p, v;
    ASSERT_TRUE(dr.antenna(ep.time, &p, &v));
    // Weights from a rover position 20 m off (the keyframe's prediction): the residuals are taken at the truth.
    const DdEpoch dd = build_double_differences(ep, *b, *dr.src, dr.signals, dr.systems, dr.p_base, p + Eigen::Vector3d(12, -9, 13), opt);
    EXPECT_TRUE(dd.notes.empty()) << test::join_lines(dd.notes);
    EXPECT_EQ(dd.missing_at_base, 0);
    ++epochs;
    for (const DdGroup& g : dd.groups) {
      ++groups;
      // The reference is the highest satellite of the group.
      for (const DdSatellite& s : g.sats) EXPECT_LE(s.el_rover_rad, g.ref.el_rover_rad);
      Eigen::VectorXd r, w;
      dd_residuals(g, p, &r);
      dd_whitened_residuals(g, p, &w);
      for (Eigen::Index i = 0; i < r.size(); ++i) {
        sum_r2 += r(i) * r(i);
        sum_w2 += w(i) * w(i);
        max_abs_w = std::max(max_abs_w, std::abs(w(i)));
        ++rows;
        if (i > 0) {
          const double s2 = std::sqrt(g.cov_m2(i, i) * g.cov_m2(i - 1, i - 1));
          raw_corr += r(i) * r(i - 1) / s2;
          model_corr += g.cov_m2(i, i - 1) / s2;
          white_corr += w(i) * w(i - 1);
          ++pairs;
        }
      }
    }
  }
  ASSERT_GT(rows, 0);
  const double chi2_per_row = sum_w2 / rows, rms = std::sqrt(sum_r2 / rows);
  raw_corr /= pairs;
  white_corr /= pairs;
  model_corr /= pairs;
  std::printf("DD at truth: %d epochs, %d groups, %d rows; rms %.3f m, chi2/row %.3f, max |w| %.2f, corr raw %.3f (model %.3f) white %.3f\n",
              epochs, groups, rows, rms, chi2_per_row, max_abs_w, raw_corr, model_corr, white_corr);
  EXPECT_EQ(epochs, 121);
  EXPECT_GT(rows, 121 * 12);
  // Measured (seed 5): chi2/row 1.007, neighbouring rows correlated 0.233 (the model's 0.23x: the reference
  // is the highest, so its share of the variance is small), whitened -0.013, max |w| 3.2. Bounds ~4 sigma of
  // the sample statistics (3000 rows: chi2/row +-0.026, mean products +-0.02).
  EXPECT_NEAR(chi2_per_row, 1.0, 0.1);
  EXPECT_NEAR(raw_corr, model_corr, 0.08);
  EXPECT_GT(model_corr, 0.15);
  EXPECT_LT(std::abs(white_corr), 0.08);
  EXPECT_LT(max_abs_w, 4.5);
  EXPECT_EQ(base.epochs_matched(), 121);
  EXPECT_EQ(base.epochs_unused(), 0);
}

TEST(DoubleDifference, DopplerAtTruthWithinSimulatedNoise) {
  const Drive& dr = drive();
  DdOptions opt;
  opt.doppler_sigma_a_m_s = 0.0095;  // 0.05 Hz at ~1.58 GHz, not elevation-dependent in the simulator
  opt.doppler_sigma_b_m_s = 0.0;
  double sum2 = 0.0, drift_mean = 0.0;
  int rows = 0, epochs = 0;
  for (const ObsEpoch& ep : dr.rover) {
    Eigen::Vector3d p, v;
    ASSERT_TRUE(dr.antenna(ep.time, &p, &v));
    RangeRateRowCounts c;
    const std::vector<RangeRateRow> dop = doppler_rows(ep, *dr.src, dr.signals, dr.systems, p, opt, &c);
    EXPECT_EQ(c.no_doppler + c.no_state + c.not_finite, 0);
    ASSERT_GE(dop.size(), 5u);
    // The drift is not in the truth: the mean residual of the epoch (one parameter taken out).
    double mean = 0.0;
    for (const RangeRateRow& row : dop) mean += doppler_residual(row, p, v, 0.0);
    mean /= static_cast<double>(dop.size());
    drift_mean += mean;
    for (const RangeRateRow& row : dop) {
      const double r = doppler_residual(row, p, v, mean);
      sum2 += r * r;
      ++rows;
    }
    rows -= 1;  // the drift taken out
    ++epochs;
  }
  const double rms = std::sqrt(sum2 / rows);
  drift_mean /= epochs;
  std::printf("Doppler at truth: %d epochs, %d rows, rms %.4f m/s, mean drift %.4f m/s\n", epochs, rows, rms, drift_mean);
  // Measured (seed 5): rms 0.0103 m/s against 0.0095 simulated; the simulated drift is c 5e-10 = 0.15 m/s.
  EXPECT_GT(rms, 0.0085);
  EXPECT_LT(rms, 0.011);
  EXPECT_NEAR(drift_mean, 0.15, 0.02);
}

TEST(DoubleDifference, JacobiansMatchCentralDifferences) {
  const Drive& dr = drive();
  const Sample smp(dr, 40);
  ASSERT_TRUE(smp.ok);
  const ObsEpoch& ep = smp.rover;
  const ObsEpoch* b = smp.base;
  const Eigen::Vector3d p = smp.p, v = smp.v;
  const Eigen::Vector3d p0 = p + Eigen::Vector3d(30, -20, 15);  // away from the truth
  const DdEpoch dd = build_double_differences(ep, *b, *dr.src, dr.signals, dr.systems, dr.p_base, p0, DdOptions{});
  ASSERT_EQ(dd.groups.size(), 3u);
  const double h = 1.0;  // ranges of 2e7 m round to 4e-9 m: a metre's step keeps that below 1e-8
  for (const DdGroup& g : dd.groups) {
    Eigen::VectorXd r, rp, rm;
    Eigen::Matrix<double, Eigen::Dynamic, 3> J;
    dd_whitened_residuals(g, p0, &r, &J);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(k) * h;
      dd_whitened_residuals(g, p0 + e, &rp);
      dd_whitened_residuals(g, p0 - e, &rm);
      const Eigen::VectorXd num = (rp - rm) / (2 * h);
      EXPECT_LT((num - J.col(k)).cwiseAbs().maxCoeff(), 1e-7) << system_name(g.system) << " col " << k;
    }
  }
  const std::vector<RangeRateRow> dop = doppler_rows(ep, *dr.src, dr.signals, dr.systems, p0, DdOptions{});
  ASSERT_FALSE(dop.empty());
  const Eigen::Vector3d v0 = v + Eigen::Vector3d(0.4, -0.3, 0.2);
  const double drift = 0.7;
  for (const RangeRateRow& row : dop) {
    Eigen::RowVector3d d_v, d_p;
    double d_drift = 0.0;
    doppler_residual(row, p0, v0, drift, &d_v, &d_drift, &d_p);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(k);
      const double nv = (doppler_residual(row, p0, v0 + e * 1e-3, drift) - doppler_residual(row, p0, v0 - e * 1e-3, drift)) / 2e-3;
      const double np = (doppler_residual(row, p0 + e * 1.0, v0, drift) - doppler_residual(row, p0 - e * 1.0, v0, drift)) / 2.0;
      EXPECT_NEAR(d_v(k), nv, 1e-9) << row.sat.str();
      EXPECT_NEAR(d_p(k), np, 1e-9) << row.sat.str();
    }
    EXPECT_NEAR(d_drift, (doppler_residual(row, p0, v0, drift + 0.1) - doppler_residual(row, p0, v0, drift - 0.1)) / 0.2, 1e-9);
  }
}

TEST(DoubleDifference, SatelliteMissingAtBaseIsLeftOut) {
  const Drive& dr = drive();
  const Sample smp(dr, 10);
  ASSERT_TRUE(smp.ok);
  const ObsEpoch& ep = smp.rover;
  const ObsEpoch* b = smp.base;
  const Eigen::Vector3d p = smp.p;
  const DdEpoch full = build_double_differences(ep, *b, *dr.src, dr.signals, dr.systems, dr.p_base, p, sim_options());
  ASSERT_FALSE(full.groups.empty());
  const DdGroup& g0 = full.groups.front();
  ASSERT_GE(g0.rows(), 3);
  auto has = [](const DdEpoch& dd, const SatId& s) {
    for (const DdGroup& g : dd.groups) {
      if (g.ref.sat == s) return true;
      for (const DdSatellite& x : g.sats)
        if (x.sat == s) return true;
    }
    return false;
  };
  // A non-reference satellite missing at the base: one row less, counted.
  const SatId gone = g0.sats[1].sat;
  const ObsEpoch b1 = without(*b, gone);
  const DdEpoch d1 = build_double_differences(ep, b1, *dr.src, dr.signals, dr.systems, dr.p_base, p, sim_options());
  EXPECT_FALSE(has(d1, gone));
  EXPECT_EQ(d1.rows(), full.rows() - 1);
  EXPECT_EQ(d1.missing_at_base, 1);
  EXPECT_EQ(d1.groups.front().ref.sat, g0.ref.sat);
  // The reference missing at the base: the next highest becomes the reference, one row less.
  const ObsEpoch b2 = without(*b, g0.ref.sat);
  const DdEpoch d2 = build_double_differences(ep, b2, *dr.src, dr.signals, dr.systems, dr.p_base, p, sim_options());
  EXPECT_FALSE(has(d2, g0.ref.sat));
  EXPECT_EQ(d2.rows(), full.rows() - 1);
  ASSERT_EQ(d2.groups.front().system, g0.system);
  EXPECT_NE(d2.groups.front().ref.sat, g0.ref.sat);
  // The residuals at the truth stay within the noise with the new reference.
  Eigen::VectorXd w;
  dd_whitened_residuals(d2.groups.front(), p, &w);
  EXPECT_LT(w.cwiseAbs().maxCoeff(), 5.0);
  // The base's code of another attribute only (the rover's C1C, the base's C1W): not differenced.
  ObsEpoch b3 = *b;
  for (ObsSignal& s : b3.signals) s.code.attr = s.code.attr == 'C' ? 'W' : s.code.attr;
  const DdEpoch d3 = build_double_differences(ep, b3, *dr.src, dr.signals, {GnssSystem::GPS}, dr.p_base, p, sim_options());
  EXPECT_EQ(d3.rows(), 0);
  EXPECT_GT(d3.missing_at_base, 0);
}

TEST(DoubleDifference, BadInputGivesNoRowsOrAnError) {
  const Drive& dr = drive();
  const Sample smp(dr, 20);
  ASSERT_TRUE(smp.ok);
  const ObsEpoch& ep = smp.rover;
  const ObsEpoch* b = smp.base;
  const Eigen::Vector3d p = smp.p;
  const DdOptions opt = sim_options();
  const DdEpoch full = build_double_differences(ep, *b, *dr.src, dr.signals, dr.systems, dr.p_base, p, opt);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // A NaN code at the rover: that satellite is left out (as without a code: select_signals skips it), the
  // others stay finite.
  ObsEpoch bad = ep;
  const SatId s = full.groups.front().sats.front().sat;
  set_values(&bad, s, 'C', nan);
  const DdEpoch d1 = build_double_differences(bad, *b, *dr.src, dr.signals, dr.systems, dr.p_base, p, opt);
  EXPECT_EQ(d1.rows(), full.rows() - 1);
  EXPECT_EQ(d1.no_code, full.no_code + 1);
  for (const DdGroup& g : d1.groups) EXPECT_TRUE(g.z_m.allFinite() && g.sqrt_info.allFinite());
  // Every code NaN: no rows.
  ObsEpoch all_nan = ep;
  for (ObsSignal& x : all_nan.signals)
    if (x.code.type == 'C') x.value = nan;
  EXPECT_EQ(build_double_differences(all_nan, *b, *dr.src, dr.signals, dr.systems, dr.p_base, p, opt).rows(), 0);
  // A base epoch of another time: no rows and a note naming both epochs.
  const DdEpoch d2 = build_double_differences(dr.rover[21], *b, *dr.src, dr.signals, dr.systems, dr.p_base, p, opt);
  EXPECT_EQ(d2.rows(), 0);
  ASSERT_EQ(d2.notes.size(), 1u);
  EXPECT_NE(d2.notes[0].find("1.000000 s apart"), std::string::npos) << d2.notes[0];
  // An event record, a NaN approximate position: no rows, a note.
  ObsEpoch ev = ep;
  ev.flag = 3;
  EXPECT_EQ(build_double_differences(ev, *b, *dr.src, dr.signals, dr.systems, dr.p_base, p, opt).rows(), 0);
  const DdEpoch d3 = build_double_differences(ep, *b, *dr.src, dr.signals, dr.systems, dr.p_base, Eigen::Vector3d::Constant(nan), opt);
  EXPECT_EQ(d3.rows(), 0);
  EXPECT_EQ(d3.notes.size(), 1u);
  EXPECT_TRUE(doppler_rows(ep, *dr.src, dr.signals, dr.systems, Eigen::Vector3d::Constant(nan), opt).empty());
  // A base position that is not one: an Error (configuration).
  EXPECT_THROW(build_double_differences(ep, *b, *dr.src, dr.signals, dr.systems, Eigen::Vector3d::Constant(nan), p, opt), Error);
  EXPECT_THROW(build_double_differences(ep, *b, *dr.src, dr.signals, dr.systems, Eigen::Vector3d::Zero(), p, opt), Error);
  // A NaN Doppler: that satellite has no row.
  ObsEpoch nd = ep;
  set_values(&nd, s, 'D', nan);
  RangeRateRowCounts c;
  const size_t n_all = doppler_rows(ep, *dr.src, dr.signals, dr.systems, p, opt).size();
  EXPECT_EQ(doppler_rows(nd, *dr.src, dr.signals, dr.systems, p, opt, &c).size(), n_all - 1);
  EXPECT_EQ(c.not_finite, 1);
}

TEST(BaseObsBuffer, PairsRoverEpochsWithTheBaseEpochOfTheSameTime) {
  const Drive& dr = drive();
  BaseObsBuffer base(dr.d.base_obs);
  const GpsTime t0 = dr.rover.front().time;
  // Between two base epochs: none; base epochs passed over are counted; the same time twice: the same epoch.
  EXPECT_EQ(base.at(t0 + 0.5), nullptr);
  const ObsEpoch* b5 = base.at(t0 + 5.0);
  ASSERT_NE(b5, nullptr);
  EXPECT_NEAR(b5->time - (t0 + 5.0), 0.0, 1e-9);
  EXPECT_EQ(base.at(t0 + 5.0), b5);
  EXPECT_EQ(base.epochs_unused(), 5);  // t0 .. t0 + 4
  // Within the tolerance: found; back in time: none.
  EXPECT_NE(base.at(t0 + 6.004), nullptr);
  EXPECT_EQ(base.at(t0 + 3.0), nullptr);
  // Past the end: none.
  EXPECT_EQ(base.at(t0 + 1000.0), nullptr);
  EXPECT_EQ(base.epochs_missing(), 3);
  EXPECT_EQ(base.epochs_read(), 121);
  EXPECT_THROW(BaseObsBuffer(dr.d.base_obs, 0.0), Error);
  EXPECT_THROW(BaseObsBuffer("/nonexistent/base.obs"), Error);
}

TEST(BaseObsBuffer, RepeatedAndBackwardBaseEpochsAreSkippedWithAWarning) {
  const fs::path dir = test::temp_dir("dd_base_dup");
  // The first epochs of the simulated base file with the second epoch repeated (lines copied).
  const std::string text = test::read_file(drive().d.base_obs);
  const size_t e1 = text.find("\n> ") + 1, e2 = text.find("\n> ", e1) + 1, e3 = text.find("\n> ", e2) + 1, e4 = text.find("\n> ", e3) + 1;
  const std::string cut = text.substr(0, e3) + text.substr(e2, e3 - e2) + text.substr(e1, e2 - e1) + text.substr(e3, e4 - e3);
  const std::string path = test::write_file(dir / "base.obs", cut);
  BaseObsBuffer base(path);
  const GpsTime t0 = drive().rover.front().time;
  EXPECT_NE(base.at(t0), nullptr);
  EXPECT_NE(base.at(t0 + 1.0), nullptr);
  EXPECT_NE(base.at(t0 + 2.0), nullptr);
  EXPECT_EQ(base.epochs_read(), 3);
  EXPECT_TRUE(test::any_contains(base.warnings(), "repeats the previous one")) << test::join_lines(base.warnings());
  EXPECT_TRUE(test::any_contains(base.warnings(), "goes back in time")) << test::join_lines(base.warnings());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gilnav
