// The Doppler velocity update of the INS EKF (doppler_updater.hpp).
//
// The row model's Jacobian against finite differences through box_plus; on simulated GPS + Galileo
// observations (broadcast orbits with errors of real size) of a vehicle on a 50 m circle at 10 m/s with
// a lever arm: one epoch corrects a 0.5 m/s velocity error, an outlier of +5 m/s on any one satellite
// is excluded without pulling the velocity, zero / NaN Dopplers and pseudoranges are skipped and
// counted, a prediction far outside its covariance rejects the epoch, GLONASS FDMA needs its channel,
// and the drift follows the receiver's over a run of epochs.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/filter/doppler_updater.hpp"
#include "gilnav/gnss/ephemeris.hpp"
#include "gilnav/gnss/signals.hpp"
#include "gilnav/sim/constellation.hpp"
#include "gilnav/sim/gnss_obs_sim.hpp"

namespace gilnav {
namespace {

constexpr double kOmegaEarth = 7.2921151467e-5;
const GpsTime kStart = GpsTime::from_week_tow(2200, 349200.0);
const Eigen::Vector3d kLever(0.5, -0.3, -1.2);  // IMU -> antenna, body FRD [m]
constexpr double kRadius = 50.0, kSpeed = 10.0;  // circle [m], speed [m/s]
const Geodetic kCentre{30.53 * kDegToRad, 114.36 * kDegToRad, 25.0};

// The vehicle: IMU on a circle in the local level plane of kCentre, heading along the track.
struct Truth {
  NavState nav;
  Eigen::Vector3d w_ib_b;
};
Truth truth_at(const GpsTime& t) {
  const double w = kSpeed / kRadius, th = w * (t - kStart);
  const Eigen::Matrix3d R_e_n = R_ned_ecef(kCentre.lat, kCentre.lon).transpose();
  Truth out;
  out.nav.t = t;
  out.nav.p_ecef = ecef_from_geodetic(kCentre) + R_e_n * Eigen::Vector3d(kRadius * std::cos(th), kRadius * std::sin(th), 0.0);
  out.nav.v_ecef = R_e_n * Eigen::Vector3d(-kSpeed * std::sin(th), kSpeed * std::cos(th), 0.0);
  out.nav.R_e_b = R_e_n * R_n_b_from_euler(Euler{0.0, 0.0, th + kPi / 2.0});
  out.nav.b_g = Eigen::Vector3d(2e-5, -1e-5, 3e-5);
  // The body turns at w about its down axis relative to ECEF; the gyro also sees the Earth rate.
  out.w_ib_b = Eigen::Vector3d(0.0, 0.0, w) + out.nav.R_e_b.transpose() * Eigen::Vector3d(0.0, 0.0, kOmegaEarth);
  return out;
}

const SimConstellation& constellation() {
  static const SimConstellation c([] {
    ConstellationOptions o;
    o.start = kStart;
    o.duration_s = 900.0;
    o.beidou = false;
    // Broadcast errors of real size (Montenbruck et al. 2015).
    o.broadcast_radial_sigma_m = 0.3;
    o.broadcast_along_sigma_m = 1.0;
    o.broadcast_cross_sigma_m = 0.6;
    o.broadcast_clock_sigma_s = 1.5e-9;
    return o;
  }());
  return c;
}

GnssObsSimOptions sim_options() {
  GnssObsSimOptions so;
  so.start = kStart;
  so.duration_s = 300.0;
  so.systems = {GnssSystem::GPS, GnssSystem::Galileo};
  so.elevation_mask_deg = 10.0;
  so.seed = 5;
  return so;
}

// Simulated epochs of the antenna (cached: one simulation for every test).
const std::vector<SimEpoch>& sim_epochs() {
  static const std::vector<SimEpoch> e = simulate_gnss_obs(constellation(), sim_options(), [](const GpsTime& t) {
    const Truth tr = truth_at(t);
    return Eigen::Vector3d(tr.nav.p_ecef + tr.nav.R_e_b * kLever);
  });
  return e;
}

struct Broadcast {
  EphemerisStore store;
  BroadcastSatelliteSource source{store};
  Broadcast() {
    for (const auto& e : constellation().ephemerides()) store.add(e);
  }
};
const SatelliteSource& broadcast() {
  static const Broadcast b;
  return b.source;
}

constexpr double kTrueDrift = kSpeedOfLightMps * 5e-10;  // GnssObsSimOptions::rx_clock_drift_s_s [m/s]

// A filter state with the INS block (15) and a loose velocity.
EkfState ins_state(double vel_sigma) {
  EkfState s(40);
  Eigen::VectorXd sd(15);
  sd << Eigen::Vector3d::Constant(0.5 * kDegToRad), Eigen::Vector3d::Constant(vel_sigma), Eigen::Vector3d::Constant(0.5),
      Eigen::Vector3d::Constant(0.05), Eigen::Vector3d::Constant(1e-3);
  s.add_block({kBlockIns, 0}, 15, Eigen::MatrixXd(sd.cwiseAbs2().asDiagonal()));
  return s;
}

// The 0.5 m/s velocity error of the start (a direction with a vertical part).
const Eigen::Vector3d kVelError = 0.5 * Eigen::Vector3d(0.6, -0.48, 0.64);

struct EpochRun {
  DopplerEpochResult res;
  NavState nav;  // after the fold
  double drift = 0.0;
  Eigen::Matrix3d P_vel;
  std::map<std::string, int> rejections;
};

// One epoch from a start with the velocity error, folded.
EpochRun run_epoch(const ObsEpoch& ep, const Truth& tr, const DopplerUpdateOptions& opt, double vel_sigma = 5.0,
              const Eigen::Vector3d& v_err = kVelError) {
  EkfState state = ins_state(vel_sigma);
  NavState nav = tr.nav;
  nav.v_ecef += v_err;
  DopplerUpdater up(opt);
  EpochRun out;
  out.res = up.update(state, nav, 15, kLever, tr.w_ib_b, ep, broadcast(), SignalPriorities(), 1.0);
  box_plus(nav, state.dx().head(15));
  up.fold(state);
  state.clear_dx();
  out.nav = nav;
  out.drift = up.drift_m_s();
  out.P_vel = state.P().block<3, 3>(ins_idx::kVel, ins_idx::kVel);
  out.rejections = up.rejections();
  return out;
}

ObsSignal* doppler_of(ObsEpoch& ep, size_t sat_index) {
  const SatObs& so = ep.sats[sat_index];
  for (uint32_t i = so.first; i < so.first + so.count; ++i)
    if (ep.signals[i].code.type == 'D' && ep.signals[i].code.band == '1')
      return &ep.signals[i];
  return nullptr;
}

TEST(DopplerUpdater, RowJacobianMatchesFiniteDifferencesThroughBoxPlus) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  const SimEpoch& se = sim_epochs().at(40);
  ASSERT_FALSE(se.truth.empty());
  for (int trial = 0; trial < 10; ++trial) {
    Truth tr = truth_at(se.obs.time);
    NavState s = tr.nav;
    s.R_e_b = so3_exp(Eigen::Vector3d(g(rng), g(rng), g(rng))) * s.R_e_b;  // any attitude
    s.v_ecef += Eigen::Vector3d(g(rng), g(rng), g(rng)) * 5.0;
    const Eigen::Vector3d w_meas = Eigen::Vector3d(0.2 * g(rng), 0.2 * g(rng), 0.5 * g(rng)) + s.b_g;
    const double drift = 30.0 * g(rng);
    const auto st = broadcast().state(se.truth[static_cast<size_t>(trial) % se.truth.size()].sat, se.obs.time - 0.07);
    ASSERT_TRUE(st.has_value());
    const SatelliteState sat = *st;
    DopplerRow row;
    ASSERT_TRUE(doppler_row(sat, s, 15, kLever, w_meas - s.b_g, drift, &row));
    const auto f = [&](const NavState& x, double d) {
      DopplerRow r;
      EXPECT_TRUE(doppler_row(sat, x, 15, kLever, w_meas - x.b_g, d, &r));  // rate compensated with x's own bias
      return r.rdot_pred_m_s;
    };
    for (int k = 0; k < 15; ++k) {
      // Steps against the rounding of ECEF coordinates and range rates (~1 km/s), small against curvature.
      const double h = k < 3 ? 1e-4 : (k < 6 ? 1e-2 : (k < 9 ? 1.0 : 1e-4));
      Eigen::VectorXd dx = Eigen::VectorXd::Zero(15);
      dx(k) = h;
      NavState a = s, b = s;
      box_plus(a, dx);
      box_plus(b, -dx);
      const double num = (f(a, drift) - f(b, drift)) / (2.0 * h);
      EXPECT_NEAR(row.H_ins(k), num, 1e-7 + 1e-6 * std::abs(num)) << "column " << k << " trial " << trial;
    }
    EXPECT_NEAR(row.H_drift, (f(s, drift + 1.0) - f(s, drift - 1.0)) / 2.0, 1e-9);
    // The velocity columns are -u (plus ~1e-5 of Sagnac); the position columns are not zero (the line
    // of sight turning) and the accelerometer-bias columns are.
    EXPECT_NEAR(row.H_ins.segment<3>(ins_idx::kVel).norm(), 1.0, 1e-4);
    EXPECT_GT(row.H_ins.segment<3>(ins_idx::kPos).norm(), 1e-6);
    EXPECT_EQ(row.H_ins.segment<3>(ins_idx::kBa).norm(), 0.0);
  }
}

// Velocity covariance of a weighted least-squares velocity and drift from the rows of every satellite of
// the epoch at the truth (weights as the updater's "elevation" default).
Eigen::Matrix3d least_squares_velocity_cov(const SimEpoch& se, const Truth& tr, double sigma_zenith) {
  Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
  for (const auto& t : se.truth) {
    const auto st = broadcast().state(t.sat, se.obs.time - 0.07);
    DopplerRow row;
    if (!st || !doppler_row(*st, tr.nav, 15, kLever, tr.w_ib_b, 0.0, &row)) continue;
    Eigen::Vector4d h;
    h << row.H_ins.segment<3>(ins_idx::kVel).transpose(), 1.0;
    const double s = std::sin(row.el_rad);
    N += h * h.transpose() / (sigma_zenith * sigma_zenith * (1.0 + 1.0 / (s * s)));
  }
  return N.inverse().topLeftCorner<3, 3>();
}

TEST(DopplerUpdater, OneEpochCorrectsAVelocityError) {
  // Measured (seed 5, 10 epochs 20 s apart): 3D velocity error 0.005-0.034 m/s after one epoch, from
  // 0.5 m/s, with 17 satellites (sqrt of the trace of its covariance 0.32 m/s: the default's 0.1 m/s
  // zenith sigma is ten times the simulator's Doppler noise); the drift within 0.021 m/s of the
  // receiver's 0.150 m/s.
  double worst = 0.0, worst_drift = 0.0;
  for (size_t k = 20; k <= 200; k += 20) {
    const SimEpoch& se = sim_epochs().at(k);
    const Truth tr = truth_at(se.obs.time);
    DopplerUpdateOptions opt;
    const EpochRun r = run_epoch(se.obs, tr, opt);
    ASSERT_EQ(r.res.outcome, UpdateOutcome::Applied);
    EXPECT_EQ(r.res.rows, static_cast<int>(se.obs.sats.size()));
    EXPECT_EQ(r.res.applied, r.res.rows);
    EXPECT_EQ(r.res.outliers, 0);
    EXPECT_TRUE(r.res.drift_started);
    const double err = (r.nav.v_ecef - tr.nav.v_ecef).norm();
    worst = std::max(worst, err);
    worst_drift = std::max(worst_drift, std::abs(r.drift - kTrueDrift));
    // The velocity covariance came down from 5 m/s to that of a least-squares velocity and drift from the
    // same rows (the 5 m/s prior and the attitude columns change it by well under 1 %), and covers the error.
    const Eigen::Matrix3d C = least_squares_velocity_cov(se, tr, opt.range_rate_sigma_m_s);
    EXPECT_NEAR(std::sqrt(r.P_vel.trace()), std::sqrt(C.trace()), 0.02 * std::sqrt(C.trace())) << "epoch " << k;
    EXPECT_LT(err, 3.0 * std::sqrt(r.P_vel.trace()));
    std::printf("epoch %zu: %d rows, velocity error %.3f m/s (sigma %.3f), drift %.3f m/s, NIS %.2f / %d\n", k, r.res.rows, err,
                std::sqrt(r.P_vel.trace()), r.drift, r.res.nis, r.res.dof);
  }
  EXPECT_LT(worst, 0.045);
  EXPECT_LT(worst_drift, 0.03);
}

TEST(DopplerUpdater, OutlierOnAnySatelliteIsExcludedAndDoesNotPullTheVelocity) {
  const SimEpoch& se = sim_epochs().at(100);
  const Truth tr = truth_at(se.obs.time);
  const DopplerUpdateOptions opt;
  for (size_t j = 0; j < se.obs.sats.size(); ++j) {
    ObsEpoch bad = se.obs, without = se.obs;
    ObsSignal* d = doppler_of(bad, j);
    ASSERT_NE(d, nullptr);
    const double lambda = wavelength_m(carrier_frequency_hz_or_throw(se.obs.sats[j].sat.system, d->code.band - '0'));
    d->value -= 5.0 / lambda;  // range rate -lambda D + 5 m/s
    doppler_of(without, j)->value = 0.0;
    const EpochRun r = run_epoch(bad, tr, opt);
    const EpochRun ref = run_epoch(without, tr, opt);  // the same epoch without that satellite's Doppler
    ASSERT_EQ(r.res.outcome, UpdateOutcome::Applied) << se.obs.sats[j].sat.str();
    EXPECT_EQ(r.res.outliers, 1) << se.obs.sats[j].sat.str();
    EXPECT_EQ(r.res.applied, r.res.rows - 1);
    EXPECT_EQ(r.rejections.at("doppler: outlier (data snooping)"), 1);
    // The kept rows are the others: the solution of the epoch without the outlier, up to the drift's
    // start (the median of the rows, with or without the outlier) pulling through its 10 m/s prior
    // (measured 3e-6 to 3.2e-5 m/s; the outlier taken in would move the velocity by ~0.3 m/s).
    EXPECT_LT((r.nav.v_ecef - ref.nav.v_ecef).norm(), 5e-5) << se.obs.sats[j].sat.str();
    EXPECT_LT((r.nav.v_ecef - tr.nav.v_ecef).norm(), 0.06) << se.obs.sats[j].sat.str();
  }
}

TEST(DopplerUpdater, ZeroAndNonFiniteValuesAreSkippedAndCounted) {
  const SimEpoch& se = sim_epochs().at(60);
  const Truth tr = truth_at(se.obs.time);
  const DopplerUpdateOptions opt;
  ObsEpoch ep = se.obs;
  ASSERT_GE(ep.sats.size(), 8u);
  doppler_of(ep, 0)->value = std::numeric_limits<double>::quiet_NaN();
  doppler_of(ep, 3)->value = 0.0;
  doppler_of(ep, 5)->value = std::numeric_limits<double>::infinity();
  for (uint32_t i = ep.sats[6].first; i < ep.sats[6].first + ep.sats[6].count; ++i)  // a NaN pseudorange
    if (ep.signals[i].code.type == 'C' && ep.signals[i].code.band == '1') ep.signals[i].value = std::numeric_limits<double>::quiet_NaN();
  const EpochRun r = run_epoch(ep, tr, opt);
  ASSERT_EQ(r.res.outcome, UpdateOutcome::Applied);
  EXPECT_EQ(r.res.bad_values, 3);
  EXPECT_EQ(r.res.skipped, 1);
  EXPECT_EQ(r.res.rows, static_cast<int>(ep.sats.size()) - 4);
  EXPECT_EQ(r.rejections.at("doppler: zero or non-finite Doppler"), 3);
  EXPECT_EQ(r.rejections.at("doppler: no first-band code"), 1);
  EXPECT_TRUE(r.nav.v_ecef.allFinite() && std::isfinite(r.drift) && r.P_vel.allFinite());
  EXPECT_LT((r.nav.v_ecef - tr.nav.v_ecef).norm(), 0.06);

  // A non-finite navigation state or rate: nothing changes.
  EkfState state = ins_state(5.0);
  const Eigen::MatrixXd P0 = state.P();
  NavState nav = tr.nav;
  nav.v_ecef.x() = std::numeric_limits<double>::quiet_NaN();
  DopplerUpdater up(opt);
  DopplerEpochResult res = up.update(state, nav, 15, kLever, tr.w_ib_b, se.obs, broadcast(), SignalPriorities(), 1.0);
  EXPECT_EQ(res.outcome, UpdateOutcome::RejectedNumerics);
  res = up.update(state, tr.nav, 15, kLever, Eigen::Vector3d::Constant(std::nan("")), se.obs, broadcast(), SignalPriorities(), 1.0);
  EXPECT_EQ(res.outcome, UpdateOutcome::RejectedNumerics);
  EXPECT_EQ(res.rows, 0);
  EXPECT_FALSE(state.has({kBlockClockDrift, 0}));
  EXPECT_TRUE(state.P() == P0);
  EXPECT_TRUE(state.dx().isZero(0.0));
  // An epoch without any Doppler: nothing applied, no drift block.
  ObsEpoch none = se.obs;
  for (size_t j = 0; j < none.sats.size(); ++j) doppler_of(none, j)->value = 0.0;
  res = up.update(state, tr.nav, 15, kLever, tr.w_ib_b, none, broadcast(), SignalPriorities(), 1.0);
  EXPECT_EQ(res.rows, 0);
  EXPECT_EQ(res.bad_values, static_cast<int>(none.sats.size()));
  EXPECT_NE(res.outcome, UpdateOutcome::Applied);
  EXPECT_FALSE(state.has({kBlockClockDrift, 0}));
}

TEST(DopplerUpdater, PredictionFarOutsideItsCovarianceRejectsTheEpoch) {
  // An INS velocity 3.4 m/s off that claims 2 cm/s: most rows fail (10 of 17), and taking the few that
  // pass would bend the state; the epoch is rejected and the state is as before. (Measured on this
  // epoch: at 2.2 m/s off only 6 of 17 fail and the other 11 are applied; at 1.1 m/s all pass the
  // w-test of the default 0.1 m/s zenith sigma.)
  const SimEpoch& se = sim_epochs().at(80);
  const Truth tr = truth_at(se.obs.time);
  EkfState state = ins_state(0.02);
  NavState nav = tr.nav;
  nav.v_ecef += 1.5 * Eigen::Vector3d(2.0, -1.0, 0.5);
  DopplerUpdater up{DopplerUpdateOptions()};
  const DopplerEpochResult r = up.update(state, nav, 15, kLever, tr.w_ib_b, se.obs, broadcast(), SignalPriorities(), 1.0);
  EXPECT_TRUE(r.epoch_rejected);
  EXPECT_EQ(r.outcome, UpdateOutcome::RejectedChiSquare);
  EXPECT_EQ(r.applied, 0);
  EXPECT_TRUE(state.dx().isZero(0.0));
  EXPECT_NEAR(state.P()(ins_idx::kVel, ins_idx::kVel), 0.02 * 0.02, 1e-15);
  EXPECT_EQ(up.rejections().at("doppler: epoch rejected (most rows failed)"), 1);
  // The drift block stays with its start (so that the next epoch does not start it again).
  ASSERT_TRUE(state.has({kBlockClockDrift, 0}));
  const int cd = state.column({kBlockClockDrift, 0});
  EXPECT_NEAR(state.P()(cd, cd), 100.0, 1e-9);
}

// A GLONASS satellite put on the geometry of a GPS one (same orbit), its G1 Doppler consistent with
// the epoch at FDMA channel k.
class AliasSource final : public SatelliteSource {
 public:
  AliasSource(const SatelliteSource& s, SatId glo, SatId gps) : s_(s), glo_(glo), gps_(gps) {}
  std::optional<SatelliteState> state(const SatId& sat, const GpsTime& t) const override { return s_.state(sat == glo_ ? gps_ : sat, t); }

