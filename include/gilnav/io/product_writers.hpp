// Precise-product files from the structs of sp3.hpp and rinex_clock.hpp (the inverses of read_sp3 and
// read_rinex_clock).
//
// write_sp3: SP3-c (SP3-d when more than 85 satellites), time system GPS (epochs are GPST):
//   #c line (P, or V when any sample has a velocity; first epoch, number of epochs, "ORBIT", coordinate
//   system, orbit type, agency; empty header strings default to "IGS20", "FIT", "GILN"), ## line (GPS
//   week, seconds of week, interval, MJD, fraction of day), '+' satellite lines (17 per line, at least 5
//   lines in SP3-c), '++' accuracy lines (0 = unknown), %c (file type, "GPS"), %f, %i and four /* lines.
//   Then per epoch (the union of the sample times, rounded to 1e-8 s) a '*' line and one P record per
//   listed satellite (km F14.6, clock us F14.6, 999999.999999 for a NaN clock; satellite absent at the
//   epoch: position 0.000000 and clock 999999.999999, which the reader drops), flags E/M/P, and V records
//   (dm/s, 1e-4 us/s) after each P record in a 'V' file; "EOF" at the end. The satellite list is the
//   union of header.satellites and the satellites with samples. Interval: header.interval_s, else the
//   smallest step between epochs.
//
// write_rinex_clock: RINEX clock 3.00, TIME SYSTEM ID GPS: RINEX VERSION / TYPE ('M' or the single
//   system letter), PGM / RUN BY / DATE, SYS / DCBS|PCVS APPLIED (header lines as given), TIME SYSTEM ID,
//   # / TYPES OF DATA (AS, and AR when receivers are present), ANALYSIS CENTER, # OF SOLN STA / TRF and
//   SOLN STA NAME / NUM (names only) for receivers, # OF SOLN SATS, PRN LIST, END OF HEADER; records
//   "AS G01  yyyy mm dd hh mm ss.ssssss  n  bias [sigma]" (D19.12, one value when sigma is 0) in time
//   order, AR before AS at an epoch. Receiver names must have at most 4 characters (3.00 layout).
//
// Errors: gilnav::Error naming the path (cannot open, write failure, a value that does not fit).
#pragma once

#include <string>

#include "gilnav/io/rinex_clock.hpp"
#include "gilnav/io/sp3.hpp"

namespace gilnav {

void write_sp3(const std::string& path, const Sp3Data& data);
// creation_date: DATE of PGM / RUN BY / DATE ("YYYYMMDD HHMMSS UTC"); empty = now (fixed = reproducible).
void write_rinex_clock(const std::string& path, const RinexClockData& data, const std::string& creation_date = "");

}  // namespace gilnav
