#include "gilnav/core/strings.hpp"

#include <algorithm>
#include <cstdarg>
#include <cstdio>

namespace gilnav {

std::string strprintf(const char* format, ...) {
  char buf[1024];
  va_list ap;
  va_start(ap, format);
  const int n = std::vsnprintf(buf, sizeof buf, format, ap);
  va_end(ap);
  return std::string(buf, n < 0 ? 0 : std::min<size_t>(static_cast<size_t>(n), sizeof buf - 1));
}

}  // namespace gilnav
