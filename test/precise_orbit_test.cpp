// SP3 interpolation: Neville scheme, synthetic orbit (accuracy, gaps, ends), real GRG orbits
// (sample reproduction, leave-one-out accuracy, velocity vs finite differences, midnight seam).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/precise_orbit.hpp"
#include "gilnav/io/sp3.hpp"

namespace gilnav {
namespace {

std::string products(const std::string& name) {
  return std::string(GILNAV_SHARED_DATA) + "/esbc-2020-177/products/" + name;
}
bool have_products() { return std::filesystem::exists(products("GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz")); }

GpsTime at(int y, int mo, int d, int h, int mi, double s) { return gpst_from_calendar(CalendarTime{y, mo, d, h, mi, s}); }

const SatId kG01{GnssSystem::GPS, 1};

// Circular orbit of GPS radius, inclined 55 deg, expressed in the rotating ECEF frame.
Eigen::Vector3d synthetic_ecef(double t_s) {
  const double r = 26560e3, n = std::sqrt(wgs84::kGM / (r * r * r)), inc = 55.0 * kDegToRad;
  const double u = n * t_s;
  const Eigen::Vector3d p_eci(r * std::cos(u), r * std::sin(u) * std::cos(inc), r * std::sin(u) * std::sin(inc));
  const double th = wgs84::kOmegaE * t_s;
  return Eigen::Vector3d(std::cos(th) * p_eci.x() + std::sin(th) * p_eci.y(),
                         -std::sin(th) * p_eci.x() + std::cos(th) * p_eci.y(), p_eci.z());
}

Sp3Data synthetic_sp3(const GpsTime& t0, int n, const std::vector<int>& drop = {}) {
  Sp3Data d;
  d.header.interval_s = 900.0;
  d.files = {"synthetic"};
  for (int i = 0; i < n; ++i) {
    if (std::find(drop.begin(), drop.end(), i) != drop.end()) continue;
    Sp3Sample s;
    s.t = t0 + 900.0 * i;
    s.p_ecef_m = synthetic_ecef(900.0 * i);
    s.clock_s = 1e-4 + 1e-9 * i;
    d.samples[kG01].push_back(s);
  }
  return d;
}

TEST(PreciseOrbitNeville, ExactForPolynomialsWithDerivative) {
  double x[5] = {-2, -1, 0, 1, 3};
  Eigen::Vector3d y[5];
  auto f = [](double t) { return Eigen::Vector3d(t * t * t - 2 * t, 4 * t * t * t * t, 1.0); };
  for (int i = 0; i < 5; ++i) y[i] = f(x[i]);
  Eigen::Vector3d v, dv;
  neville_interpolate(x, y, 5, 0.37, &v, &dv);
  EXPECT_NEAR((v - f(0.37)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(dv.x(), 3 * 0.37 * 0.37 - 2, 1e-12);
  EXPECT_NEAR(dv.y(), 16 * 0.37 * 0.37 * 0.37, 1e-12);
  EXPECT_NEAR(dv.z(), 0.0, 1e-12);
  neville_interpolate(x, y, 5, 1.0, &v, &dv);  // at a node
  EXPECT_NEAR((v - f(1.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(dv.x(), 1.0, 1e-12);
}

TEST(PreciseOrbit, SyntheticOrbitAccuracyGapsAndEnds) {
  const GpsTime t0 = at(2020, 6, 25, 0, 0, 0);
  const PreciseOrbit orb(synthetic_sp3(t0, 96, {40, 41, 42}));  // 45-min hole after sample 39
  double max_err = 0, max_verr = 0;
  for (double dt = 5 * 900 + 7.5; dt < 35 * 900; dt += 450) {
    const auto s = orb.state(kG01, t0 + dt);
    ASSERT_TRUE(s.has_value());
    max_err = std::max(max_err, (s->p_ecef_m - synthetic_ecef(dt)).norm());
    const Eigen::Vector3d v_fd = (synthetic_ecef(dt + 0.5) - synthetic_ecef(dt - 0.5));
    max_verr = std::max(max_verr, (s->v_ecef_mps - v_fd).norm());
  }
  EXPECT_LT(max_err, 1e-3);
  EXPECT_LT(max_verr, 1e-5);
  // Exact at a sample.
  EXPECT_NEAR((orb.position_ecef_m(kG01, t0 + 900.0 * 10).value() - synthetic_ecef(9000)).norm(), 0.0, 1e-6);
  // Inside the gap (39 -> 43, 60 min): unavailable in the middle, available within one interval of
  // either side (extrapolation from the run on that side).
  EXPECT_FALSE(orb.state(kG01, t0 + 900.0 * 41).has_value());
  EXPECT_TRUE(orb.state(kG01, t0 + 900.0 * 39 + 600).has_value());
  EXPECT_TRUE(orb.state(kG01, t0 + 900.0 * 43 - 600).has_value());
  // Ends: at most one interval beyond.
  EXPECT_TRUE(orb.state(kG01, t0 + 900.0 * 95 + 899).value().extrapolated);
  EXPECT_FALSE(orb.state(kG01, t0 + 900.0 * 95 - 1).value().extrapolated);
  EXPECT_TRUE(orb.state(kG01, t0 + 900.0 * 39 + 600).value().extrapolated);  // off the run's end at the gap
  EXPECT_FALSE(orb.state(kG01, t0 + 900.0 * 95 + 901).has_value());
  EXPECT_TRUE(orb.state(kG01, t0 - 900.0).has_value());
  EXPECT_FALSE(orb.state(kG01, t0 - 901.0).has_value());
  const double extrap_err = (orb.position_ecef_m(kG01, t0 + 900.0 * 96).value() - synthetic_ecef(900.0 * 96)).norm();
  EXPECT_LT(extrap_err, 0.2);  // ~0.1 m: extrapolation is much worse than interpolation
  std::printf("[ synthetic ] max interpolation error %.2e m, velocity %.2e m/s, 1-interval extrapolation %.2e m\n",
              max_err, max_verr, extrap_err);
  // Unknown satellite.
  EXPECT_FALSE(orb.state(SatId{GnssSystem::BeiDou, 1}, t0 + 1000.0).has_value());
  // SP3 clock: linear, exact at samples, unavailable in the gap.
  EXPECT_NEAR(orb.sp3_clock_s(kG01, t0 + 900.0 * 3).value(), 1e-4 + 3e-9, 1e-18);
  EXPECT_NEAR(orb.sp3_clock_s(kG01, t0 + 900.0 * 3 + 450).value(), 1e-4 + 3.5e-9, 1e-18);
  EXPECT_FALSE(orb.sp3_clock_s(kG01, t0 + 900.0 * 41).has_value());
}

TEST(PreciseOrbit, ShortRunIsUnavailable) {
  const GpsTime t0 = at(2020, 6, 25, 0, 0, 0);
  const PreciseOrbit orb(synthetic_sp3(t0, 30, {8, 18}));  // runs 0..7 (8 samples), 9..17 (9), 19..29 (11)
  EXPECT_FALSE(orb.state(kG01, t0 + 900.0 * 2).has_value());  // 8 < min_points 9
  EXPECT_TRUE(orb.state(kG01, t0 + 900.0 * 12 + 450).has_value());
  EXPECT_TRUE(orb.state(kG01, t0 + 900.0 * 24 + 450).has_value());
  // The 9-sample run is used whole (order 8): still at the mm level on the synthetic orbit.
  EXPECT_LT((orb.position_ecef_m(kG01, t0 + 900.0 * 13 + 450).value() - synthetic_ecef(900.0 * 13 + 450)).norm(), 5e-3);
}

class PreciseOrbitReal : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_products()) GTEST_SKIP() << "shared data absent: " << products("");
  }
  static Sp3Data joined() {
    return read_sp3(std::vector<std::string>{products("GRG0MGXFIN_20201760000_01D_15M_ORB.SP3.gz"),
                                             products("GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz")});
  }
};

TEST_F(PreciseOrbitReal, SampleEpochsReproducedAndSeamSmooth) {
  const Sp3Data sp3 = joined();
  const PreciseOrbit orb(sp3);
  for (const auto& [sat, v] : sp3.samples) {
    for (size_t i = 0; i < v.size(); i += 7) {
      const auto p = orb.position_ecef_m(sat, v[i].t);
      ASSERT_TRUE(p.has_value()) << sat.str();
      ASSERT_LT((*p - v[i].p_ecef_m).norm(), 1e-6) << sat.str() << " " << to_string(v[i].t);
    }
  }
  // 00:05 on day 177: joined files (window centred, both days) vs day 177 alone (window at the start
  // of the file). Both available; they agree to a few cm at most.
  const PreciseOrbit one(read_sp3(products("GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz")));
  const GpsTime t = at(2020, 6, 25, 0, 5, 0);
  double max_diff = 0;
  for (const SatId& sat : orb.satellites()) {
    const auto a = orb.state(sat, t), b = one.state(sat, t);
    ASSERT_TRUE(a && b) << sat.str();
    if (sat.system == GnssSystem::GPS) max_diff = std::max(max_diff, (a->p_ecef_m - b->p_ecef_m).norm());
  }
  std::printf("[ real ] 00:05 day 177, GPS: joined vs single-file interpolation differ by at most %.3f m\n", max_diff);
  EXPECT_LT(max_diff, 0.10);
  // Around 00:00 the window spans both files: available with the join, continuous through 00:00.
  const auto before = orb.state(kG01, at(2020, 6, 24, 23, 59, 59));
  const auto mid = orb.state(kG01, at(2020, 6, 25, 0, 0, 0));
  const auto after = orb.state(kG01, at(2020, 6, 25, 0, 0, 1));
  ASSERT_TRUE(before && mid && after);
  EXPECT_NEAR((after->p_ecef_m - before->p_ecef_m - 2.0 * mid->v_ecef_mps).norm(), 0.0, 1e-3);
  // Absent systems: clean "not available" and the missing list.
  const SatId c01{GnssSystem::BeiDou, 1}, j01{GnssSystem::QZSS, 1};
  EXPECT_FALSE(orb.state(c01, t).has_value());
  EXPECT_EQ(orb.missing({kG01, c01, j01}).size(), 2u);
  // End of day 177 (23:45 last sample): extrapolated up to 24:00, not beyond.
  EXPECT_TRUE(orb.state(kG01, at(2020, 6, 25, 23, 59, 59)).has_value());
  EXPECT_FALSE(orb.state(kG01, at(2020, 6, 26, 0, 0, 1)).has_value());
}

TEST_F(PreciseOrbitReal, LeaveOneOutAccuracy) {
  const Sp3Data sp3 = joined();
  PreciseOrbitOptions opt;
  opt.max_gap_factor = 2.5;  // the removed sample leaves a 30-min spacing that must be bridged
  struct Stat {
    double sum2 = 0, max = 0;
    int n = 0;
  } stat[4], gps_far;  // gps_far: GPS more than 1 h from the day seam (inter-day arc discontinuity)
  const GpsTime seam = at(2020, 6, 25, 0, 0, 0);
  for (const auto& [sat, v] : sp3.samples) {
    // E14 and E18 are on eccentric orbits (launch anomaly, e ~ 0.16): counted apart.
    const bool eccentric = sat.system == GnssSystem::Galileo && (sat.prn == 14 || sat.prn == 18);
    const int sys = sat.system == GnssSystem::GPS ? 0 : sat.system == GnssSystem::GLONASS ? 1 : eccentric ? 3 : 2;
    for (size_t k = 8; k + 9 <= v.size(); ++k) {  // every sample with 8 neighbours each side, both days
      Sp3Data cut;
      cut.header = sp3.header;
      cut.files = sp3.files;
      std::vector<Sp3Sample> w(v.begin() + (k - 8), v.begin() + (k + 9));
      w.erase(w.begin() + 8);
      if (w.back().t - w.front().t > 16 * 900.0 + 1) continue;  // data gap near k
      cut.samples[sat] = w;
      const auto p = PreciseOrbit(cut, opt).position_ecef_m(sat, v[k].t);
      ASSERT_TRUE(p.has_value());
      const double e = (*p - v[k].p_ecef_m).norm();
      stat[sys].sum2 += e * e;
      stat[sys].max = std::max(stat[sys].max, e);
      ++stat[sys].n;
      if (sys == 0 && std::abs(v[k].t - seam) > 3600.0) {
        gps_far.sum2 += e * e;
        gps_far.max = std::max(gps_far.max, e);
        ++gps_far.n;
      }
    }
  }
  const char* names[4] = {"GPS", "GLONASS", "Galileo", "Galileo E14/E18"};
  for (int s = 0; s < 4; ++s)
    std::printf("[ real ] leave-one-out %s: %d cases, RMS %.4f m, max %.4f m\n", names[s], stat[s].n,
                std::sqrt(stat[s].sum2 / std::max(stat[s].n, 1)), stat[s].max);
  std::printf("[ real ] leave-one-out GPS > 1 h from the day seam: %d cases, RMS %.4f m, max %.4f m\n", gps_far.n,
              std::sqrt(gps_far.sum2 / std::max(gps_far.n, 1)), gps_far.max);
  ASSERT_GT(stat[0].n, 100);
  EXPECT_LT(std::sqrt(gps_far.sum2 / gps_far.n), 0.003);
  EXPECT_LT(gps_far.max, 0.012);
  EXPECT_LT(std::sqrt(stat[0].sum2 / stat[0].n), 0.01);
  EXPECT_LT(stat[0].max, 0.03);
  EXPECT_LT(std::sqrt(stat[1].sum2 / stat[1].n), 0.01);
  EXPECT_LT(std::sqrt(stat[2].sum2 / stat[2].n), 0.02);
  EXPECT_LT(std::sqrt(stat[3].sum2 / stat[3].n), 0.10);
}

TEST_F(PreciseOrbitReal, VelocityMatchesFiniteDifference) {
  const PreciseOrbit orb(joined());
  double max_err = 0;
  for (const SatId& sat : orb.satellites()) {
    for (double dt = 0; dt < 86400; dt += 3607) {
      const GpsTime t = at(2020, 6, 25, 0, 0, 0) + dt;
      const auto s = orb.state(sat, t);
      const auto a = orb.position_ecef_m(sat, t - 0.5), b = orb.position_ecef_m(sat, t + 0.5);
      ASSERT_TRUE(s && a && b) << sat.str();
      max_err = std::max(max_err, (s->v_ecef_mps - (*b - *a)).norm());
      const double speed = s->v_ecef_mps.norm();
      ASSERT_GT(speed, 1000.0);
      ASSERT_LT(speed, 5000.0);
    }
  }
  std::printf("[ real ] velocity vs 1-s central difference: max %.2e m/s\n", max_err);
  EXPECT_LT(max_err, 1e-4);
}

}  // namespace
}  // namespace gilnav
