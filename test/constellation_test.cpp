// Synthetic constellations (sim/constellation): orbits, visibility, records, products.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/ephemeris.hpp"
#include "gilnav/gnss/geometry.hpp"
#include "gilnav/gnss/precise_clock.hpp"
#include "gilnav/gnss/precise_orbit.hpp"
#include "gilnav/io/product_writers.hpp"
#include "gilnav/io/rinex_clock.hpp"
#include "gilnav/io/rinex_nav.hpp"
#include "gilnav/io/rinex_nav_writer.hpp"
#include "gilnav/io/sp3.hpp"
#include "gilnav/sim/constellation.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

ConstellationOptions day_options() {
  ConstellationOptions o;
  o.start = gpst_from_calendar(CalendarTime{2026, 3, 10, 0, 0, 0.0});
  o.duration_s = 86400.0;
  o.seed = 7;
  return o;
}

Eigen::Vector3d inertial(const Eigen::Vector3d& p_ecef, double dt_s) {
  const double a = wgs84::kOmegaE * dt_s;  // rotate back to the ECEF axes of t0
  return Eigen::Vector3d(std::cos(a) * p_ecef.x() - std::sin(a) * p_ecef.y(),
                         std::sin(a) * p_ecef.x() + std::cos(a) * p_ecef.y(), p_ecef.z());
}

TEST(Constellation, SatelliteCountsAndPrns) {
  const SimConstellation c(day_options());
  int gps = 0, gal = 0, bds = 0;
  for (const SatId& s : c.satellites()) {
    gps += s.system == GnssSystem::GPS;
    gal += s.system == GnssSystem::Galileo;
    bds += s.system == GnssSystem::BeiDou;
  }
  EXPECT_EQ(gps, 30);
  EXPECT_EQ(gal, 24);
  EXPECT_EQ(bds, 30);  // 24 MEO + 3 IGSO + 3 GEO
  const KeplerEphemeris* geo = c.record(SatId{GnssSystem::BeiDou, 1}, c.options().start);
  ASSERT_NE(geo, nullptr);
  EXPECT_TRUE(geo->is_beidou_geo());
  EXPECT_FALSE(c.record(SatId{GnssSystem::BeiDou, 38}, c.options().start)->is_beidou_geo());
}

TEST(Constellation, GpsOrbitRadiusAndPeriod) {
  const SimConstellation c(day_options());
  const GpsTime t0 = c.options().start;
  const double a = 26559.7e3;
  const double period = 2.0 * kPi * std::sqrt(a * a * a / kepler_gm(GnssSystem::GPS));
  EXPECT_NEAR(period, 43082.0, 5.0);  // half a sidereal day
  for (int prn : {1, 7, 13, 24}) {
    const SatId sat{GnssSystem::GPS, prn};
    for (double dt = 0; dt < 86400; dt += 1800) {
      const double r = c.true_state(sat, t0 + dt).p_ecef_m.norm();
      EXPECT_GT(r, a * (1 - 0.011));
      EXPECT_LT(r, a * (1 + 0.011));
    }
    for (double dt : {1000.0, 20000.0}) {
      const Eigen::Vector3d p1 = inertial(c.true_state(sat, t0 + dt).p_ecef_m, dt);
      const Eigen::Vector3d p2 = inertial(c.true_state(sat, t0 + dt + period).p_ecef_m, dt + period);
      EXPECT_LT((p1 - p2).norm(), 1.0) << sat.str();
    }
    // Velocity consistent with the position (central difference).
    const BroadcastState s = c.true_state(sat, t0 + 500.0);
    const Eigen::Vector3d vd =
        (c.true_state(sat, t0 + 500.5).p_ecef_m - c.true_state(sat, t0 + 499.5).p_ecef_m);
    EXPECT_LT((s.v_ecef_m_s - vd).norm(), 1e-3);
  }
}

TEST(Constellation, BeidouGeoAndIgso) {
  const SimConstellation c(day_options());
  const GpsTime t0 = c.options().start;
  const double lons[3] = {140.0, 80.0, 110.5};
  for (int k = 0; k < 3; ++k) {
    for (double dt = -3000; dt < 86400; dt += 3700) {
      const Geodetic g = geodetic_from_ecef(c.true_state(SatId{GnssSystem::BeiDou, 1 + k}, t0 + dt).p_ecef_m);
      EXPECT_NEAR(g.lat * kRadToDeg, 0.0, 1e-6);
      EXPECT_NEAR(g.lon * kRadToDeg, lons[k], 1e-5);
    }
  }
  // IGSO: figure eight centred on 118 E, latitudes up to +-55 deg.
  for (int prn = 38; prn <= 40; ++prn) {
    double max_lat = 0, min_lon = 1e9, max_lon = -1e9;
    for (double dt = 0; dt < 86400; dt += 600) {
      const Geodetic g = geodetic_from_ecef(c.true_state(SatId{GnssSystem::BeiDou, prn}, t0 + dt).p_ecef_m);
      max_lat = std::max(max_lat, std::fabs(g.lat) * kRadToDeg);
      min_lon = std::min(min_lon, g.lon * kRadToDeg);
      max_lon = std::max(max_lon, g.lon * kRadToDeg);
    }
    EXPECT_NEAR(max_lat, 55.0, 1.0);
    EXPECT_NEAR(0.5 * (min_lon + max_lon), 118.0, 1.0) << prn;
  }
}

