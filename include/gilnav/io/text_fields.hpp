// Small helpers for splitting text records into fields and parsing numbers with clear failures.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace gilnav {

// Splits on a delimiter character (keeps empty fields) or, with ' ', on runs of white space.
void split_fields(std::string_view line, char delim, std::vector<std::string_view>& out);
// Full-field number parse; false when the field is empty, has trailing garbage, or is not finite.
bool parse_number(std::string_view field, double& out);
bool parse_int(std::string_view field, int& out);
std::string_view trim(std::string_view s);

}  // namespace gilnav
