#include "gilnav/pipeline/gnss_products.hpp"

#include "gilnav/core/error.hpp"
#include "gilnav/filter/ins_estimator.hpp"
#include "gilnav/gnss/ephemeris.hpp"
#include "gilnav/gnss/precise_clock.hpp"
#include "gilnav/gnss/precise_orbit.hpp"
#include "gilnav/gnss/satellite_source.hpp"
#include "gilnav/io/antex.hpp"
#include "gilnav/io/code_bias.hpp"
#include "gilnav/io/rinex_clock.hpp"
#include "gilnav/io/sp3.hpp"
#include "gilnav/pipeline/run_config.hpp"

namespace gilnav {

GnssProducts::GnssProducts() = default;
GnssProducts::~GnssProducts() = default;
GnssProducts::GnssProducts(GnssProducts&&) noexcept = default;
GnssProducts& GnssProducts::operator=(GnssProducts&&) noexcept = default;

namespace {
void append(std::vector<std::string>& to, const std::vector<std::string>& from) { to.insert(to.end(), from.begin(), from.end()); }
}  // namespace

GnssProducts GnssProducts::load(const InputOptions& in, bool need_precise, const EphemerisOptions& ephemeris) {
  GnssProducts p;
  p.ephemerides = std::make_unique<EphemerisStore>(ephemeris);
  for (const auto& f : in.nav) {
    const RinexNavData nav = read_rinex_nav(f);
    p.ephemerides->add(nav);
    append(p.warnings, nav.warnings);
    if (!p.klobuchar.valid && nav.header.gps_klobuchar.valid) p.klobuchar = nav.header.gps_klobuchar;
  }
  append(p.warnings, p.ephemerides->warnings());
  if (in.nav.empty()) p.warnings.push_back("input.nav: no navigation file given");
  p.broadcast_source = std::make_unique<BroadcastSatelliteSource>(*p.ephemerides);
  if (!in.sp3.empty()) {
    const Sp3Data sp3 = read_sp3(in.sp3);
    append(p.warnings, sp3.warnings);
    p.orbit = std::make_unique<PreciseOrbit>(sp3);
    if (!in.clk.empty()) {
      const RinexClockData clk = read_rinex_clock(in.clk);
      append(p.warnings, clk.warnings);
      p.clock = std::make_unique<PreciseClock>(clk, p.orbit.get());
    } else {
      p.warnings.push_back("input.clk: no clock file given; SP3 clocks are used");
      p.clock = std::make_unique<PreciseClock>(p.orbit.get());
    }
    p.precise_source = std::make_unique<PreciseSatelliteSource>(*p.orbit, *p.clock);
  } else if (need_precise) {
    throw Error("input.sp3: this mode needs precise orbits (SP3) and none is given");
  }
  if (!in.satellite_antex.empty() || !in.receiver_antenna.empty()) {
    p.antennas = std::make_unique<AntennaSet>();
    for (const auto& f : {in.satellite_antex, in.receiver_antenna}) {
      if (f.empty()) continue;
      const bool ngs = f.size() > 4 && (f.substr(f.size() - 4) == ".pcv" || f.substr(f.size() - 4) == ".PCV");
      AntennaSet a = ngs ? read_ngs_pcv(f) : read_antex(f);
      append(p.warnings, a.warnings);
      p.antennas->append(a);
    }
  }
  if (!in.code_biases.empty()) {
    p.biases = std::make_unique<BiasSet>();
    for (const auto& f : in.code_biases) {
      const bool sinex = f.find(".BSX") != std::string::npos || f.find(".bsx") != std::string::npos ||
                         f.find(".BIA") != std::string::npos || f.find(".bia") != std::string::npos;
      BiasSet b = sinex ? read_bias_sinex(f) : read_code_dcb(f);
      append(p.warnings, b.warnings);
      p.biases->append(b);
    }
  }
  return p;
}

InsGnssInputs GnssProducts::ins_inputs(const RinexObsHeader* header) const {
  InsGnssInputs g;
  g.broadcast = broadcast_source.get();
  g.klobuchar = &klobuchar;
  g.precise = precise_source.get();
  g.antennas = antennas.get();
  g.biases = biases.get();
  g.header = header;
  return g;
}

}  // namespace gilnav
