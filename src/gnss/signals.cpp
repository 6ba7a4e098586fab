// Carrier frequencies and dual-frequency combinations; see signals.hpp for sources and formulas.
#include "gilnav/gnss/signals.hpp"

#include <string>

#include "gilnav/core/error.hpp"

namespace gilnav {

std::optional<double> carrier_frequency_hz(GnssSystem sys, int rinex_band, int glonass_channel) {
  using namespace freq;
  switch (sys) {
    case GnssSystem::GPS:
      if (rinex_band == 1) return kGpsL1Hz;
      if (rinex_band == 2) return kGpsL2Hz;
      if (rinex_band == 5) return kGpsL5Hz;
      break;
    case GnssSystem::GLONASS: {
      const bool channel_ok = glonass_channel >= kGloMinChannel && glonass_channel <= kGloMaxChannel;
      if (rinex_band == 1 && channel_ok) return kGloG1BaseHz + glonass_channel * kGloG1StepHz;
      if (rinex_band == 2 && channel_ok) return kGloG2BaseHz + glonass_channel * kGloG2StepHz;
      if (rinex_band == 3) return kGloG3Hz;
      if (rinex_band == 4) return kGloG1aHz;
      if (rinex_band == 6) return kGloG2aHz;
      break;
    }
    case GnssSystem::Galileo:
      if (rinex_band == 1) return kGalE1Hz;
      if (rinex_band == 5) return kGalE5aHz;
      if (rinex_band == 7) return kGalE5bHz;
      if (rinex_band == 8) return kGalE5Hz;
      if (rinex_band == 6) return kGalE6Hz;
      break;
    case GnssSystem::BeiDou:
      if (rinex_band == 2) return kBdsB1IHz;
      if (rinex_band == 1) return kBdsB1CHz;
      if (rinex_band == 5) return kBdsB2aHz;
      if (rinex_band == 7) return kBdsB2bHz;
      if (rinex_band == 8) return kBdsB2Hz;
      if (rinex_band == 6) return kBdsB3IHz;
      break;
    case GnssSystem::QZSS:
      if (rinex_band == 1) return kGpsL1Hz;
      if (rinex_band == 2) return kGpsL2Hz;
      if (rinex_band == 5) return kGpsL5Hz;
      if (rinex_band == 6) return kQzsL6Hz;
      break;
    case GnssSystem::SBAS:
      if (rinex_band == 1) return kGpsL1Hz;
      if (rinex_band == 5) return kGpsL5Hz;
      break;
    case GnssSystem::IRNSS:
      if (rinex_band == 5) return kGpsL5Hz;
      if (rinex_band == 9) return kIrnSHz;
      break;
    case GnssSystem::Unknown:
      break;
  }
  return std::nullopt;
}

double carrier_frequency_hz_or_throw(GnssSystem sys, int rinex_band, int glonass_channel) {
  const auto f = carrier_frequency_hz(sys, rinex_band, glonass_channel);
  if (!f) {
    throw Error(std::string("No carrier frequency for system ") + system_name(sys) + " band " +
                std::to_string(rinex_band) +
                (sys == GnssSystem::GLONASS ? " channel " + std::to_string(glonass_channel) : std::string()) + ".");
  }
  return *f;
}

IonoFreeCoefficients iono_free_coefficients(double f1_hz, double f2_hz) {
  const double f1s = f1_hz * f1_hz;
  const double f2s = f2_hz * f2_hz;
  return {f1s / (f1s - f2s), -f2s / (f1s - f2s)};
}

double iono_free_m(double x1_m, double x2_m, double f1_hz, double f2_hz) {
  const IonoFreeCoefficients c = iono_free_coefficients(f1_hz, f2_hz);
  return c.c1 * x1_m + c.c2 * x2_m;
}

double wide_lane_wavelength_m(double f1_hz, double f2_hz) { return kSpeedOfLightMps / (f1_hz - f2_hz); }
double narrow_lane_wavelength_m(double f1_hz, double f2_hz) { return kSpeedOfLightMps / (f1_hz + f2_hz); }

double melbourne_wubbena_m(double L1_m, double L2_m, double P1_m, double P2_m, double f1_hz, double f2_hz) {
  return (f1_hz * L1_m - f2_hz * L2_m) / (f1_hz - f2_hz) - (f1_hz * P1_m + f2_hz * P2_m) / (f1_hz + f2_hz);
}

IonoFreeAmbiguity iono_free_ambiguity_wavelengths(double f1_hz, double f2_hz) {
  return {narrow_lane_wavelength_m(f1_hz, f2_hz), kSpeedOfLightMps * f2_hz / (f1_hz * f1_hz - f2_hz * f2_hz)};
}

}  // namespace gilnav
