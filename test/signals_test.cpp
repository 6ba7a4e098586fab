// Carrier frequencies and dual-frequency combinations.
#include <gtest/gtest.h>

#include <cmath>

#include "gilnav/core/error.hpp"
#include "gilnav/gnss/signals.hpp"

using namespace gilnav;

TEST(Signals, CarrierFrequencies) {
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::GPS, 1), 1575.42e6);
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::GPS, 2), 1227.60e6);
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::GPS, 5), 1176.45e6);
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::Galileo, 1), 1575.42e6);
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::Galileo, 5), 1176.45e6);
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::Galileo, 7), 1207.14e6);
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::Galileo, 6), 1278.75e6);
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::BeiDou, 2), 1561.098e6);
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::BeiDou, 6), 1268.52e6);
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::BeiDou, 5), 1176.45e6);
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::QZSS, 6), 1278.75e6);
  EXPECT_FALSE(carrier_frequency_hz(GnssSystem::GPS, 7).has_value());
  EXPECT_FALSE(carrier_frequency_hz(GnssSystem::Unknown, 1).has_value());
  EXPECT_THROW(carrier_frequency_hz_or_throw(GnssSystem::Galileo, 2), Error);
  // GPS: all carriers are multiples of 10.23 MHz (154, 120, 115).
  EXPECT_NEAR(freq::kGpsL1Hz / 10.23e6, 154.0, 1e-12);
  EXPECT_NEAR(freq::kGpsL2Hz / 10.23e6, 120.0, 1e-12);
  EXPECT_NEAR(freq::kGpsL5Hz / 10.23e6, 115.0, 1e-12);
}

TEST(Signals, GlonassChannels) {
  // ICD: f1 = 1602 + k * 0.5625 MHz, f2 = 1246 + k * 0.4375 MHz.
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::GLONASS, 1, 0), 1602.0e6);
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::GLONASS, 1, -7), 1598.0625e6);
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::GLONASS, 1, 6), 1605.375e6);
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::GLONASS, 2, -7), 1242.9375e6);
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::GLONASS, 2, 6), 1248.625e6);
  EXPECT_DOUBLE_EQ(*carrier_frequency_hz(GnssSystem::GLONASS, 3, 5), 1202.025e6);  // CDMA: no channel
  EXPECT_FALSE(carrier_frequency_hz(GnssSystem::GLONASS, 1, 7).has_value());
  EXPECT_FALSE(carrier_frequency_hz(GnssSystem::GLONASS, 2, -8).has_value());
  // G1/G2 ratio is 9/7 for every channel.
  for (int k = -7; k <= 6; ++k) {
    EXPECT_NEAR(*carrier_frequency_hz(GnssSystem::GLONASS, 1, k) / *carrier_frequency_hz(GnssSystem::GLONASS, 2, k),
                9.0 / 7.0, 1e-14);
  }
}

TEST(Signals, IonoFreeCoefficientsGpsL1L2) {
  // 154^2 / (154^2 - 120^2) = 23716 / 9316 = 2.545728; c2 = -1.545728.
  const IonoFreeCoefficients c = iono_free_coefficients(freq::kGpsL1Hz, freq::kGpsL2Hz);
  EXPECT_NEAR(c.c1, 2.5457, 5e-5);
  EXPECT_NEAR(c.c2, -1.5457, 5e-5);
  EXPECT_NEAR(c.c1, 23716.0 / 9316.0, 1e-12);
  EXPECT_NEAR(c.c1 + c.c2, 1.0, 1e-14);
  // First-order ionosphere cancels: I2 = gamma I1.
  const double rho = 2.2e7;
  const double i1 = 5.0;
  const double gamma = iono_gamma(freq::kGpsL1Hz, freq::kGpsL2Hz);
  EXPECT_NEAR(gamma, (154.0 / 120.0) * (154.0 / 120.0), 1e-14);
  EXPECT_NEAR(iono_free_m(rho + i1, rho + gamma * i1, freq::kGpsL1Hz, freq::kGpsL2Hz), rho, 1e-7);
}

TEST(Signals, IonoFreeCoefficientsGalileoE1E5a) {
  // 154^2 / (154^2 - 115^2) = 23716 / 10491 = 2.260604.
  const IonoFreeCoefficients c = iono_free_coefficients(freq::kGalE1Hz, freq::kGalE5aHz);
  EXPECT_NEAR(c.c1, 23716.0 / 10491.0, 1e-12);
  EXPECT_NEAR(c.c2, -13225.0 / 10491.0, 1e-12);
  EXPECT_NEAR(wide_lane_wavelength_m(freq::kGalE1Hz, freq::kGalE5aHz), 0.751416, 1e-6);
}

TEST(Signals, WideNarrowLaneAndMelbourneWubbena) {
  const double f1 = freq::kGpsL1Hz;
  const double f2 = freq::kGpsL2Hz;
  const double lwl = wide_lane_wavelength_m(f1, f2);
  EXPECT_NEAR(lwl, 0.861918, 1e-6);  // c / 347.82 MHz
  EXPECT_NEAR(narrow_lane_wavelength_m(f1, f2), 0.106953, 1e-6);
  // Synthetic observations: geometry + ionosphere + integer ambiguities; MW = lambda_WL (N1 - N2).
  const double rho = 21234567.891;
  const double i1 = 3.7;
  const double gamma = iono_gamma(f1, f2);
  const double n1 = 12345678.0;
  const double n2 = 12345601.0;
  const double l1 = rho - i1 + wavelength_m(f1) * n1;
  const double l2 = rho - gamma * i1 + wavelength_m(f2) * n2;
  const double p1 = rho + i1;
  const double p2 = rho + gamma * i1;
  EXPECT_NEAR(melbourne_wubbena_m(l1, l2, p1, p2, f1, f2) / lwl, n1 - n2, 1e-6);
  // Geometry-free phase: (gamma - 1) I1 + lambda1 N1 - lambda2 N2 (code: -(gamma - 1) I1).
  EXPECT_NEAR(geometry_free_m(l1, l2), (gamma - 1.0) * i1 + wavelength_m(f1) * n1 - wavelength_m(f2) * n2, 1e-6);
}

TEST(Signals, IonoFreeAmbiguityDecomposition) {
  const double f1 = freq::kGpsL1Hz;
  const double f2 = freq::kGpsL2Hz;
  const IonoFreeAmbiguity w = iono_free_ambiguity_wavelengths(f1, f2);
  EXPECT_NEAR(w.narrow_lane_m, 0.106953, 1e-6);
  EXPECT_NEAR(w.wide_lane_factor_m, 0.377483, 1e-6);
  const IonoFreeCoefficients c = iono_free_coefficients(f1, f2);
  for (int n1 : {-7, 0, 3, 1000}) {
    for (int n2 : {-2, 0, 5, 990}) {
      const double b_if = c.c1 * wavelength_m(f1) * n1 + c.c2 * wavelength_m(f2) * n2;
      EXPECT_NEAR(b_if, w.narrow_lane_m * n1 + w.wide_lane_factor_m * (n1 - n2), 1e-9);
    }
  }
}
