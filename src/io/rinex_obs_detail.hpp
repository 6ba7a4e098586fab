// Internal helpers shared by the RINEX observation header parser, the plain reader and the CRINEX
// decoder: hand-written fixed-column parsing (no iostreams, no std::stod in the hot path).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"
#include "gilnav/io/crinex.hpp"
#include "gilnav/io/rinex_obs.hpp"

namespace gilnav::rinex_detail {

constexpr size_t kMaxWarnings = 1000;

inline constexpr double kPow10[19] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,
                                      1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18};

inline bool is_digit(char c) { return c >= '0' && c <= '9'; }

// "path:line: msg"; stops growing after kMaxWarnings entries (one final note).
void add_warning(std::vector<std::string>& w, const std::string& path, int line, const std::string& msg);

// Pads `line` with blanks to at least n characters so fixed columns can be read without bounds checks.
inline void pad(std::string& line, size_t n) {
  if (line.size() < n) line.append(n - line.size(), ' ');
}

// Integer field [p, p+w): optional blanks, sign, digits, blanks. blank=true for an all-blank field.
// False for anything else.
inline bool parse_int(const char* p, int w, long long& out, bool& blank) {
  const char* e = p + w;
  while (p < e && *p == ' ') ++p;
  blank = (p == e);
  out = 0;
  if (blank) return true;
  bool neg = false;
  if (*p == '-' || *p == '+') {
    neg = (*p == '-');
    ++p;
  }
  if (p == e || !is_digit(*p)) return false;
  while (p < e && is_digit(*p)) out = out * 10 + (*p++ - '0');
  while (p < e && *p == ' ') ++p;
  if (p != e) return false;
  if (neg) out = -out;
  return true;
}

// Fixed-point field [p, p+w) ("-1234.567"): mantissa without the decimal point and number of decimals.
// Returns 0 for blank, 1 for a number, -1 for garbage.
inline int parse_fixed(const char* p, int w, int64_t& mant, int& decimals) {
  const char* e = p + w;
  while (p < e && *p == ' ') ++p;
  if (p == e) return 0;
  while (e > p && e[-1] == ' ') --e;
  bool neg = false;
  if (*p == '-' || *p == '+') {
    neg = (*p == '-');
    ++p;
  }
  int64_t m = 0;
  int dec = -1;
  int ndig = 0;
  for (; p < e; ++p) {
    const char c = *p;
    if (is_digit(c)) {
      m = m * 10 + (c - '0');
      ++ndig;
      if (dec >= 0) ++dec;
    } else if (c == '.' && dec < 0) {
      dec = 0;
    } else {
      return -1;
    }
  }
  if (ndig == 0 || ndig > 18) return -1;
  mant = neg ? -m : m;
  decimals = dec < 0 ? 0 : dec;
  return 1;
}

inline double fixed_value(int64_t mant, int decimals) {
  return static_cast<double>(mant) / kPow10[decimals];
}

// Seconds field ("  0.0000000", F11.7 / F10.7): whole seconds and the exact fraction.
inline bool parse_seconds(const char* p, int w, int& isec, double& frac) {
  int64_t m = 0;
  int dec = 0;
  if (parse_fixed(p, w, m, dec) != 1 || m < 0) return false;
  const int64_t scale = static_cast<int64_t>(kPow10[dec]);
  isec = static_cast<int>(m / scale);
  frac = static_cast<double>(m % scale) / kPow10[dec];
  return isec < 61;
}

// Satellite "G05" / "G 5" / " 5" (blank = GPS) at p[0..2].
inline bool parse_sat(const char* p, SatId& sat) {
  const char letter = p[0] == ' ' ? 'G' : p[0];
  GnssSystem sys;
  switch (letter) {
    case 'G': sys = GnssSystem::GPS; break;
    case 'R': sys = GnssSystem::GLONASS; break;
    case 'E': sys = GnssSystem::Galileo; break;
    case 'C': sys = GnssSystem::BeiDou; break;
    case 'J': sys = GnssSystem::QZSS; break;
    case 'S': sys = GnssSystem::SBAS; break;
    case 'I': sys = GnssSystem::IRNSS; break;
    default: return false;
  }
  int prn = 0;
  if (is_digit(p[1])) prn = (p[1] - '0') * 10;
  else if (p[1] != ' ') return false;
  if (!is_digit(p[2])) return false;
  prn += p[2] - '0';
  if (prn == 0) return false;
  sat.system = sys;
  sat.prn = prn;
  return true;
}

// Calendar epoch in the file's time system -> GPST. False when the date is out of range.
bool epoch_to_gpst(int year, int month, int day, int hour, int minute, int isec, double frac,
                   RinexTimeSystem ts, GpsTime& out);

// Epoch record fields common to RINEX 2 and 3 (date parsed from fixed columns).
struct EpochFields {
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, isec = 0;
  double frac = 0.0;
  bool date_blank = false;  // allowed for event records
  int flag = 0;
  int num = 0;
};

// RINEX 3 "> yyyy mm dd hh mm ss.sssssss  f nnn" (padded to >= 56 chars). Returns an error text or
// nullptr. date errors are reported separately (date_ok) so the record count can still be used.
const char* parse_epoch_v3(const std::string& line, EpochFields& f, bool& date_ok);
// RINEX 2 " yy mm dd hh mm ss.sssssss  f nnn" (padded to >= 80 chars).
const char* parse_epoch_v2(const std::string& line, EpochFields& f, bool& date_ok);

// Sorts epoch.sats by SatId (signals stay where they are).
void sort_sats(ObsEpoch& epoch);

// Header records, shared by the header reader and event records with flag 4 (header information).
class ObsHeaderParser {
 public:
  ObsHeaderParser(RinexObsHeader& h, const std::string& path, std::vector<std::string>& warnings)
      : h_(h), path_(path), warnings_(warnings) {}
  // One header line; returns false for END OF HEADER. Throws ParseError for records that make the
  // file unreadable (bad RINEX VERSION / TYPE, bad obs-type counts).
  bool record(const std::string& line, int line_no);
  void finish(int line_no);  // checks completeness, fills defaults; throws ParseError

 private:
  void add_types_v3(const std::string& line, int line_no);
  void add_types_v2(const std::string& line, int line_no);
  RinexObsHeader& h_;
  const std::string& path_;
  std::vector<std::string>& warnings_;
  int v3_sys_ = -1;       // system of an unfinished SYS / # / OBS TYPES record
  int v3_remaining_ = 0;  // codes still expected
  int v2_remaining_ = 0;
  int glo_remaining_ = 0;
  bool has_time_system_ = false;
  int scale_sys_ = -1;
  double scale_value_ = 1.0;
  int scale_remaining_ = 0;
  PhaseShift* shift_pending_ = nullptr;
  int shift_remaining_ = 0;
};

// Reads the header (CRINEX lines included) from the start of `in`. Throws ParseError.
RinexObsHeader read_obs_header(ObsLineSource& in, std::vector<std::string>& warnings);

}  // namespace gilnav::rinex_detail
