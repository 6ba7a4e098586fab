#include "gilnav/io/text_fields.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>

namespace gilnav {

void split_fields(std::string_view line, char delim, std::vector<std::string_view>& out) {
  out.clear();
  if (delim == ' ') {
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i >= line.size()) break;
      const size_t start = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      out.push_back(line.substr(start, i - start));
    }
    return;
  }
  size_t start = 0;
  for (;;) {
    const size_t pos = line.find(delim, start);
    out.push_back(trim(line.substr(start, pos == std::string_view::npos ? std::string_view::npos : pos - start)));
    if (pos == std::string_view::npos) break;
    start = pos + 1;
  }
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool parse_number(std::string_view field, double& out) {
  field = trim(field);
  if (field.empty() || field.size() > 63) return false;
  char buf[64];
  std::memcpy(buf, field.data(), field.size());
  buf[field.size()] = '\0';
  char* end = nullptr;
  const double v = std::strtod(buf, &end);
  if (end != buf + field.size() || !std::isfinite(v)) return false;
  out = v;
  return true;
}

bool parse_int(std::string_view field, int& out) {
  double d = 0.0;
  if (!parse_number(field, d) || d != std::floor(d) || std::abs(d) > 2e9) return false;
  out = static_cast<int>(d);
  return true;
}

}  // namespace gilnav
