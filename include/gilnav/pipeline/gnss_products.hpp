// The GNSS products a run needs, loaded once from the input files: broadcast ephemerides, precise
// orbits/clocks, antennas, code biases. Missing or damaged products degrade (a warning each), they do
// not abort: the estimators skip the satellites the products lack.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "gilnav/gnss/ephemeris.hpp"
#include "gilnav/io/rinex_nav.hpp"

namespace gilnav {

class PreciseOrbit;
class PreciseClock;
class AntennaSet;
class BiasSet;
class SatelliteSource;
struct InputOptions;
struct InsGnssInputs;
struct RinexObsHeader;

struct GnssProducts {
  GnssProducts();
  ~GnssProducts();
  GnssProducts(GnssProducts&&) noexcept;
  GnssProducts& operator=(GnssProducts&&) noexcept;

  std::unique_ptr<EphemerisStore> ephemerides;  // always present (possibly empty)
  KlobucharCoefficients klobuchar;              // GPS broadcast ionosphere (valid = false when absent)
  std::unique_ptr<PreciseOrbit> orbit;          // null without SP3
  std::unique_ptr<PreciseClock> clock;          // null without SP3 (SP3 clocks used without CLK)
  std::unique_ptr<AntennaSet> antennas;         // satellite + receiver antennas (null when none given)
  std::unique_ptr<BiasSet> biases;              // null when none given
  std::unique_ptr<SatelliteSource> broadcast_source;
  std::unique_ptr<SatelliteSource> precise_source;  // null without SP3
  std::vector<std::string> warnings;                // "file:line: what" and product-level messages

  // Loads what the inputs name. Throws Error only when a named file cannot be opened or its header is
  // unreadable (the run cannot be what the configuration asks for); bad records become warnings.
  // The broadcast records are screened (EphemerisStore::screen) with ephemeris's options; its
  // warnings are in warnings.
  static GnssProducts load(const InputOptions& in, bool need_precise, const EphemerisOptions& ephemeris = {});

  // What the INS estimator takes of them (pointers into this object), with the observations' header
  // (may be null).
  InsGnssInputs ins_inputs(const RinexObsHeader* header) const;
};

}  // namespace gilnav
