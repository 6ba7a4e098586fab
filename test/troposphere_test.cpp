// Troposphere: Saastamoinen zenith delays, GMF/NMF mapping functions, gradient partials.
#include <gtest/gtest.h>

#include <cmath>

#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/troposphere.hpp"

using namespace gilnav;

TEST(Troposphere, StandardAtmosphereSeaLevel) {
  const Meteo m = standard_atmosphere(0.0, 0.5);
  EXPECT_DOUBLE_EQ(m.p_hpa, 1013.25);
  EXPECT_DOUBLE_EQ(m.t_k, 288.15);
  // Hand: e = 6.108 * 0.5 * exp((17.15 * 288.15 - 4684) / (288.15 - 38.45)) = 8.5744 hPa.
  EXPECT_NEAR(m.e_hpa, 8.5744, 1e-4);
  // 1000 m: 1013.25 (1 - 0.022557)^5.2568 = 898.73 hPa.
  EXPECT_NEAR(standard_atmosphere(1000.0).p_hpa, 898.730, 1e-3);
}

TEST(Troposphere, SaastamoinenZenithDelays) {
  // Hand: 0.0022768 * 1013.25 = 2.30697 m at 45 deg (cos 2 phi = 0), /(1 - 0.00266) at the equator.
  EXPECT_NEAR(saastamoinen_zhd_m(1013.25, 45.0 * kDegToRad, 0.0), 2.306968, 1e-6);
  EXPECT_NEAR(saastamoinen_zhd_m(1013.25, 0.0, 0.0), 2.313121, 1e-6);
  // Wet: 0.002277 (1255 / 288.15 + 0.05) * 8.5744 = 0.08601 m.
  EXPECT_NEAR(saastamoinen_zwd_m(288.15, 8.5744), 0.086010, 1e-6);
  const ZenithDelays z0 = a_priori_zenith_delays(45.0 * kDegToRad, 0.0);
  EXPECT_NEAR(z0.zhd_m, 2.30697, 1e-5);
  EXPECT_NEAR(z0.zwd_m, 0.08601, 1e-5);
  // 1000 m: 2.0468 m (hand, p = 898.73 hPa, height term 0.00028).
  EXPECT_NEAR(a_priori_zenith_delays(45.0 * kDegToRad, 1000.0).zhd_m, 2.046802, 1e-5);
}

TEST(Troposphere, MopsUnb3ZenithDelays) {
  // 45 N, day 28 (season cos = 1), sea level: P = 1015.75 + 2.25 = 1018.0 hPa, T = 272.15 K,
  // e = 4.42 hPa, beta = 5.26e-3 K/m, lambda = 2.11. Hand:
  //   ZHD = 1e-6 * 77.604 * 287.054 * 1018 / 9.784 = 2.31781 m
  //   ZWD = 1e-6 * 382000 * 287.054 / (9.784 * 3.11 - 5.26e-3 * 287.054) * 4.42 / 272.15 = 0.061584 m
  const ZenithDelays z = mops_zenith_delays(45.0 * kDegToRad, 0.0, 28.0);
  EXPECT_NEAR(z.zhd_m, 1e-6 * 77.604 * 287.054 * 1018.0 / 9.784, 1e-9);
  EXPECT_NEAR(z.zhd_m, 2.31781, 1e-5);
  EXPECT_NEAR(z.zwd_m, 0.061584, 1e-5);
  // Southern hemisphere half a year later is the same climate.
  const ZenithDelays zs = mops_zenith_delays(-45.0 * kDegToRad, 0.0, 211.0);
  EXPECT_NEAR(zs.zhd_m, z.zhd_m, 1e-12);
  // Tropics: wetter (ZWD ~0.2-0.3 m); 2 km up: ZHD ~ 20 % smaller.
  EXPECT_GT(mops_zenith_delays(0.1, 0.0, 100.0).zwd_m, 0.2);
  const double ratio = mops_zenith_delays(0.8, 2000.0, 180.0).zhd_m / mops_zenith_delays(0.8, 0.0, 180.0).zhd_m;
  EXPECT_NEAR(ratio, 0.79, 0.02);
}

TEST(Troposphere, GmfIersTestCase) {
  // IERS Conventions 2010 software, routine GMF, test case (NRAO Green Bank, MJD 55055):
  // GMFH = 3.425245519339138678, GMFW = 3.449589116182419257.
  const MappingFunctions mf = gmf(55055.0, 0.6708665767, -1.393397187, 844.715, kPi / 2.0 - 1.278564131);
  EXPECT_NEAR(mf.hydrostatic, 3.425245519339138678, 1e-10);
  EXPECT_NEAR(mf.wet, 3.449589116182419257, 1e-10);
}

