// Carrier frequencies per GNSS and band, and the dual-frequency linear combinations PPP uses
// (ionosphere-free, geometry-free, Melbourne-Wubbena, wide/narrow lane) with their wavelengths.
//
// Frequencies: IS-GPS-200 / IS-GPS-705 (GPS), GLONASS ICD 5.1 (FDMA G1/G2, CDMA G3), Galileo OS SIS
// ICD 2.0 (E1, E5a, E5b, E5, E6), BeiDou ICDs (B1I, B1C, B2a, B2I/B2b, B3I), IS-QZSS-PNT (L1, L2, L5,
// L6), NavIC ICD (L5, S). Bands are identified by the RINEX 3/4 frequency-band digit of the
// observation code (the "1" of "C1C").
#pragma once

#include <optional>

#include "gilnav/core/satellite.hpp"

namespace gilnav {

constexpr double kSpeedOfLightMps = 299792458.0;  // [m/s], exact (SI definition)

namespace freq {
constexpr double kGpsL1Hz = 1575.42e6;
constexpr double kGpsL2Hz = 1227.60e6;
constexpr double kGpsL5Hz = 1176.45e6;
constexpr double kGalE1Hz = 1575.42e6;
constexpr double kGalE5aHz = 1176.45e6;
constexpr double kGalE5bHz = 1207.14e6;
constexpr double kGalE5Hz = 1191.795e6;  // E5 AltBOC (a+b)
constexpr double kGalE6Hz = 1278.75e6;
constexpr double kBdsB1IHz = 1561.098e6;
constexpr double kBdsB1CHz = 1575.42e6;
constexpr double kBdsB2aHz = 1176.45e6;
constexpr double kBdsB2bHz = 1207.14e6;  // B2I (BDS-2) and B2b (BDS-3) share the carrier
constexpr double kBdsB2Hz = 1191.795e6;  // B2a+b
constexpr double kBdsB3IHz = 1268.52e6;
constexpr double kQzsL6Hz = 1278.75e6;
constexpr double kIrnSHz = 2492.028e6;
// GLONASS FDMA: f = base + k * step, channel k in [-7, +6] (ICD 5.1, 3.3.1.4).
constexpr double kGloG1BaseHz = 1602.0e6;
constexpr double kGloG1StepHz = 0.5625e6;
constexpr double kGloG2BaseHz = 1246.0e6;
constexpr double kGloG2StepHz = 0.4375e6;
constexpr double kGloG3Hz = 1202.025e6;   // CDMA
constexpr double kGloG1aHz = 1600.995e6;  // CDMA
constexpr double kGloG2aHz = 1248.06e6;   // CDMA
constexpr int kGloMinChannel = -7;
constexpr int kGloMaxChannel = 6;
}  // namespace freq

// Carrier frequency [Hz] of a system and RINEX band digit:
//   GPS 1 L1, 2 L2, 5 L5;  GLONASS 1 G1, 2 G2 (FDMA, need glonass_channel), 3 G3, 4 G1a, 6 G2a;
//   Galileo 1 E1, 5 E5a, 7 E5b, 8 E5, 6 E6;  BeiDou 2 B1I, 1 B1C, 5 B2a, 7 B2I/B2b, 8 B2a+b, 6 B3I;
//   QZSS 1 L1, 2 L2, 5 L5, 6 L6;  SBAS 1 L1, 5 L5;  IRNSS 5 L5, 9 S.
// nullopt for a band the system does not transmit, or a GLONASS channel outside [-7, +6].
std::optional<double> carrier_frequency_hz(GnssSystem sys, int rinex_band, int glonass_channel = 0);
// Same, throws Error when undefined.
double carrier_frequency_hz_or_throw(GnssSystem sys, int rinex_band, int glonass_channel = 0);
inline double wavelength_m(double f_hz) { return kSpeedOfLightMps / f_hz; }

// Ionosphere-free combination IF = c1 * x1 + c2 * x2 of two observables in metres (code or phase),
// c1 = f1^2 / (f1^2 - f2^2), c2 = -f2^2 / (f1^2 - f2^2); c1 + c2 = 1 (geometry preserved), first-order
// ionosphere cancels. GPS L1/L2: c1 = 2.5457, c2 = -1.5457.
struct IonoFreeCoefficients {
  double c1 = 0.0;
  double c2 = 0.0;
};
IonoFreeCoefficients iono_free_coefficients(double f1_hz, double f2_hz);
double iono_free_m(double x1_m, double x2_m, double f1_hz, double f2_hz);

// Ratio gamma = (f1 / f2)^2: the slant ionospheric delay on f2 is gamma times that on f1.
inline double iono_gamma(double f1_hz, double f2_hz) { return (f1_hz / f2_hz) * (f1_hz / f2_hz); }

// Geometry-free L1 - L2 (metres in, metres out): geometry, clocks and troposphere cancel; contains
// (gamma - 1) * I1 and the ambiguity term lambda1 N1 - lambda2 N2, which has no single wavelength.
inline double geometry_free_m(double x1_m, double x2_m) { return x1_m - x2_m; }

// Wide lane / narrow lane wavelengths c/(f1 - f2), c/(f1 + f2). GPS L1/L2: 0.8619 m, 0.1070 m.
double wide_lane_wavelength_m(double f1_hz, double f2_hz);
double narrow_lane_wavelength_m(double f1_hz, double f2_hz);

// Melbourne-Wubbena: wide-lane phase minus narrow-lane code, all in metres,
//   MW = (f1 L1 - f2 L2)/(f1 - f2) - (f1 P1 + f2 P2)/(f1 + f2) = lambda_WL * N_WL + biases + noise.
// Divide by wide_lane_wavelength_m for cycles.
double melbourne_wubbena_m(double L1_m, double L2_m, double P1_m, double P2_m, double f1_hz, double f2_hz);

// Ionosphere-free phase ambiguity in metres, split into integer parts (f1 > f2):
//   B_IF = c1 lambda1 N1 + c2 lambda2 N2 = lambda_NL * N1 + wl_factor_m * N_WL, N_WL = N1 - N2,
//   with lambda_NL = c/(f1 + f2) and wl_factor_m = c f2 / (f1^2 - f2^2). GPS L1/L2: 0.1070 m, 0.3776 m.
struct IonoFreeAmbiguity {
  double narrow_lane_m = 0.0;
  double wide_lane_factor_m = 0.0;
};
IonoFreeAmbiguity iono_free_ambiguity_wavelengths(double f1_hz, double f2_hz);

}  // namespace gilnav
