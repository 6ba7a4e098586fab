#include "gilnav/gnss/satellite_source.hpp"

#include <cmath>

#include "gilnav/gnss/ephemeris.hpp"
#include "gilnav/gnss/precise_clock.hpp"
#include "gilnav/gnss/precise_orbit.hpp"
#include "gilnav/gnss/relativity.hpp"
#include "gilnav/gnss/signals.hpp"
#include "gilnav/io/rinex_obs.hpp"

namespace gilnav {

std::optional<SatelliteState> BroadcastSatelliteSource::state(const SatId& sat, const GpsTime& t_tx) const {
  SatelliteState s;
  if (sat.system == GnssSystem::GLONASS) {
    const GlonassEphemeris* g = store_.select_glonass(sat, t_tx);
    if (!g) return std::nullopt;
    const BroadcastState b = glonass_state(*g, t_tx);
    s.p_ecef = b.p_ecef_m;
    s.v_ecef = b.v_ecef_m_s;
    s.dt_s = b.dt_sat_s;
    s.ddt_s_s = b.ddt_sat_s_s;
    s.glonass_channel = g->frequency_channel;
    return s;
  }
  const KeplerEphemeris* k = store_.select_kepler(sat, t_tx);
  if (!k) return std::nullopt;
  const BroadcastState b = kepler_state(*k, t_tx);
  s.p_ecef = b.p_ecef_m;
  s.v_ecef = b.v_ecef_m_s;
  s.dt_s = b.dt_sat_s;
  s.ddt_s_s = b.ddt_sat_s_s;
  s.eph = k;
  return s;
}

std::optional<SatelliteState> PreciseSatelliteSource::state(const SatId& sat, const GpsTime& t_tx) const {
  const auto orb = orbit_.state(sat, t_tx);
  if (!orb) return std::nullopt;
  const auto dt = clock_.dt_s(sat, t_tx);
  if (!dt) return std::nullopt;
  SatelliteState s;
  s.p_ecef = orb->p_ecef_m;
  s.v_ecef = orb->v_ecef_mps;
  // Precise clocks exclude the periodic relativistic term; add -2 r.v / c^2.
  s.dt_s = *dt + relativistic_clock_correction_s(s.p_ecef, s.v_ecef);
  s.ddt_s_s = clock_.rate(sat, t_tx).value_or(0.0);
  return s;
}

std::optional<SatelliteState> state_at_transmission(const SatelliteSource& src, const SatId& sat, const GpsTime& t_rx,
                                                    double pseudorange_m, GpsTime* t_tx) {
  // A pseudorange of a receiver on Earth is below 1e8 m (GEO: 4e7 m); NaN or absurd: no state.
  if (!(std::abs(pseudorange_m) < 1e8)) return std::nullopt;
  GpsTime t = t_rx - pseudorange_m / kSpeedOfLightMps;
  std::optional<SatelliteState> s;
  for (int i = 0; i < 2; ++i) {
    s = src.state(sat, t);
    if (!s) return std::nullopt;
    t = t_rx - pseudorange_m / kSpeedOfLightMps - s->dt_s;
  }
  s = src.state(sat, t);
  if (s && t_tx) *t_tx = t;
  return s;
}

double broadcast_group_delay_s(const KeplerEphemeris& eph, const ObsCode& code) {
  const int band = code.band - '0';
  switch (eph.sat.system) {
    case GnssSystem::GPS:
    case GnssSystem::QZSS: {
      const double g = iono_gamma(freq::kGpsL1Hz, freq::kGpsL2Hz);
      if (band == 1) return eph.tgd_s;
      if (band == 2) return g * eph.tgd_s;
      return 0.0;
    }
    case GnssSystem::Galileo: {
      const bool fnav = (eph.data_sources & galileo_source::kClockE5aE1) != 0;
      const double bgd = fnav ? eph.bgd_e5a_e1_s : eph.bgd_e5b_e1_s;
      if (band == 1) return bgd;
      if (band == 5) return iono_gamma(freq::kGalE1Hz, freq::kGalE5aHz) * eph.bgd_e5a_e1_s;
      if (band == 7) return iono_gamma(freq::kGalE1Hz, freq::kGalE5bHz) * eph.bgd_e5b_e1_s;
      return 0.0;
    }
    case GnssSystem::BeiDou:
      if (band == 2) return eph.tgd1_b1_b3_s;
      if (band == 7) return eph.tgd2_b2_b3_s;
      return 0.0;
    default:
      return 0.0;
  }
}

}  // namespace gilnav
