// IMU preintegration in ECEF (include/gilnav/ins/preintegration.hpp): the prediction against mechanize() on
// the simulator's demo drive and a tumbling synthetic motion, the residual and its Jacobians against central
// differences through box_plus, the bias Jacobians against reintegration, the covariance against the EKF's
// Phi / Qd, and bad input.
#include "gilnav/ins/preintegration.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/ins/earth_model.hpp"
#include "gilnav/ins/ins_error_model.hpp"
#include "gilnav/ins/mechanization.hpp"
#include "gilnav/sim/trajectory_generator.hpp"
#include "ins_test_util.hpp"

namespace gilnav {
namespace {

using namespace ins_idx;
using Matrix15 = Eigen::Matrix<double, 15, 15>;
using Vector15 = Eigen::Matrix<double, 15, 1>;

const Eigen::Vector3d kBiasA(0.02, -0.03, 0.05);      // m/s^2
const Eigen::Vector3d kBiasG(1e-4, -2e-4, 1.5e-4);    // rad/s (20-40 deg/h)
constexpr double kRate = 200.0;

// Raw records: ideal increments plus the biases above; record 0 covers the interval before t = 0.
struct Motion {
  std::vector<ImuRecord> raw;
  std::vector<NavState> truth;  // the state at the end of each record (for the demo drive: the simulator's)
};

Motion with_biases(Motion m) {
  for (ImuRecord& r : m.raw) {
    r.dtheta_b += kBiasG * r.dt;
    r.dv_b += kBiasA * r.dt;
  }
  for (NavState& s : m.truth) {
    s.b_a = kBiasA;
    s.b_g = kBiasG;
  }
  return m;
}

// 60 s of the demo drive (start, right turn, lane change, stop) at 200 Hz.
const Motion& demo() {
  static const Motion m = [] {
    const TrajectoryGenerator traj{demo_trajectory_options()};
    Motion d;
    d.raw = test::ideal_records(traj, 0.0, 60.0, kRate);
    for (size_t k = 0; k < d.raw.size(); ++k) d.truth.push_back(test::nav_state_from_truth(traj.sample(static_cast<double>(k) / kRate)));
    return with_biases(d);
  }();
  return m;
}

// 2 s of a tumbling, accelerating motion (rates up to 1.2 rad/s about all axes, 2 m/s^2), made with
// mechanize() itself: the states are the mechanization of the records.
const Motion& tumbling() {
  static const Motion m = [] {
    Motion d;
    NavState s;
    s.t = GpsTime::from_week_tow(2200, 3600.0);
    s.p_ecef = ecef_from_geodetic({30.5 * kDegToRad, 114.3 * kDegToRad, 40.0});
    const Geodetic g = geodetic_from_ecef(s.p_ecef);
    const Eigen::Matrix3d R_e_n = R_ned_ecef(g.lat, g.lon).transpose();
    s.R_e_b = R_e_n * R_n_b_from_euler({0.1, -0.05, 0.8});
    s.v_ecef = R_e_n * Eigen::Vector3d(12.0, 9.0, 0.2);
    const double dt = 1.0 / kRate;
    ImuRecord prev;
    for (int k = 0; k <= 400; ++k) {
      const double t = k * dt - 0.5 * dt;  // mid-interval
      const Eigen::Vector3d w(0.6 * std::sin(2.0 * t), 0.4 * std::cos(3.0 * t), 0.9 + 0.3 * std::sin(t));
      const Eigen::Vector3d acc(2.0 * std::sin(1.5 * t), 1.5 * std::cos(2.0 * t), 0.5 * std::sin(3.0 * t));
      ImuRecord r;
      r.t = s.t + (k == 0 ? 0.0 : dt);
      r.dt = dt;
      r.dtheta_b = (w + s.R_e_b.transpose() * w_ie_ecef()) * dt;
      r.dv_b = (acc - s.R_e_b.transpose() * gravity_ecef(s.p_ecef)) * dt;
      if (k > 0) mechanize(s, prev, r);
      prev = r;
      d.raw.push_back(r);
      d.truth.push_back(s);
    }
    return with_biases(d);
  }();
  return m;
}

// Start of the n-record window around the fastest turn of the motion (the largest angular increment).
size_t busiest_start(const Motion& m, size_t n) {
  size_t best = 0;
  for (size_t k = 1; k < m.raw.size(); ++k)
    if (m.raw[k].dtheta_b.norm() > m.raw[best].dtheta_b.norm()) best = k;
  return std::min(best > n / 2 ? best - n / 2 : 0, m.raw.size() - 1 - n);
}

PreintegrationNoise mems_noise() { return PreintegrationNoise::from(InsNoise::mems()); }

// Mechanizes raw records k0+1..k1 from the state s (its biases), the record k0 as the previous interval.
// The position is mechanize()'s trapezoid summed as a displacement from the start: p_ecef itself takes
// each step's change rounded to its unit (~1e-9 m), 9e-8 m after 200 nearly equal steps.
NavState mechanize_window(NavState s, const std::vector<ImuRecord>& raw, size_t k0, size_t k1) {
  const Eigen::Vector3d p0 = s.p_ecef;
  Eigen::Vector3d moved = Eigen::Vector3d::Zero();
  ImuRecord prev = compensate(raw[k0], s);
  for (size_t k = k0 + 1; k <= k1; ++k) {
    const ImuRecord cur = compensate(raw[k], s);
    const Eigen::Vector3d v0 = s.v_ecef;
    mechanize(s, prev, cur);
    moved += 0.5 * cur.dt * (v0 + s.v_ecef);
    prev = cur;
  }
  s.p_ecef = p0 + moved;
  return s;
}

void preintegrate(ImuPreintegration& pre, const std::vector<ImuRecord>& raw, size_t k0, size_t k1, const Eigen::Vector3d& b_a0,
                  const Eigen::Vector3d& b_g0) {
  pre.reset(raw[k0].t, b_a0, b_g0, &raw[k0]);
  for (size_t k = k0 + 1; k <= k1; ++k) pre.integrate(raw[k]);
}

struct Agreement {
  double dp = 0.0, dv = 0.0, dth = 0.0;
  void add(const NavState& a, const NavState& b) {
    dp = std::max(dp, (a.p_ecef - b.p_ecef).norm());
    dv = std::max(dv, (a.v_ecef - b.v_ecef).norm());
    dth = std::max(dth, test::attitude_error(a.R_e_b, b.R_e_b));
  }
};

// Worst agreement of the prediction from the state at k0 with mechanize() over windows of n records.
Agreement windows(const Motion& m, size_t n, size_t stride, bool zero_linearisation_bias) {
  Agreement worst;
  ImuPreintegration pre(mems_noise());
  for (size_t k0 = 0; k0 + n < m.raw.size(); k0 += stride) {
    const NavState& s_i = m.truth[k0];
    const NavState ref = mechanize_window(s_i, m.raw, k0, k0 + n);
    preintegrate(pre, m.raw, k0, k0 + n, zero_linearisation_bias ? Eigen::Vector3d::Zero() : kBiasA,
                 zero_linearisation_bias ? Eigen::Vector3d::Zero() : kBiasG);
    const NavState pred = preintegration_predict(pre, s_i);
    EXPECT_EQ(pred.t, ref.t);
    worst.add(pred, ref);
  }
  return worst;
}

TEST(Preintegration, PredictionAgreesWithMechanization) {
  struct Case {
    const char* name;
    const Motion* m;
    size_t n, stride;
    double max_dp, max_dv, max_dth;
  };
  const Case cases[] = {
      {"demo drive, all 1 s windows", &demo(), 200, 200, 5e-9, 1e-10, 1e-14},
      {"demo drive, 0.1 s windows every 0.5 s", &demo(), 20, 100, 2e-9, 1.2e-11, 2e-15},
      {"tumbling, 1 s windows every 0.25 s", &tumbling(), 200, 50, 5e-9, 1e-10, 2e-15},
      {"tumbling, 0.1 s windows every 0.1 s", &tumbling(), 20, 20, 2e-9, 1.2e-11, 2e-15},
  };
  for (const Case& c : cases) {
    const Agreement a = windows(*c.m, c.n, c.stride, false);
    std::printf("prediction vs mechanize, %s: worst position %.2e m, velocity %.2e m/s, attitude %.2e rad\n", c.name, a.dp, a.dv,
                a.dth);
    EXPECT_LT(a.dp, c.max_dp) << c.name;
    EXPECT_LT(a.dv, c.max_dv) << c.name;
    EXPECT_LT(a.dth, c.max_dth) << c.name;
  }
}

// Linearised at zero bias, corrected to first order for the state's biases (20-40 deg/h, 2-5 mg).
TEST(Preintegration, PredictionWithFirstOrderBiasCorrection) {
  const Agreement d = windows(demo(), 200, 200, true);
  const Agreement t = windows(tumbling(), 200, 50, true);
  std::printf("prediction with biases corrected from zero, 1 s windows: demo drive %.2e m, %.2e m/s, %.2e rad; tumbling %.2e m, "
              "%.2e m/s, %.2e rad\n",
              d.dp, d.dv, d.dth, t.dp, t.dv, t.dth);
  EXPECT_LT(std::max(d.dp, t.dp), 1.3e-6);
  EXPECT_LT(std::max(d.dv, t.dv), 4.5e-6);
  EXPECT_LT(std::max(d.dth, t.dth), 6e-9);
}

TEST(Preintegration, ResidualIsZeroAtTheMechanizedTruthAndAtThePrediction) {
  double worst_truth = 0.0, worst_pred = 0.0;
  for (const Motion* m : {&demo(), &tumbling()}) {
    ImuPreintegration pre(mems_noise());
    for (size_t k0 = 0; k0 + 200 < m->raw.size(); k0 += 400) {
      const NavState& s_i = m->truth[k0];
      preintegrate(pre, m->raw, k0, k0 + 200, kBiasA, kBiasG);
      NavState s_j = mechanize_window(s_i, m->raw, k0, k0 + 200);
      s_j.b_a = pre.accel_bias_decay() * s_i.b_a;
      s_j.b_g = pre.gyro_bias_decay() * s_i.b_g;
      worst_truth = std::max(worst_truth, preintegration_residual(pre, s_i, s_j, nullptr, nullptr).cwiseAbs().maxCoeff());
      const NavState pred = preintegration_predict(pre, s_i);
      worst_pred = std::max(worst_pred, preintegration_residual(pre, s_i, pred, nullptr, nullptr).cwiseAbs().maxCoeff());
    }
  }
  std::printf("residual, largest entry: at the mechanized truth %.2e, at the prediction %.2e (SI units)\n", worst_truth, worst_pred);
  EXPECT_LT(worst_truth, 5e-9);
  EXPECT_LT(worst_pred, 2e-9);  // the rounding unit of an ECEF coordinate
}

// Central differences of the residual through box_plus, at a generic point (states perturbed from the
// truth, biases away from the linearisation point): worst of |J - N|_inf / |N|_inf over the columns.
TEST(Preintegration, JacobiansMatchCentralDifferences) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> nd(0.0, 1.0);
  auto rand3 = [&](double s) { return Eigen::Vector3d(s * nd(rng), s * nd(rng), s * nd(rng)); };
  const double steps[5] = {1e-4, 1e-3, 1e-2, 1e-3, 1e-5};  // rad, m/s, m, m/s^2, rad/s
  double worst_i = 0.0, worst_j = 0.0;
  for (const Motion* m : {&demo(), &tumbling()}) {
    for (size_t n : {size_t{200}, size_t{20}}) {
      const size_t k0 = busiest_start(*m, 200);
      ImuPreintegration pre(mems_noise());
      preintegrate(pre, m->raw, k0, k0 + n, kBiasA, kBiasG);
      NavState s_i = m->truth[k0];
      NavState s_j = mechanize_window(s_i, m->raw, k0, k0 + n);
      Vector15 dx_i, dx_j;
      dx_i << rand3(0.02), rand3(0.3), rand3(1.0), rand3(0.01), rand3(3e-4);
      dx_j << rand3(0.02), rand3(0.3), rand3(1.0), rand3(0.01), rand3(3e-4);
      box_plus(s_i, dx_i);
      box_plus(s_j, dx_j);
      Matrix15 J_i, J_j;
      const Vector15 r0 = preintegration_residual(pre, s_i, s_j, &J_i, &J_j);
      EXPECT_GT(r0.norm(), 1e-3);  // a generic point, not the zero
      for (int side = 0; side < 2; ++side) {
        for (int c = 0; c < 15; ++c) {
          const double h = steps[c / 3];
          Vector15 d = Vector15::Zero();
          d(c) = h;
          NavState a_i = s_i, a_j = s_j, b_i = s_i, b_j = s_j;
          box_plus(side == 0 ? a_i : a_j, d);
          box_plus(side == 0 ? b_i : b_j, Vector15(-d));
          const Vector15 num =
              (preintegration_residual(pre, a_i, a_j, nullptr, nullptr) - preintegration_residual(pre, b_i, b_j, nullptr, nullptr)) / (2 * h);
          const Vector15 ana = side == 0 ? Vector15(J_i.col(c)) : Vector15(J_j.col(c));
          const double rel = (ana - num).cwiseAbs().maxCoeff() / std::max(num.cwiseAbs().maxCoeff(), 1e-12);
          (side == 0 ? worst_i : worst_j) = std::max(side == 0 ? worst_i : worst_j, rel);
          EXPECT_LT(rel, 1e-7) << (side == 0 ? "J_i" : "J_j") << " column " << c << " window " << n;
        }
      }
    }
  }
  std::printf("residual Jacobians vs central differences: worst column error / column max: J_i %.2e, J_j %.2e\n", worst_i, worst_j);
}

double rotation_error(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) { return so3_log(a.transpose() * b).norm(); }

// dR, dV, dP, dM, dN corrected to first order against a reintegration with the new biases: the error is
// second order (a quarter for half the change) and a small part of the change itself.
TEST(Preintegration, BiasJacobiansMatchReintegration) {
  const Eigen::Vector3d dba(0.03, -0.02, 0.04), dbg(2e-4, -3e-4, 1e-4);  // 4 mg, 60 deg/h
  for (const Motion* m : {&demo(), &tumbling()}) {
    const size_t k0 = busiest_start(*m, 200);
    ImuPreintegration pre(mems_noise());
    preintegrate(pre, m->raw, k0, k0 + 200, kBiasA, kBiasG);
    ImuPreintegration same = pre;
    same.reintegrate(kBiasA, kBiasG);
    EXPECT_EQ(same.dV(), pre.dV());
    EXPECT_EQ(same.dR(), pre.dR());
    EXPECT_EQ(same.covariance(), pre.covariance());
    double err[2][5], change[5];
    for (int h = 0; h < 2; ++h) {
      const double s = h == 0 ? 1.0 : 0.5;
      const Eigen::Vector3d b_a = kBiasA + s * dba, b_g = kBiasG + s * dbg;
      ImuPreintegration re = pre;
      re.reintegrate(b_a, b_g);
      err[h][0] = rotation_error(pre.dR_corrected(b_g), re.dR());
      err[h][1] = (pre.dV_corrected(b_a, b_g) - re.dV()).norm();
      err[h][2] = (pre.dP_corrected(b_a, b_g) - re.dP()).norm();
      err[h][3] = (pre.dM_corrected(b_a, b_g) - re.dM()).norm();
      err[h][4] = (pre.dN_corrected(b_a, b_g) - re.dN()).norm();
      if (h == 0) {
        change[0] = rotation_error(pre.dR(), re.dR());
        change[1] = (pre.dV() - re.dV()).norm();
        change[2] = (pre.dP() - re.dP()).norm();
        change[3] = (pre.dM() - re.dM()).norm();
        change[4] = (pre.dN() - re.dN()).norm();
      }
    }
    const char* names[5] = {"dR", "dV", "dP", "dM", "dN"};
    for (int q = 0; q < 5; ++q) {
      const double ratio = err[0][q] / err[1][q];
      std::printf("%s bias correction (%s): change %.2e, first-order error %.2e, ratio to half the change %.2f\n", names[q],
                  m == &demo() ? "demo drive" : "tumbling", change[q], err[0][q], ratio);
      EXPECT_LT(err[0][q], 2e-3 * change[q]) << names[q];
      EXPECT_GT(ratio, 3.6) << names[q];
      EXPECT_LT(ratio, 4.4) << names[q];
    }
  }
}

// The covariance against the EKF's error model (exact to first order): Phi, Qd of ins_transition() over
// the same records from P = 0 at i, mapped into residual space with J_j (state i known exactly).
// Measure: max |C - C_ekf|_kl / sqrt(C_ekf_kk C_ekf_ll).
TEST(Preintegration, CovarianceMatchesTheEkfPropagation) {
  struct Case {
    const char* name;
    InsNoise noise;
  };
  InsNoise rw = InsNoise::mems();
  rw.gyro_bias_corr_time = 0.0;
  rw.accel_bias_corr_time = 0.0;
  rw.gyro_bias_rw = 5e-4;  // large, for the bias block to matter
  rw.accel_bias_rw = 5e-2;
  InsNoise gm = InsNoise::mems();
  gm.gyro_bias_corr_time = 20.0;
  gm.accel_bias_corr_time = 20.0;
  gm.gyro_bias_sigma = 1e-3;
  gm.accel_bias_sigma = 0.1;
  const Case cases[] = {{"MEMS (Gauss-Markov 1 h)", InsNoise::mems()}, {"Gauss-Markov 20 s", gm}, {"random walk", rw}};
  for (const Case& c : cases) {
    for (const Motion* m : {&demo(), &tumbling()}) {
      const size_t n = 200, k0 = busiest_start(*m, n);
      ImuPreintegration pre(PreintegrationNoise::from(c.noise));
      preintegrate(pre, m->raw, k0, k0 + n, kBiasA, kBiasG);
      InsOptions o;
      o.noise = c.noise;
      o.estimate_scale_factors = false;
      Eigen::MatrixXd P = Eigen::MatrixXd::Zero(15, 15);
      NavState s = m->truth[k0];
      ImuRecord prev = compensate(m->raw[k0], s);
      for (size_t k = k0 + 1; k <= k0 + n; ++k) {
        const ImuRecord cur = compensate(m->raw[k], s);
        InsMatrix Phi, Qd;
        ins_transition(s, mean_rate(cur), mean_specific_force(cur), cur.dt, o, Phi, Qd);
        P = Phi * P * Phi.transpose() + Qd;
        mechanize(s, prev, cur);
        prev = cur;
      }
      s.b_a = pre.accel_bias_decay() * kBiasA;
      s.b_g = pre.gyro_bias_decay() * kBiasG;
      Matrix15 J_j;
      preintegration_residual(pre, m->truth[k0], s, nullptr, &J_j);
      const Matrix15 C_ekf = J_j * P * J_j.transpose();
      const Matrix15& C = pre.covariance();
      double worst = 0.0, worst_diag = 0.0;
      for (int a = 0; a < 15; ++a) {
        worst_diag = std::max(worst_diag, std::abs(C(a, a) / C_ekf(a, a) - 1.0));
        for (int b = 0; b < 15; ++b) worst = std::max(worst, std::abs(C(a, b) - C_ekf(a, b)) / std::sqrt(C_ekf(a, a) * C_ekf(b, b)));
      }
      // The bias noise reaches the navigation states: the blocks are correlated.
      const double corr_v_ba = C(kVel, kBa) / std::sqrt(C(kVel, kVel) * C(kBa, kBa));
      std::printf("covariance vs EKF, %s, %s, 1 s: worst normalised difference %.2e, worst diagonal ratio - 1 %.2e "
                  "(corr(r_v,x, r_ba,x) %.3f)\n",
                  c.name, m == &demo() ? "demo drive" : "tumbling", worst, worst_diag, corr_v_ba);
      EXPECT_LT(worst, 3e-3) << c.name;
      EXPECT_LT(worst_diag, 4e-4) << c.name;
    }
  }
}

TEST(Preintegration, BadInputIsAnErrorAndChangesNothing) {
  const Motion& m = demo();
  EXPECT_THROW(ImuPreintegration(mems_noise(), 0), Error);
  PreintegrationNoise bad = mems_noise();
  bad.gyro_arw = -1.0;
  EXPECT_THROW(ImuPreintegration{bad}, Error);
  bad = mems_noise();
  bad.accel_bias_sigma = std::nan("");
  EXPECT_THROW(ImuPreintegration{bad}, Error);

  ImuPreintegration pre(mems_noise(), 5);
  EXPECT_THROW(pre.integrate(m.raw[1]), Error);  // before reset()
  EXPECT_THROW(preintegration_predict(pre, m.truth[0]), Error);
  EXPECT_THROW(preintegration_residual(pre, m.truth[0], m.truth[1], nullptr, nullptr), Error);
  EXPECT_THROW(pre.reset(m.raw[0].t, Eigen::Vector3d(std::nan(""), 0, 0), kBiasG), Error);
  EXPECT_THROW(pre.reset(m.raw[1].t, kBiasA, kBiasG, &m.raw[0]), Error);  // previous record does not end at t_i
  preintegrate(pre, m.raw, 0, 2, kBiasA, kBiasG);
  const ImuPreintegration before = pre;
  auto unchanged = [&] {
    EXPECT_EQ(pre.size(), before.size());
    EXPECT_EQ(pre.dt(), before.dt());
    EXPECT_EQ(pre.t_j(), before.t_j());
    EXPECT_EQ(pre.dV(), before.dV());
    EXPECT_EQ(pre.dP(), before.dP());
    EXPECT_EQ(pre.covariance(), before.covariance());
  };
  ImuRecord r = m.raw[3];
  r.t = r.t + 1e-3;  // gap of 1 ms
  EXPECT_THROW(pre.integrate(r), Error);
  unchanged();
  r = m.raw[3];
  r.t = r.t - 1e-3;  // overlap of 1 ms
  EXPECT_THROW(pre.integrate(r), Error);
  unchanged();
  r = m.raw[2];  // duplicate
  EXPECT_THROW(pre.integrate(r), Error);
  unchanged();
  r = m.raw[3];
  r.dtheta_b(1) = std::nan("");
  EXPECT_THROW(pre.integrate(r), Error);
  unchanged();
  r = m.raw[3];
  r.dv_b(0) = INFINITY;
  EXPECT_THROW(pre.integrate(r), Error);
  unchanged();
  for (double dt : {0.0, -0.005, std::nan("")}) {
    r = m.raw[3];
    r.dt = dt;
    EXPECT_THROW(pre.integrate(r), Error) << dt;
    unchanged();
  }
  EXPECT_THROW(pre.reintegrate(Eigen::Vector3d(INFINITY, 0, 0), kBiasG), Error);
  unchanged();
  // Within 1 us is contiguous.
  r = m.raw[3];
  r.t = r.t + 5e-7;
  EXPECT_NO_THROW(pre.integrate(r));
  EXPECT_EQ(pre.size(), 3u);
  // Capacity 5: two more fit, the sixth is an error.
  pre.integrate(m.raw[4]);
  pre.integrate(m.raw[5]);
  const ImuPreintegration full = pre;
  EXPECT_THROW(pre.integrate(m.raw[6]), Error);
  EXPECT_EQ(pre.size(), 5u);
  EXPECT_EQ(pre.dV(), full.dV());
  EXPECT_EQ(pre.t_j(), full.t_j());
}

}  // namespace
}  // namespace gilnav
