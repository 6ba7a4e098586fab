// RINEX 3.04 navigation files (mixed, "N: GNSS NAV DATA", "M: MIXED") from RinexNavData (the inverse of
// read_rinex_nav for RINEX 3 records).
//
// Header: RINEX VERSION / TYPE, PGM / RUN BY / DATE, IONOSPHERIC CORR (GAL, GPSA/GPSB, QZSA/QZSB,
// BDSA/BDSB where valid; A4,1X,4D12.4), TIME SYSTEM CORR, LEAP SECONDS (when >= 0), END OF HEADER.
// Records: the Keplerian records (GPS, QZSS, Galileo, BeiDou) in the order of data.kepler, then the
// GLONASS records in the order of data.glonass. SV / EPOCH / SV CLK line A1,I2.2,1X,I4,5(1X,I2.2),
// 3D19.12 and broadcast orbit lines 4X,4D19.12 (written with an 'E' exponent, 13 significant digits);
// spare fields blank. Epochs in the system's own time scale (GPS/QZSS/Galileo: GPST; BeiDou: BDT; GLONASS:
// UTC), rounded to the whole second as the format requires. Fields not kept by KeplerEphemeris (codes
// on L2, L2 P flag) are written 0. GLONASS positions/velocities/accelerations in km, km/s, km/s^2.
//
// Errors: gilnav::Error naming the path (cannot open / write failure, a CNAV/CNAV-2 record, which RINEX
// 3.04 cannot hold).
#pragma once

#include <string>

#include "gilnav/io/rinex_nav.hpp"

namespace gilnav {

// creation_date: the DATE of PGM / RUN BY / DATE ("YYYYMMDD HHMMSS UTC"); empty = now. A fixed date makes
// the file reproducible byte for byte (the simulator passes the scenario's start).
void write_rinex_nav(const std::string& path, const RinexNavData& data, const std::string& creation_date = "");

}  // namespace gilnav
