// ANTEX 1.4 writer (the inverse of read_antex, io/antex.hpp) for satellite and receiver antennas.
//
// Header: ANTEX VERSION / SYST (1.4, 'M'), PCV TYPE / REFANT (set.pcv_type), COMMENT lines, END OF
// HEADER. Per antenna: START OF ANTENNA, TYPE / SERIAL NO (satellites: type A20, serial = PRN "G01",
// SVN A10, COSPAR A10; receivers: type A16 + radome A4, serial A20), METH / BY / # / DATE, DAZI,
// ZEN1 / ZEN2 / DZEN, # OF FREQUENCIES, VALID FROM / VALID UNTIL when set, then per frequency START OF
// FREQUENCY, NORTH / EAST / UP (3F10.2 mm; satellites x, y, z), the NOAZI row and, when dazi > 0, the
// azimuth rows (F8.1 azimuth, mF8.2 mm), END OF FREQUENCY; END OF ANTENNA. No RMS blocks.
// Values are written in mm with two decimals (0.01 mm resolution, what the format holds).
// Errors: gilnav::Error naming the path (cannot write) or the antenna (a PCV row whose length does
// not match the grid).
#pragma once

#include <string>
#include <vector>

#include "gilnav/io/antex.hpp"

namespace gilnav {

std::string antex_text(const AntennaSet& set, const std::vector<std::string>& comments = {});
void write_antex(const std::string& path, const AntennaSet& set, const std::vector<std::string>& comments = {});

}  // namespace gilnav
