// Klobuchar ionospheric model of the GPS broadcast message (IS-GPS-200, 20.3.3.5.2.5).
#pragma once

#include <array>

#include "gilnav/core/time.hpp"

namespace gilnav {

// Slant ionospheric group delay on GPS L1 [m] (multiply by (f_L1/f)^2 for another frequency).
// alpha [s, s/semicircle, s/semicircle^2, s/semicircle^3], beta [s, s/semicircle, ...] as broadcast
// (RINEX GPSA/GPSB); receiver geodetic latitude/longitude [rad]; satellite azimuth/elevation [rad];
// t in GPST (its time of week is used). Elevations below 0 are treated as 0.
double klobuchar_delay_l1_m(const std::array<double, 4>& alpha, const std::array<double, 4>& beta,
                            double lat_rad, double lon_rad, double az_rad, double el_rad, const GpsTime& t);

}  // namespace gilnav
