// printf-style formatting into a std::string (fixed-column file formats, tables).
#pragma once

#include <string>

namespace gilnav {

// Formats like snprintf; the result is never longer than 1023 characters.
std::string strprintf(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace gilnav
