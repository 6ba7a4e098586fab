// Satellite identifiers shared by every GNSS module: system letter as in RINEX 3 + PRN/slot number.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace gilnav {

enum class GnssSystem : uint8_t { GPS, GLONASS, Galileo, BeiDou, QZSS, SBAS, IRNSS, Unknown };

constexpr int kNumGnssSystems = 7;  // systems before Unknown

// RINEX 3 system letter: G R E C J S I ('?' for Unknown), and back (nullopt for an unknown letter).
char system_letter(GnssSystem s);
std::optional<GnssSystem> system_from_letter(char c);
const char* system_name(GnssSystem s);

struct SatId {
  GnssSystem system = GnssSystem::Unknown;
  int prn = 0;  // PRN (GPS, Galileo, BeiDou, QZSS as in RINEX: J01..), slot (GLONASS), PRN-100 (SBAS)

  bool valid() const { return system != GnssSystem::Unknown && prn > 0; }
  // "G05", "R24", "E11", "C30", "J02", "S23".
  std::string str() const;
  // Accepts "G05", "G 5", "E11"; RINEX 2 blank system letter means GPS. nullopt when malformed.
  static std::optional<SatId> parse(const std::string& text);
  // Dense index for arrays: system * 100 + prn (prn < 100 for every system in RINEX 3).
  int index() const { return static_cast<int>(system) * 100 + prn; }

  bool operator==(const SatId& o) const { return system == o.system && prn == o.prn; }
  bool operator!=(const SatId& o) const { return !(*this == o); }
  bool operator<(const SatId& o) const { return index() < o.index(); }
};

constexpr int kMaxSatIndex = kNumGnssSystems * 100;

}  // namespace gilnav

template <>
struct std::hash<gilnav::SatId> {
  size_t operator()(const gilnav::SatId& s) const noexcept { return std::hash<int>()(s.index()); }
};
