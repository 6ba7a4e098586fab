#include "gilnav/core/satellite.hpp"

#include <cctype>
#include <cstdio>

namespace gilnav {

char system_letter(GnssSystem s) {
  switch (s) {
    case GnssSystem::GPS: return 'G';
    case GnssSystem::GLONASS: return 'R';
    case GnssSystem::Galileo: return 'E';
    case GnssSystem::BeiDou: return 'C';
    case GnssSystem::QZSS: return 'J';
    case GnssSystem::SBAS: return 'S';
    case GnssSystem::IRNSS: return 'I';
    default: return '?';
  }
}

std::optional<GnssSystem> system_from_letter(char c) {
  switch (std::toupper(static_cast<unsigned char>(c))) {
    case 'G': return GnssSystem::GPS;
    case 'R': return GnssSystem::GLONASS;
    case 'E': return GnssSystem::Galileo;
    case 'C': return GnssSystem::BeiDou;
    case 'J': return GnssSystem::QZSS;
    case 'S': return GnssSystem::SBAS;
    case 'I': return GnssSystem::IRNSS;
    default: return std::nullopt;
  }
}

const char* system_name(GnssSystem s) {
  switch (s) {
    case GnssSystem::GPS: return "GPS";
    case GnssSystem::GLONASS: return "GLONASS";
    case GnssSystem::Galileo: return "Galileo";
    case GnssSystem::BeiDou: return "BeiDou";
    case GnssSystem::QZSS: return "QZSS";
    case GnssSystem::SBAS: return "SBAS";
    case GnssSystem::IRNSS: return "IRNSS";
    default: return "unknown";
  }
}

std::string SatId::str() const {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%c%02d", system_letter(system), prn % 100);
  return buf;
}

std::optional<SatId> SatId::parse(const std::string& text) {
  if (text.size() < 2 || text.size() > 3) return std::nullopt;
  const char letter = text[0] == ' ' ? 'G' : text[0];
  const auto sys = system_from_letter(letter);
  if (!sys) return std::nullopt;
  int prn = 0;
  bool digits = false;
  for (size_t i = 1; i < text.size(); ++i) {
    const char c = text[i];
    if (c == ' ' && !digits) continue;
    if (!std::isdigit(static_cast<unsigned char>(c))) return std::nullopt;
    prn = prn * 10 + (c - '0');
    digits = true;
  }
  if (!digits || prn <= 0 || prn >= 100) return std::nullopt;
  return SatId{*sys, prn};
}

}  // namespace gilnav
