#include "rinex_nav_fields.hpp"

#include <cmath>
#include <cstdlib>

namespace gilnav {
namespace rinex_nav_detail {

namespace {

std::string slice(const std::string& s, size_t col, size_t width) {
  if (col >= s.size()) return std::string();
  std::string f = s.substr(col, width);
  const size_t b = f.find_first_not_of(" \t\r");
  if (b == std::string::npos) return std::string();
  const size_t e = f.find_last_not_of(" \t\r");
  return f.substr(b, e - b + 1);
}

}  // namespace

bool blank(const std::string& s, size_t col, size_t width) { return slice(s, col, width).empty(); }

double field(const Line& l, size_t col, size_t width) {
  std::string f = slice(l.text, col, width);
  if (f.empty()) return 0.0;
  // Numbers are right-aligned in their columns: a line ending inside a non-blank field was cut.
  size_t end_col = l.text.size();
  while (end_col > 0 && (l.text[end_col - 1] == '\r' || l.text[end_col - 1] == ' ')) --end_col;
  if (end_col < col + width && width >= 12) {
    throw RecordError{l.number, "number cut short at column " + std::to_string(end_col + 1)};
  }
  for (char& c : f) {
    if (c == 'D' || c == 'd') c = 'E';
  }
  char* end = nullptr;
  const double v = std::strtod(f.c_str(), &end);
  if (end == f.c_str() || *end != '\0') {
    throw RecordError{l.number, "unparsable number '" + f + "' at column " + std::to_string(col + 1)};
  }
  if (!std::isfinite(v)) {
    throw RecordError{l.number, "non-finite number '" + f + "' at column " + std::to_string(col + 1)};
  }
  return v;
}

int int_field(const Line& l, size_t col, size_t width) {
  const double v = field(l, col, width);
  if (v != std::floor(v) || std::fabs(v) > 1e9) {
    throw RecordError{l.number, "expected an integer at column " + std::to_string(col + 1)};
  }
  return static_cast<int>(v);
}

namespace {

void check_epoch(const Line& l, const CalendarTime& c) {
  if (c.month < 1 || c.month > 12 || c.day < 1 || c.day > 31 || c.hour < 0 || c.hour > 23 ||
      c.minute < 0 || c.minute > 59 || c.second < 0.0 || c.second >= 61.0 || c.year < 1980 ||
      c.year > 2200) {
    throw RecordError{l.number, "invalid epoch"};
  }
}

}  // namespace

CalendarTime epoch3(const Line& l, size_t col) {
  if (blank(l.text, col, 4)) throw RecordError{l.number, "missing epoch"};
  CalendarTime c;
  c.year = int_field(l, col, 4);
  c.month = int_field(l, col + 5, 2);
  c.day = int_field(l, col + 8, 2);
  c.hour = int_field(l, col + 11, 2);
  c.minute = int_field(l, col + 14, 2);
  c.second = field(l, col + 17, 2);
  check_epoch(l, c);
  return c;
}

CalendarTime epoch2(const Line& l) {
  if (blank(l.text, 3, 2)) throw RecordError{l.number, "missing epoch"};
  CalendarTime c;
  const int yy = int_field(l, 3, 2);
  c.year = yy < 80 ? 2000 + yy : 1900 + yy;
  c.month = int_field(l, 6, 2);
  c.day = int_field(l, 9, 2);
  c.hour = int_field(l, 12, 2);
  c.minute = int_field(l, 15, 2);
  c.second = field(l, 17, 5);
  check_epoch(l, c);
  return c;
}

double RecordFields::first(int j) const {
  const size_t col = (rinex2_ ? 22 : 23) + 19 * static_cast<size_t>(j);
  return field(lines_.at(0), col, 19);
}

double RecordFields::orbit(int k, int j) const {
  const size_t col = (rinex2_ ? 3 : 4) + 19 * static_cast<size_t>(j);
  return field(lines_.at(static_cast<size_t>(k)), col, 19);
}

}  // namespace rinex_nav_detail
}  // namespace gilnav
