// NMEA 0183 sentences of a solution (GGA, RMC, GST, VTG; the field layout of NMEA 0183 v4.10), written
// into a caller's buffer without heap allocation (the real-time loop formats them on its estimator
// thread). Times are UTC (GPST - gps_minus_utc, a leap second written 23:59:60), rounded to 0.01 s.
//
// Fields and conventions:
//   latitude/longitude  ddmm.mmmmmmm / dddmm.mmmmmmm (7 decimals of a minute: 0.2 mm) and hemisphere
//   GGA altitude        the WGS84 ellipsoidal height, with a geoid separation of 0.000 (no geoid model:
//                       a reader's "MSL" altitude is the ellipsoidal height; gpsd's altHAE is exact)
//   GGA HDOP, age, station, GST rms   empty (not known to the estimators)
//   GST ellipse         from the ENU standard deviations only (the solutions carry no N-E correlation):
//                       semi-major = max(sd_e, sd_n), semi-minor = min, orientation 0 deg (north) or
//                       90 deg (east); sd lat = sd_n, sd lon = sd_e, sd alt = sd_u
//   RMC/VTG speed, course   horizontal speed (knots, km/h) and course over ground (deg from true
//                       north, [0, 360)) from v_ecef; empty fields when the epoch has no velocity
//   RMC                 "A" (valid) unless the status is None ("V", position fields empty); magnetic
//                       variation empty; the v4.10 navigational status field "V" (not provided)
//
// Solution status -> GGA quality / mode indicator (RMC, VTG):
//   None 0 / N, Single 1 / A, Sbas 2 / D, Dgps 2 / D, Fix 4 / R, Float 5 / F,
//   Ppp 5 / F (float-ambiguity PPP, as receivers report a PPP solution that is not ambiguity-fixed),
//   DeadReckoning 6 / E (estimated), Unknown 1 / A.
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>

#include "gilnav/io/trajectory.hpp"

namespace gilnav {

enum class NmeaSentence { Gga, Rmc, Gst, Vtg };

// "GGA", "RMC", "GST", "VTG" (upper case); nullopt otherwise.
std::optional<NmeaSentence> parse_nmea_sentence(std::string_view name);
const char* nmea_sentence_name(NmeaSentence s);

int nmea_gga_quality(SolutionStatus s);
char nmea_mode_indicator(SolutionStatus s);

// XOR of the characters of `body` (what lies between '$' and '*').
unsigned nmea_checksum(std::string_view body);

// Longest sentence format_nmea writes, "\r\n" included (NMEA allows 82; the 7-decimal positions make
// GGA/RMC longer, as high-precision receivers write them).
constexpr size_t kNmeaMaxSentence = 128;

// Writes "$<talker><type>,...*hh\r\n" into buf (no terminating NUL is counted; one is written when
// there is room). talker: two characters ("GN", "GP"). Returns the length, or 0 when cap is too small
// (cap >= kNmeaMaxSentence always suffices).
size_t format_nmea(NmeaSentence s, const TrajectoryEpoch& e, const char* talker, char* buf, size_t cap);

}  // namespace gilnav