 private:
  const SatelliteSource& s_;
  SatId glo_, gps_;
};

TEST(DopplerUpdater, GlonassNeedsItsFrequencyChannel) {
  const SimEpoch& se = sim_epochs().at(120);
  const Truth tr = truth_at(se.obs.time);
  ObsEpoch ep = se.obs;
  // The highest GPS satellite, copied as R05 at channel -3.
  size_t jg = 0;
  double best_el = -1.0;
  for (size_t j = 0; j < se.truth.size(); ++j)
    if (se.truth[j].sat.system == GnssSystem::GPS && se.truth[j].el_rad > best_el) best_el = se.truth[j].el_rad, jg = j;
  const SatId glo{GnssSystem::GLONASS, 5};
  const int k = -3;
  const double f_glo = carrier_frequency_hz_or_throw(GnssSystem::GLONASS, 1, k);
  const SatObs g = ep.sats[jg];
  SatObs r{glo, static_cast<uint32_t>(ep.signals.size()), 0};
  for (uint32_t i = g.first; i < g.first + g.count; ++i) {
    ObsSignal s = ep.signals[i];
    if (s.code.band != '1') continue;
    if (s.code.type == 'D') s.value *= f_glo / freq::kGpsL1Hz;  // the same range rate at the G1 wavelength
    s.code.attr = 'C';
    ep.signals.push_back(s);
    ++r.count;
  }
  ep.sats.push_back(r);
  std::sort(ep.sats.begin(), ep.sats.end(), [](const SatObs& a, const SatObs& b) { return a.sat < b.sat; });
  const AliasSource source(broadcast(), glo, se.truth[jg].sat);
  DopplerUpdateOptions opt;
  opt.systems = {GnssSystem::GPS, GnssSystem::GLONASS, GnssSystem::Galileo};
  const int n = static_cast<int>(se.obs.sats.size());
  for (bool with_channel : {false, true}) {
    EkfState state = ins_state(5.0);
    DopplerUpdater up(opt);
    if (with_channel) {
      RinexObsHeader h;
      h.glonass_frequency_channel[5] = k;
      h.has_glonass_fcn[5] = true;
      up.set_glonass_channels(h);
    }
    NavState nav = tr.nav;
    nav.v_ecef += kVelError;
    const DopplerEpochResult res = up.update(state, nav, 15, kLever, tr.w_ib_b, ep, source, SignalPriorities(), 1.0);
    ASSERT_EQ(res.outcome, UpdateOutcome::Applied);
    EXPECT_EQ(res.rows, with_channel ? n + 1 : n);
    EXPECT_EQ(res.outliers, 0);  // the right wavelength: consistent with the other rows
    EXPECT_EQ(up.rejections().count("doppler: GLONASS channel unknown"), with_channel ? 0u : 1u);
  }
}

TEST(DopplerUpdater, DriftFollowsTheReceiverOverARun) {
  // Sequential epochs, the INS at the truth with 0.1 m/s of velocity noise added between them: the drift
  // settles on the receiver's (measured: within 0.001 m/s after 30 epochs, mean NIS per dof 0.002: the
  // simulator's Doppler noise, 0.05 Hz, is 1 cm/s against the 0.1 m/s zenith sigma of the default).
  EkfState state = ins_state(1.0);
  DopplerUpdater up{DopplerUpdateOptions()};
  double nis = 0.0;
  int dof = 0;
  for (size_t k = 10; k < 40; ++k) {
    const SimEpoch& se = sim_epochs().at(k);
    const Truth tr = truth_at(se.obs.time);
    state.add_process_noise(ins_idx::kVel, 3, 0.01);
    const DopplerEpochResult r = up.update(state, tr.nav, 15, kLever, tr.w_ib_b, se.obs, broadcast(), SignalPriorities(), 1.0);
    ASSERT_EQ(r.outcome, UpdateOutcome::Applied);
    EXPECT_EQ(r.drift_started, k == 10);
    up.fold(state);
    state.clear_dx();
    nis += r.nis;
    dof += r.dof;
  }
  // The random walk also runs over an epoch without Doppler: 0.1^2 m^2/s^2 per s over 100 s.
  const int cd = state.column({kBlockClockDrift, 0});
  const double var = state.P()(cd, cd);
  ObsEpoch none = sim_epochs().at(40).obs;
  for (size_t j = 0; j < none.sats.size(); ++j) doppler_of(none, j)->value = 0.0;
  const Truth tr = truth_at(none.time);
  EXPECT_EQ(up.update(state, tr.nav, 15, kLever, tr.w_ib_b, none, broadcast(), SignalPriorities(), 100.0).rows, 0);
  EXPECT_NEAR(state.P()(cd, cd), var + 1.0, 1e-12);
  EXPECT_LT(std::abs(up.drift_m_s() - kTrueDrift), 0.005);
  std::printf("drift %.4f m/s (true %.4f), mean NIS per dof %.3f\n", up.drift_m_s(), kTrueDrift, nis / dof);
  EXPECT_LT(nis / dof, 0.01);
}

TEST(DopplerUpdater, OptionsAreKeys) {
  Config cfg = Config::from_string(
      "doppler:\n  enabled: true\n  systems: [G, R]\n  range_rate_sigma_m_s: 0.2\n  weighting: elevation_cn0\n"
      "  cn0_ref_dbhz: 40\n  cn0_scale_db: 20\n  gate_probability: 0.999\n  drift_initial_sigma_m_s: 50\n"
      "  drift_noise_m_s_per_sqrt_s: 0.5\n");
  DopplerUpdateOptions o;
  o.load(cfg);
  cfg.require_all_used();
  EXPECT_TRUE(o.enabled);
  EXPECT_EQ(o.systems, (std::vector<GnssSystem>{GnssSystem::GPS, GnssSystem::GLONASS}));
  EXPECT_EQ(o.range_rate_sigma_m_s, 0.2);
  EXPECT_EQ(o.weighting, "elevation_cn0");
  EXPECT_EQ(o.cn0_ref_dbhz, 40.0);
  EXPECT_EQ(o.cn0_scale_db, 20.0);
  EXPECT_EQ(o.gate_probability, 0.999);
  EXPECT_EQ(o.drift_initial_sigma_m_s, 50.0);
  EXPECT_EQ(o.drift_noise_m_s_per_sqrt_s, 0.5);
  for (const char* bad : {"doppler:\n  range_rate_sigma_m_s: 0\n", "doppler:\n  weighting: cn0\n", "doppler:\n  systems: [X]\n",
                          "doppler:\n  gate_probability: 1\n", "doppler:\n  drift_noise_m_s_per_sqrt_s: -1\n"}) {
    Config c = Config::from_string(bad);
    DopplerUpdateOptions d;
    EXPECT_THROW(d.load(c), ConfigError) << bad;
  }
}

}  // namespace
}  // namespace gilnav
