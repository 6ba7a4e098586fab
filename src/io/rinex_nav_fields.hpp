// Internal to the RINEX navigation reader: fixed-column field access for one record's lines.
#pragma once

#include <string>
#include <vector>

#include "gilnav/core/time.hpp"
#include "gilnav/io/rinex_nav.hpp"

namespace gilnav {
namespace rinex_nav_detail {

struct Line {
  int number = 0;
  std::string text;
};

// Thrown (and caught inside the reader) when a record cannot be decoded; becomes a warning.
struct RecordError {
  int line = 0;
  std::string what;
};

// Numeric field at [col, col+width): blank -> 0, 'D'/'d' exponent accepted; NaN, infinity or
// trailing garbage -> RecordError naming the line and column.
double field(const Line& l, size_t col, size_t width);
// Integer field (blank -> 0).
int int_field(const Line& l, size_t col, size_t width);
bool blank(const std::string& s, size_t col, size_t width);
// Epoch "YYYY MM DD hh mm ss" (RINEX 3/4 layout starting at col) or 2-digit year (RINEX 2, sec F5.1).
CalendarTime epoch3(const Line& l, size_t col);
CalendarTime epoch2(const Line& l);

// Record body: line 0 is the "SV / EPOCH / SV CLK" line, lines 1.. the BROADCAST ORBIT lines.
// orbit(k, j): field j (0..3) of BROADCAST ORBIT k (1..); first(j): clock field j (0..2) of line 0.
class RecordFields {
 public:
  RecordFields(const std::vector<Line>& lines, bool rinex2) : lines_(lines), rinex2_(rinex2) {}
  double first(int j) const;
  double orbit(int k, int j) const;
  const Line& line(int k) const { return lines_[k]; }
  size_t size() const { return lines_.size(); }

 private:
  const std::vector<Line>& lines_;
  bool rinex2_;
};

// Record decoders (rinex_nav_records.cpp). lines[0] is the SV/EPOCH line; they throw RecordError on a
// bad field or a truncated record.
KeplerEphemeris decode_kepler(const std::vector<Line>& lines, const SatId& sat, NavMessage message,
                              bool rinex2);
GlonassEphemeris decode_glonass(const std::vector<Line>& lines, const SatId& sat, bool rinex2);
// RINEX 4 "> ION" Klobuchar (GPS/QZSS LNAV, BeiDou D1/D2) and NeQuick-G (Galileo) bodies.
KlobucharCoefficients decode_ion_klobuchar(const std::vector<Line>& lines);
NequickCoefficients decode_ion_nequick(const std::vector<Line>& lines);

}  // namespace rinex_nav_detail
}  // namespace gilnav
