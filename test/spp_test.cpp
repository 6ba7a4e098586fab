// SPP solver on a synthetic constellation: exact pseudoranges from a fake satellite source, then
// biases, C/N0 and options on top.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>
#include <vector>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/filter/spp.hpp"
#include "gilnav/gnss/geometry.hpp"
#include "gilnav/gnss/satellite_source.hpp"
#include "gilnav/gnss/troposphere.hpp"

namespace gilnav {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

class FixedSource final : public SatelliteSource {
 public:
  std::map<int, Eigen::Vector3d> p;
  std::optional<SatelliteState> state(const SatId& sat, const GpsTime&) const override {
    auto it = p.find(sat.index());
    if (it == p.end()) return std::nullopt;
    SatelliteState s;
    s.p_ecef = it->second;
    return s;
  }
};

struct Scene {
  Geodetic g{45.0 * kDeg, 10.0 * kDeg, 120.0};
  Eigen::Vector3d p_true = ecef_from_geodetic(g);
  GpsTime t = GpsTime::from_week_tow(2100, 302400.0);
  FixedSource src;
  std::vector<SatId> sats;
  std::map<int, double> bias_m, cn0_dbhz;
  double clock_m = 1234.5;

  Scene() {
    // Azimuth / elevation pairs [deg] for GPS and Galileo.
    const double ae[][2] = {{0, 75}, {45, 30}, {100, 50}, {160, 20}, {210, 60}, {260, 35}, {310, 25}, {350, 45},
                            {20, 40}, {80, 25}, {140, 65}, {200, 30}, {280, 55}, {330, 20}};
    const Eigen::Matrix3d R = R_enu_ecef(g.lat, g.lon).transpose();  // ENU -> ECEF
    for (int i = 0; i < 14; ++i) {
      const double az = ae[i][0] * kDeg, el = ae[i][1] * kDeg;
      const Eigen::Vector3d u(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
      const SatId id{i < 8 ? GnssSystem::GPS : GnssSystem::Galileo, i < 8 ? i + 1 : i - 7};
      src.p[id.index()] = p_true + R * u * 21.0e6;
      sats.push_back(id);
    }
  }

  ObsEpoch epoch() const {
    ObsEpoch ep;
    ep.time = t;
    const ZenithDelays z = a_priori_zenith_delays(g.lat, g.h);
    for (const SatId& s : sats) {
      const Eigen::Vector3d& ps = src.p.at(s.index());
      const double el = azimuth_elevation(p_true, ps).el_rad;
      const MappingFunctions mf = niell(mjd_from_calendar(calendar_from_gpst(t)), g.lat, g.h, el);
      double pr = geometric_range_m(ps, p_true) + clock_m + z.zhd_m * mf.hydrostatic + z.zwd_m * mf.wet;
      if (bias_m.count(s.index())) pr += bias_m.at(s.index());
      SatObs so;
      so.sat = s;
      so.first = static_cast<uint32_t>(ep.signals.size());
      ObsSignal c;
      c.code = ObsCode("C1C");
      c.value = pr;
      ep.signals.push_back(c);
      ObsSignal sn;
      sn.code = ObsCode("S1C");
      sn.value = cn0_dbhz.count(s.index()) ? cn0_dbhz.at(s.index()) : 45.0;
      ep.signals.push_back(sn);
      so.count = 2;
      ep.sats.push_back(so);
    }
    return ep;
  }
};

// Options with no unmodelled-ionosphere variance (the scene has no Klobuchar coefficients and no
// ionospheric delay), so that the weights are the code weights alone.
SppOptions options() {
  SppOptions o;
  o.iono_unmodelled_sigma_m = 0.0;
  return o;
}

SppSolution solve(const Scene& sc, const SppOptions& opt) {
  const SppSolver solver(opt, SignalPriorities(), sc.src, KlobucharCoefficients());
  return solver.solve(sc.epoch());
}

bool excluded(const SppSolution& s, const SatId& id) {
  return std::find(s.excluded.begin(), s.excluded.end(), id) != s.excluded.end();
}

TEST(Spp, CleanDataGivesTheTruePositionAndPassesRaim) {
  Scene sc;
  SppOptions opt = options();
  for (const char* w : {"elevation", "cn0", "elevation_cn0"}) {
    opt.weighting = w;
    const SppSolution s = solve(sc, opt);
    ASSERT_TRUE(s.valid) << s.failure;
    EXPECT_LT((s.p_ecef - sc.p_true).norm(), 1e-3) << w;
    EXPECT_TRUE(s.raim_passed);
    EXPECT_TRUE(s.excluded.empty());
    EXPECT_EQ(s.num_used, 14);
    EXPECT_NEAR(s.clock_m[static_cast<size_t>(GnssSystem::GPS)], sc.clock_m, 1e-3);
  }
}

TEST(Spp, OneSatelliteWith50mBiasIsExcludedByEveryMethod) {
  Scene sc;
  const SatId bad{GnssSystem::GPS, 3};
  sc.bias_m[bad.index()] = 50.0;
  for (const char* m : {"trial", "normalized_residual", "positive_residual"}) {
    SppOptions opt = options();
    opt.raim_method = m;
    const SppSolution s = solve(sc, opt);
    ASSERT_TRUE(s.valid) << s.failure;
    EXPECT_TRUE(excluded(s, bad)) << m;
    EXPECT_EQ(s.excluded.size(), 1u) << m;
    EXPECT_TRUE(s.raim_passed) << m;
    EXPECT_LT((s.p_ecef - sc.p_true).norm(), 0.5) << m;
  }
}

TEST(Spp, TwoReflectedSignalsAreExcludedWhenTwoExclusionsAreAllowed) {
  Scene sc;
  const SatId a{GnssSystem::GPS, 2}, b{GnssSystem::Galileo, 4};
  sc.bias_m[a.index()] = 40.0;
  sc.bias_m[b.index()] = 65.0;
  SppOptions opt = options();
  opt.raim_method = "positive_residual";
  opt.max_exclusions = 2;
  const SppSolution s = solve(sc, opt);
  ASSERT_TRUE(s.valid) << s.failure;
  EXPECT_TRUE(excluded(s, a));
  EXPECT_TRUE(excluded(s, b));
  EXPECT_LT((s.p_ecef - sc.p_true).norm(), 0.5);
  // One exclusion is not enough: the test still fails, and the epoch is rejected only on request.
  opt.max_exclusions = 1;
  const SppSolution s1 = solve(sc, opt);
  EXPECT_TRUE(s1.valid);
  EXPECT_FALSE(s1.raim_passed);
  opt.reject_raim_failure = true;
  const SppSolution s2 = solve(sc, opt);
  EXPECT_FALSE(s2.valid);
  EXPECT_EQ(s2.failure, "chi-square test failed after FDE");
}

TEST(Spp, MinRedundancyStopsExclusion) {
  Scene sc;
  sc.bias_m[SatId{GnssSystem::GPS, 3}.index()] = 50.0;
  SppOptions opt = options();
  opt.min_redundancy = 8;  // 14 satellites, 5 unknowns: 9 degrees of freedom, an exclusion leaves 8
  EXPECT_EQ(solve(sc, opt).excluded.size(), 1u);
  opt.min_redundancy = 9;
  EXPECT_TRUE(solve(sc, opt).excluded.empty());
}

TEST(Spp, Cn0MaskAndWeighting) {
  Scene sc;
  const SatId weak{GnssSystem::GPS, 5};
  sc.cn0_dbhz[weak.index()] = 22.0;
  sc.bias_m[weak.index()] = 20.0;
  SppOptions opt = options();
  opt.raim_fde = false;
  opt.cn0_mask_dbhz = 25.0;
  SppSolution s = solve(sc, opt);
  ASSERT_TRUE(s.valid);
  EXPECT_EQ(s.num_used, 13);
  for (const auto& x : s.sats) {
    if (x.sat != weak) continue;
    EXPECT_STREQ(x.rejected, "cn0");
  }
  EXPECT_LT((s.p_ecef - sc.p_true).norm(), 1e-3);
  // Without the mask, C/N0 weighting shrinks the weak signal's pull on the solution.
  opt.cn0_mask_dbhz = 0.0;
  const double err_elev = (solve(sc, opt).p_ecef - sc.p_true).norm();
  opt.weighting = "cn0";
  s = solve(sc, opt);
  EXPECT_LT((s.p_ecef - sc.p_true).norm(), 0.5 * err_elev);
  for (const auto& x : s.sats) {
    if (x.sat != weak) continue;
    EXPECT_DOUBLE_EQ(x.cn0_dbhz, 22.0);
    EXPECT_GT(x.sigma_m, 3.0);  // 0.3 m * 10^(23/20) = 4.2 m
  }
}

TEST(Spp, UnitWeightSigmaLimitRejectsInconsistentEpochs) {
  Scene sc;
  sc.bias_m[SatId{GnssSystem::GPS, 3}.index()] = 50.0;
  SppOptions opt = options();
  opt.raim_fde = false;
  opt.max_unit_weight_sigma = 3.0;
  EXPECT_FALSE(solve(sc, opt).valid);
  opt.max_unit_weight_sigma = 0.0;
  EXPECT_TRUE(solve(sc, opt).valid);
}

// A damaged ephemeris (e.g. a mean anomaly of 0.0): the satellite's computed position is on its orbit
// sphere but far from where it is; here it is rotated by `deg` about an axis through the Earth's centre
// while the pseudoranges stay those of the true position.
SppSolution solve_with_wrong_orbits(const std::vector<int>& bad_sats, double deg, bool fde) {
  Scene sc;
  const ObsEpoch ep = sc.epoch();
  const Eigen::Matrix3d R(Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d(0.3, 0.5, 0.8).normalized()));
  for (int k : bad_sats) {
    const int i = sc.sats[static_cast<size_t>(k)].index();
    sc.src.p[i] = R * sc.src.p.at(i);
  }
  SppOptions opt = options();
  opt.raim_fde = fde;
  const SppSolver solver(opt, SignalPriorities(), sc.src, KlobucharCoefficients());
  SppSolution s = solver.solve(ep);
  s.p_ecef -= sc.p_true;  // the error
  return s;
}

// One wrong orbit held the iterate some 400-600 km below the surface, where the elevation mask and the
// troposphere were switched off and on at every step: "no convergence" for every rotation of 70-150
// deg, so FDE never ran. Now the first solve converges (biased) and RAIM excludes the satellite.
TEST(Spp, OneWrongOrbitIsExcludedAndNeverCostsTheEpoch) {
  for (double deg : {10.0, 50.0, 70.0, 90.0, 110.0, 130.0, 150.0, 170.0}) {
    const SppSolution biased = solve_with_wrong_orbits({2}, deg, false);
    ASSERT_TRUE(biased.valid) << deg << ": " << biased.failure;
    EXPECT_GT(biased.p_ecef.norm(), 5e4) << deg;
    const SppSolution s = solve_with_wrong_orbits({2}, deg, true);
    ASSERT_TRUE(s.valid) << deg << ": " << s.failure;
    ASSERT_EQ(s.excluded.size(), 1u) << deg;
    EXPECT_EQ(s.excluded[0], (SatId{GnssSystem::GPS, 3})) << deg;
    EXPECT_TRUE(s.raim_passed) << deg;
    EXPECT_LT(s.p_ecef.norm(), 1e-3) << deg;
  }
}

// Two wrong orbits in one epoch still keep the first solve from converging within its iterations
// for most rotations; the solutions without one satellite each are then tried, and RAIM removes the
// other.
TEST(Spp, TwoWrongOrbitsAreExcludedAfterAFailedFirstSolve) {
  int unconverged = 0;
  for (double deg : {50.0, 90.0, 130.0, 170.0}) {
    const SppSolution plain = solve_with_wrong_orbits({2, 9}, deg, false);
    if (!plain.valid) {
      ++unconverged;
      EXPECT_EQ(plain.failure, "no convergence") << deg;
    }
    const SppSolution s = solve_with_wrong_orbits({2, 9}, deg, true);
    ASSERT_TRUE(s.valid) << deg << ": " << s.failure;
    EXPECT_EQ(s.excluded.size(), 2u) << deg;
    EXPECT_LT(s.p_ecef.norm(), 1e-3) << deg;
  }
  EXPECT_EQ(unconverged, 4);
}

TEST(Spp, OptionsLoadAndRejectBadValues) {
  Config cfg = Config::from_string(
      "spp:\n  weighting: cn0\n  cn0_ref_dbhz: 42\n  cn0_scale_db: 8\n  cn0_mask_dbhz: 20\n"
      "  iono_unmodelled_sigma_m: 2\n  raim_method: positive_residual\n  min_redundancy: 3\n"
      "  max_unit_weight_sigma: 4\n  reject_raim_failure: true\n  iono_free_noise_factor: 2.6\n"
      "  troposphere_sigma_m: 0.2\n");
  SppOptions o;
  o.load(cfg);
  EXPECT_EQ(o.weighting, "cn0");
  EXPECT_DOUBLE_EQ(o.cn0_ref_dbhz, 42.0);
  EXPECT_DOUBLE_EQ(o.cn0_scale_db, 8.0);
  EXPECT_DOUBLE_EQ(o.cn0_mask_dbhz, 20.0);
  EXPECT_DOUBLE_EQ(o.iono_unmodelled_sigma_m, 2.0);
  EXPECT_EQ(o.raim_method, "positive_residual");
  EXPECT_EQ(o.min_redundancy, 3);
  EXPECT_DOUBLE_EQ(o.max_unit_weight_sigma, 4.0);
  EXPECT_TRUE(o.reject_raim_failure);
  EXPECT_DOUBLE_EQ(o.iono_free_noise_factor, 2.6);
  EXPECT_DOUBLE_EQ(o.troposphere_sigma_m, 0.2);
  Config bad = Config::from_string("spp:\n  raim_method: best\n");
  SppOptions o2;
  EXPECT_THROW(o2.load(bad), ConfigError);
  Config bad2 = Config::from_string("spp:\n  weighting: snr\n");
  EXPECT_THROW(o2.load(bad2), ConfigError);
}

}  // namespace
}  // namespace gilnav