TEST(Troposphere, MappingAtZenithIsOne) {
  for (double lat_deg : {-70.0, -20.0, 0.0, 35.0, 80.0}) {
    const MappingFunctions g = gmf(58000.0, lat_deg * kDegToRad, 1.0, 0.0, kPi / 2.0);
    EXPECT_NEAR(g.hydrostatic, 1.0, 1e-12);
    EXPECT_NEAR(g.wet, 1.0, 1e-12);
    const MappingFunctions n = niell(58000.0, lat_deg * kDegToRad, 0.0, kPi / 2.0);
    EXPECT_NEAR(n.hydrostatic, 1.0, 1e-12);
    EXPECT_NEAR(n.wet, 1.0, 1e-12);
  }
  // With height the hydrostatic correction also vanishes at the zenith.
  EXPECT_NEAR(gmf(58000.0, 0.8, 0.2, 2000.0, kPi / 2.0).hydrostatic, 1.0, 1e-12);
}

TEST(Troposphere, NiellLowElevationHandComputed) {
  // NMF at 45 deg N, day 28 (season cos = 1), sea level, 5 deg elevation, from Niell (1996) table 3:
  // a = 1.2465397e-3 - 2.6523662e-5, b = 2.9288445e-3 - 3.0160779e-5, c = 63.721774e-3 - 4.3497037e-5
  // in the continued fraction: m_h = 10.151762; wet (a, b, c at 45 deg): m_w = 10.750884.
  const double mjd_day28 = 44239.0 + 27.0;  // 1980-01-28
  const MappingFunctions n = niell(mjd_day28, 45.0 * kDegToRad, 0.0, 5.0 * kDegToRad);
  EXPECT_NEAR(n.hydrostatic, 10.151762, 1e-6);
  EXPECT_NEAR(n.wet, 10.750884, 1e-6);
  // GMF was fitted to be close to NMF on average: within 1.5 % at 5 deg at the same place and date.
  const MappingFunctions g = gmf(mjd_day28, 45.0 * kDegToRad, 0.0, 0.0, 5.0 * kDegToRad);
  EXPECT_NEAR(g.hydrostatic / n.hydrostatic, 1.0, 0.015);
  EXPECT_NEAR(g.wet / n.wet, 1.0, 0.015);
  // At 10 deg both are ~5.5-5.6 (1/sin 10 = 5.76).
  const MappingFunctions g10 = gmf(58000.0, 45.0 * kDegToRad, 0.0, 0.0, 10.0 * kDegToRad);
  EXPECT_GT(g10.hydrostatic, 5.4);
  EXPECT_LT(g10.hydrostatic, 5.7);
}

TEST(Troposphere, MappingMonotonicInElevation) {
  double prev_h = 1e9;
  double prev_w = 1e9;
  for (double el_deg = 2.0; el_deg <= 90.0; el_deg += 0.5) {
    const MappingFunctions g = gmf(59000.0, -33.0 * kDegToRad, 2.5, 500.0, el_deg * kDegToRad);
    EXPECT_LT(g.hydrostatic, prev_h) << el_deg;
    EXPECT_LT(g.wet, prev_w) << el_deg;
    EXPECT_LE(g.hydrostatic, 1.0 / std::sin(el_deg * kDegToRad) + 1e-12);  // flatter than 1/sin e
    prev_h = g.hydrostatic;
    prev_w = g.wet;
  }
}

TEST(Troposphere, GradientPartialsAndSlantDelay) {
  // Chen & Herring: m_g(10 deg) = 1 / (sin 10 tan 10 + 0.0032) = 29.5693.
  const GradientPartials gp = chen_herring_gradient_partials(10.0 * kDegToRad, 0.0);
  EXPECT_NEAR(gp.d_gn, 29.5693, 1e-4);
  EXPECT_NEAR(gp.d_ge, 0.0, 1e-12);
  const GradientPartials ge = chen_herring_gradient_partials(10.0 * kDegToRad, kPi / 2.0);
  EXPECT_NEAR(ge.d_ge, 29.5693, 1e-4);
  EXPECT_LT(std::fabs(chen_herring_gradient_partials(kPi / 2.0, 0.3).d_gn), 1e-12);

  const ZenithDelays z{2.3, 0.1};
  const MappingFunctions mf{3.0, 3.1};
  const SlantTropo s = slant_tropo_delay(z, mf, 20.0 * kDegToRad, 0.0, 0.001, 0.0);
  EXPECT_DOUBLE_EQ(s.d_zwd, 3.1);
  EXPECT_NEAR(s.delay_m, 3.0 * 2.3 + 3.1 * 0.1 + s.d_gradient.d_gn * 0.001, 1e-12);
  // The ZWD partial matches a finite difference.
  const ZenithDelays z2{2.3, 0.1 + 1e-3};
  EXPECT_NEAR((slant_tropo_delay(z2, mf, 0.35, 0.0).delay_m - slant_tropo_delay(z, mf, 0.35, 0.0).delay_m) / 1e-3,
              s.d_zwd, 1e-9);
}
