#include "gilnav/gnss/signal_selection.hpp"

#include <cmath>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"

namespace gilnav {
namespace {

std::vector<ObsCode> codes(std::initializer_list<const char*> l) {
  std::vector<ObsCode> v;
  for (const char* c : l) v.emplace_back(c);
  return v;
}

const ObsSignal* pick(const ObsEpoch& ep, const SatObs& s, const std::vector<ObsCode>& prio) {
  for (const ObsCode& c : prio)
    for (const ObsSignal* o = ep.begin(s); o != ep.end(s); ++o)
      if (o->code == c && o->value != 0.0 && std::isfinite(o->value)) return o;
  return nullptr;
}

const ObsSignal* pick_phase(const ObsEpoch& ep, const SatObs& s, const ObsSignal* code, const BandPriority& b) {
  if (code) {
    const ObsCode same('L', code->code.band, code->code.attr);
    for (const ObsSignal* o = ep.begin(s); o != ep.end(s); ++o)
      if (o->code == same && o->value != 0.0 && std::isfinite(o->value)) return o;
  }
  return pick(ep, s, b.phases);
}

}  // namespace

SignalPriorities::SignalPriorities() {
  auto& g = sys[static_cast<int>(GnssSystem::GPS)];
  g.band1 = {codes({"C1W", "C1C", "C1P", "C1X"}), codes({"L1C", "L1W", "L1P", "L1X"})};
  g.band2 = {codes({"C2W", "C2P", "C2L", "C2X", "C2S"}), codes({"L2W", "L2P", "L2L", "L2X", "L2S"})};
  auto& r = sys[static_cast<int>(GnssSystem::GLONASS)];
  r.band1 = {codes({"C1P", "C1C"}), codes({"L1P", "L1C"})};
  r.band2 = {codes({"C2P", "C2C"}), codes({"L2P", "L2C"})};
  auto& e = sys[static_cast<int>(GnssSystem::Galileo)];
  e.band1 = {codes({"C1C", "C1X", "C1B"}), codes({"L1C", "L1X", "L1B"})};
  e.band2 = {codes({"C5Q", "C5X", "C5I"}), codes({"L5Q", "L5X", "L5I"})};
  auto& c = sys[static_cast<int>(GnssSystem::BeiDou)];
  c.band1 = {codes({"C2I", "C2X", "C2Q"}), codes({"L2I", "L2X", "L2Q"})};
  c.band2 = {codes({"C6I", "C6X", "C6Q"}), codes({"L6I", "L6X", "L6Q"})};
  auto& j = sys[static_cast<int>(GnssSystem::QZSS)];
  j.band1 = {codes({"C1C", "C1X"}), codes({"L1C", "L1X"})};
  j.band2 = {codes({"C2L", "C2X", "C2S"}), codes({"L2L", "L2X", "L2S"})};
  auto& s = sys[static_cast<int>(GnssSystem::SBAS)];
  s.band1 = {codes({"C1C"}), codes({"L1C"})};
  s.band2 = {codes({"C5I", "C5Q", "C5X"}), codes({"L5I", "L5Q", "L5X"})};
}

void SignalPriorities::load(Config& cfg) {
  for (GnssSystem g : {GnssSystem::GPS, GnssSystem::GLONASS, GnssSystem::Galileo, GnssSystem::BeiDou, GnssSystem::QZSS}) {
    const std::string base = std::string("signals.") + system_letter(g) + ".";
    SystemSignals& ss = sys[static_cast<int>(g)];
    auto load_list = [&](const std::string& key, std::vector<ObsCode>& out, char type) {
      std::vector<std::string> text;
      for (const auto& c : out) text.push_back(c.str());
      cfg.get(base + key, text);
      std::vector<ObsCode> parsed;
      for (const auto& t : text) {
        if (t.size() != 3 || t[0] != type || !ObsCode(t.c_str()).is_known())
          throw ConfigError(cfg.origin(), base + key, "'" + t + "' is not a RINEX 3 " + (type == 'C' ? "code" : "phase") + " observation code");
        parsed.emplace_back(t.c_str());
      }
      out = parsed;
    };
    load_list("band1_codes", ss.band1.codes, 'C');
    load_list("band1_phases", ss.band1.phases, 'L');
    load_list("band2_codes", ss.band2.codes, 'C');
    load_list("band2_phases", ss.band2.phases, 'L');
  }
}

SelectedSignals select_signals(const ObsEpoch& epoch, const SatObs& sat, const SignalPriorities& prio) {
  const SystemSignals& ss = prio.of(sat.sat.system);
  SelectedSignals r;
  r.code1 = pick(epoch, sat, ss.band1.codes);
  r.code2 = pick(epoch, sat, ss.band2.codes);
  r.phase1 = pick_phase(epoch, sat, r.code1, ss.band1);
  r.phase2 = pick_phase(epoch, sat, r.code2, ss.band2);
  return r;
}

double code_cn0_dbhz(const ObsEpoch& epoch, const SatObs& so, const ObsCode& code) {
  for (const ObsSignal* s = epoch.begin(so); s != epoch.end(so); ++s)
    if (s->code.type == 'S' && s->code.band == code.band && s->code.attr == code.attr) return std::isfinite(s->value) ? s->value : 0.0;
  return 0.0;
}

}  // namespace gilnav