TEST(Constellation, VisibleGpsAtMidLatitude) {
  const SimConstellation c(day_options());
  const Eigen::Vector3d p = ecef_from_geodetic(Geodetic{45.0 * kDegToRad, 10.0 * kDegToRad, 200.0});
  double sum = 0;
  int n = 0, min_vis = 100, max_vis = 0;
  for (double dt = 0; dt < 86400; dt += 600) {
    int vis = 0;
    for (const SatId& s : c.satellites()) {
      if (s.system != GnssSystem::GPS) continue;
      if (azimuth_elevation(p, c.true_state(s, c.options().start + dt).p_ecef_m).el_rad > 5.0 * kDegToRad) ++vis;
    }
    sum += vis;
    ++n;
    min_vis = std::min(min_vis, vis);
    max_vis = std::max(max_vis, vis);
  }
  const double mean = sum / n;
  std::printf("GPS satellites above 5 deg at 45 N 10 E over a day: mean %.2f, min %d, max %d\n", mean, min_vis,
              max_vis);
  EXPECT_GE(mean, 8.0);
  EXPECT_LE(mean, 12.0);
  EXPECT_GE(min_vis, 5);
  EXPECT_LE(max_vis, 14);
}

TEST(Constellation, RecordsAgreeAtBoundariesAndClocks) {
  const SimConstellation c(day_options());
  const GpsTime t0 = c.options().start;
  for (const SatId& sat : c.satellites()) {
    const KeplerEphemeris* r0 = c.record(sat, t0);
    const KeplerEphemeris* r1 = c.record(sat, t0 + 8000.0);
    ASSERT_NE(r0, r1);
    const GpsTime tm = t0 + 4000.0;
    EXPECT_LT((kepler_state(*r0, tm).p_ecef_m - kepler_state(*r1, tm).p_ecef_m).norm(), 1e-3) << sat.str();
    // Broadcast clock vs truth: the random-walk increment since toc (cm level).
    const BroadcastState b = kepler_state(*r0, t0 + 1800.0);
    EXPECT_LT(std::fabs(b.dt_sat_s - c.true_state(sat, t0 + 1800.0).dt_sat_s) * broadcast::kC, 0.3) << sat.str();
    if (sat.system == GnssSystem::BeiDou) {
      int w;
      double sow;
      bdt_from_gpst(r0->toe, &w, &sow);
      EXPECT_EQ(std::fmod(sow, 3600.0), 0.0);
    }
  }
  // Deterministic for a seed.
  const SimConstellation c2(day_options());
  EXPECT_EQ(c.true_clock_s(SatId{GnssSystem::GPS, 5}, t0 + 1234.5), c2.true_clock_s(SatId{GnssSystem::GPS, 5}, t0 + 1234.5));
}

TEST(Constellation, Sp3InterpolationMatchesKepler) {
  ConstellationOptions o = day_options();
  o.duration_s = 6 * 3600.0;
  const SimConstellation c(o);
  const Sp3Data sp3 = c.sp3(900.0);
  const PreciseOrbit orbit(sp3);
  double worst = 0;
  for (const SatId& sat : c.satellites()) {
    for (double dt = 0; dt <= o.duration_s; dt += 1237.0) {
      const GpsTime t = o.start + dt;
      const auto p = orbit.position_ecef_m(sat, t);
      ASSERT_TRUE(p.has_value()) << sat.str();
      const KeplerEphemeris* r = c.record(sat, t);
      worst = std::max(worst, (*p - kepler_state(*r, t).p_ecef_m).norm());
    }
  }
  EXPECT_LT(worst, 0.01);
}

TEST(Constellation, ProductsWriteAndReadBack) {
  namespace fs = std::filesystem;
  ConstellationOptions o = day_options();
  o.duration_s = 3 * 3600.0;
  const SimConstellation c(o);
  const fs::path dir = test::temp_dir("constellation");
  const std::string nav_path = (dir / "sim.nav").string(), sp3_path = (dir / "sim.sp3").string();
  const std::string clk_path = (dir / "sim.clk").string();
  write_rinex_nav(nav_path, c.nav_data());
  write_sp3(sp3_path, c.sp3());
  write_rinex_clock(clk_path, c.clock_data());

  const RinexNavData nav = read_rinex_nav(nav_path);
  EXPECT_TRUE(nav.warnings.empty());
  ASSERT_EQ(nav.kepler.size(), c.ephemerides().size());
  EXPECT_TRUE(nav.header.gps_klobuchar.valid);
  EphemerisStore store;
  store.add(nav);
  const RinexClockData clk = read_rinex_clock(clk_path);
  const PreciseOrbit orbit(read_sp3(sp3_path));
  const PreciseClock pclk(clk);
  for (const SatId& sat : c.satellites()) {
    const GpsTime t = o.start + 3000.0;
    const auto s = store.state(sat, t);
    ASSERT_TRUE(s.has_value()) << sat.str();
    const BroadcastState truth = c.true_state(sat, t);
    EXPECT_LT((s->p_ecef_m - truth.p_ecef_m).norm(), 1e-3) << sat.str();
    EXPECT_LT(std::fabs(s->dt_sat_s - truth.dt_sat_s) * broadcast::kC, 0.3) << sat.str();
    EXPECT_LT((*orbit.position_ecef_m(sat, t) - truth.p_ecef_m).norm(), 0.01) << sat.str();
    const auto cs = pclk.dt_s(sat, t);
    ASSERT_TRUE(cs.has_value()) << sat.str();
    EXPECT_LT(std::fabs(*cs - c.true_clock_s(sat, t)) * broadcast::kC, 1e-3) << sat.str();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gilnav
