// NMEA 0183 sentences (io/nmea.hpp): checksums, field layout and values, hemispheres and rounding of
// ddmm.mmmmmmm, UTC across a day change and a leap second, speed and course, the status mapping.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "gilnav/core/frames.hpp"
#include "gilnav/core/time.hpp"
#include "gilnav/io/nmea.hpp"
#include "test_util.hpp"

using namespace gilnav;

namespace {

TrajectoryEpoch epoch_at(const GpsTime& t, double lat_deg, double lon_deg, double h) {
  TrajectoryEpoch e;
  e.t = t;
  e.p_ecef = ecef_from_geodetic(Geodetic{lat_deg * kDegToRad, lon_deg * kDegToRad, h});
  e.status = SolutionStatus::Single;
  e.num_sats = 9;
  return e;
}

// Velocity from east/north/up components at the epoch's position.
void set_velocity_enu(TrajectoryEpoch& e, double ve, double vn, double vu) {
  const Geodetic g = geodetic_from_ecef(e.p_ecef);
  e.v_ecef = R_enu_ecef(g.lat, g.lon).transpose() * Eigen::Vector3d(ve, vn, vu);
}

std::string sentence(NmeaSentence s, const TrajectoryEpoch& e, const char* talker = "GN") {
  char buf[kNmeaMaxSentence];
  const size_t n = format_nmea(s, e, talker, buf, sizeof buf);
  return std::string(buf, n);
}

// The comma-separated fields between '$' and '*' (field 0 is the address, e.g. "GNGGA").
std::vector<std::string> fields(const std::string& s) {
  std::vector<std::string> f;
  const size_t star = s.find('*');
  std::string body = s.substr(1, star - 1);
  size_t start = 0;
  for (;;) {
    const size_t c = body.find(',', start);
    f.push_back(body.substr(start, c == std::string::npos ? std::string::npos : c - start));
    if (c == std::string::npos) break;
    start = c + 1;
  }
  return f;
}

// The sentence is "$...*HH\r\n" with HH the XOR of the body.
void expect_framed(const std::string& s) {
  ASSERT_GE(s.size(), 6u) << s;
  EXPECT_EQ(s.front(), '$') << s;
  EXPECT_EQ(s.substr(s.size() - 2), "\r\n") << s;
  const size_t star = s.find('*');
  ASSERT_EQ(star, s.size() - 5) << s;
  const unsigned cs = static_cast<unsigned>(std::strtoul(s.substr(star + 1, 2).c_str(), nullptr, 16));
  EXPECT_EQ(cs, nmea_checksum(s.substr(1, star - 1))) << s;
  EXPECT_LE(s.size(), kNmeaMaxSentence);
}

}  // namespace

TEST(Nmea, ChecksumOfAKnownSentence) {
  // The GGA example of the NMEA literature: "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47".
  EXPECT_EQ(nmea_checksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"), 0x47u);
  EXPECT_EQ(nmea_checksum(""), 0u);
}

TEST(Nmea, GgaFieldsAndHemispheres) {
  // 2020-05-18 03:00:18 GPST = 03:00:00 UTC (GPS-UTC 18 s).
  TrajectoryEpoch e = epoch_at(test::gpst(2020, 5, 18, 3, 0, 18.25), -33.5, -70.25, 512.3456);
  const std::string s = sentence(NmeaSentence::Gga, e);
  expect_framed(s);
  const auto f = fields(s);
  ASSERT_EQ(f.size(), 15u) << s;
  EXPECT_EQ(f[0], "GNGGA");
  EXPECT_EQ(f[1], "030000.25");
  EXPECT_EQ(f[2], "3330.0000000");
  EXPECT_EQ(f[3], "S");
  EXPECT_EQ(f[4], "07015.0000000");
  EXPECT_EQ(f[5], "W");
  EXPECT_EQ(f[6], "1");
  EXPECT_EQ(f[7], "09");
  EXPECT_EQ(f[8], "");  // HDOP not known
  EXPECT_EQ(f[9], "512.346");
  EXPECT_EQ(f[10], "M");
  EXPECT_EQ(f[11], "0.000");  // ellipsoidal height, geoid separation 0
  // North-east, and a talker from the caller.
  e = epoch_at(e.t, 22.3, 114.1, 5.0);
  const auto g = fields(sentence(NmeaSentence::Gga, e, "GP"));
  EXPECT_EQ(g[0], "GPGGA");
  EXPECT_EQ(g[2], "2218.0000000");
  EXPECT_EQ(g[3], "N");
  EXPECT_EQ(g[4], "11406.0000000");
  EXPECT_EQ(g[5], "E");
}

TEST(Nmea, MinutesRoundWithoutPrintingSixty) {
  // 10 deg 59.99999999' rounds (at 1e-7 minute) to 11 deg 00.0000000', never "1060.0000000".
  const TrajectoryEpoch e = epoch_at(test::gpst(2020, 5, 18, 3, 0, 18.0), 10.0 + 59.99999999 / 60.0, 7.0 + 59.99999996 / 60.0, 0.0);
  const auto f = fields(sentence(NmeaSentence::Gga, e));
  EXPECT_EQ(f[2], "1100.0000000");
  EXPECT_EQ(f[4], "00800.0000000");
  // An ordinary value keeps its seven decimals: 48 deg 7.0381234'.
  const auto g = fields(sentence(NmeaSentence::Gga, epoch_at(e.t, 48.0 + 7.0381234 / 60.0, 11.0 + 31.0000051 / 60.0, 0.0)));
  EXPECT_EQ(g[2], "4807.0381234");
  EXPECT_EQ(g[4], "01131.0000051");
}

TEST(Nmea, UtcAcrossADayChangeAndRounding) {
  // GPST 2020-05-18 00:00:17.5 is UTC 2020-05-17 23:59:59.5: the date in RMC is the UTC one.
  TrajectoryEpoch e = epoch_at(test::gpst(2020, 5, 18, 0, 0, 17.5), 45.0, 9.0, 100.0);
  auto r = fields(sentence(NmeaSentence::Rmc, e));
  EXPECT_EQ(r[1], "235959.50");
  EXPECT_EQ(r[9], "170520");
  // 0.996 s before UTC midnight rounds to the next day's 00:00:00.00, not to 23:59:60.00.
  e.t = test::gpst(2020, 5, 18, 0, 0, 17.996);
  r = fields(sentence(NmeaSentence::Rmc, e));
  EXPECT_EQ(r[1], "000000.00");
  EXPECT_EQ(r[9], "180520");
}

TEST(Nmea, UtcDuringALeapSecond) {
  // The leap second at the end of 2016: UTC 23:59:60 exists, and GPS-UTC goes from 17 to 18 s.
  TrajectoryEpoch e = epoch_at(gpst_from_utc(CalendarTime{2016, 12, 31, 23, 59, 60.5}), 45.0, 9.0, 100.0);
  auto r = fields(sentence(NmeaSentence::Rmc, e));
  EXPECT_EQ(r[1], "235960.50");
  EXPECT_EQ(r[9], "311216");
  e.t = e.t + 1.0;
  r = fields(sentence(NmeaSentence::Rmc, e));
  EXPECT_EQ(r[1], "000000.50");
  EXPECT_EQ(r[9], "010117");
  e.t = e.t - 2.0;
  EXPECT_EQ(fields(sentence(NmeaSentence::Gga, e))[1], "235959.50");
}

TEST(Nmea, SpeedAndCourse) {
  TrajectoryEpoch e = epoch_at(test::gpst(2020, 5, 18, 3, 0, 18.0), 30.0, 114.0, 20.0);
  set_velocity_enu(e, 3.0, 4.0, 0.5);  // 5 m/s horizontal, course atan2(3, 4) = 36.87 deg
  const std::string rmc = sentence(NmeaSentence::Rmc, e);
  expect_framed(rmc);
  auto r = fields(rmc);
  ASSERT_EQ(r.size(), 14u) << rmc;
  EXPECT_EQ(r[2], "A");
  EXPECT_EQ(r[7], "9.719");  // 5 m/s in knots (1852 m per nautical mile)
  EXPECT_EQ(r[8], "36.87");
  EXPECT_EQ(r[12], "A");  // mode: autonomous (single)
  const std::string vtg = sentence(NmeaSentence::Vtg, e);
  expect_framed(vtg);
  auto v = fields(vtg);
  ASSERT_EQ(v.size(), 10u) << vtg;
  EXPECT_EQ(v[1], "36.87");
  EXPECT_EQ(v[2], "T");
  EXPECT_EQ(v[5], "9.719");
  EXPECT_EQ(v[7], "18.000");
  EXPECT_EQ(v[9], "A");
  // West and south-west courses are in [0, 360).
  set_velocity_enu(e, -2.0, 0.0, 0.0);
  EXPECT_EQ(fields(sentence(NmeaSentence::Vtg, e))[1], "270.00");
  set_velocity_enu(e, -1.0, -1.0, 0.0);
  EXPECT_EQ(fields(sentence(NmeaSentence::Rmc, e))[8], "225.00");
  // Without a velocity the fields are empty.
  e.v_ecef.reset();
  r = fields(sentence(NmeaSentence::Rmc, e));
  EXPECT_EQ(r[7], "");
  EXPECT_EQ(r[8], "");
  EXPECT_EQ(fields(sentence(NmeaSentence::Vtg, e))[5], "");
}

TEST(Nmea, GstFromTheEnuSigmas) {
  TrajectoryEpoch e = epoch_at(test::gpst(2020, 5, 18, 3, 0, 18.0), 30.0, 114.0, 20.0);
  e.sd_enu = Eigen::Vector3d(1.0, 2.0, 3.0);  // east, north, up
  const std::string s = sentence(NmeaSentence::Gst, e);
  expect_framed(s);
  auto f = fields(s);
  ASSERT_EQ(f.size(), 9u) << s;
  EXPECT_EQ(f[1], "030000.00");
  EXPECT_EQ(f[2], "");  // range rms not known
  EXPECT_EQ(f[3], "2.000");  // semi-major along north
  EXPECT_EQ(f[4], "1.000");
  EXPECT_EQ(f[5], "0.0");
  EXPECT_EQ(f[6], "2.000");  // sd latitude = sd north
  EXPECT_EQ(f[7], "1.000");
  EXPECT_EQ(f[8], "3.000");
  e.sd_enu = Eigen::Vector3d(0.5, 0.25, 0.75);  // larger east: the major axis points east
  f = fields(sentence(NmeaSentence::Gst, e));
  EXPECT_EQ(f[3], "0.500");
  EXPECT_EQ(f[4], "0.250");
  EXPECT_EQ(f[5], "90.0");
  e.sd_enu.reset();
  f = fields(sentence(NmeaSentence::Gst, e));
  ASSERT_EQ(f.size(), 9u);
  EXPECT_EQ(f[3], "");
}

TEST(Nmea, StatusMapping) {
  TrajectoryEpoch e = epoch_at(test::gpst(2020, 5, 18, 3, 0, 18.0), 30.0, 114.0, 20.0);
  set_velocity_enu(e, 1.0, 0.0, 0.0);
  const struct {
    SolutionStatus s;
    const char* quality;
    const char* mode;
  } cases[] = {{SolutionStatus::Single, "1", "A"}, {SolutionStatus::Dgps, "2", "D"}, {SolutionStatus::Sbas, "2", "D"},
               {SolutionStatus::Fix, "4", "R"},    {SolutionStatus::Float, "5", "F"}, {SolutionStatus::Ppp, "5", "F"},
               {SolutionStatus::DeadReckoning, "6", "E"}};
  for (const auto& c : cases) {
    e.status = c.s;
    EXPECT_EQ(fields(sentence(NmeaSentence::Gga, e))[6], c.quality) << static_cast<int>(c.s);
    EXPECT_EQ(fields(sentence(NmeaSentence::Rmc, e))[12], c.mode) << static_cast<int>(c.s);
    EXPECT_EQ(fields(sentence(NmeaSentence::Vtg, e))[9], c.mode) << static_cast<int>(c.s);
    EXPECT_EQ(fields(sentence(NmeaSentence::Rmc, e))[2], "A");
  }
  // No solution: quality 0, RMC void, no position.
  e.status = SolutionStatus::None;
  const std::string gga = sentence(NmeaSentence::Gga, e), rmc = sentence(NmeaSentence::Rmc, e);
  expect_framed(gga);
  expect_framed(rmc);
  EXPECT_EQ(fields(gga)[6], "0");
  EXPECT_EQ(fields(gga)[2], "");
  EXPECT_EQ(fields(rmc)[2], "V");
  EXPECT_EQ(fields(rmc)[3], "");
  EXPECT_EQ(fields(rmc)[12], "N");
  // Unknown satellite count: empty field; more than 99: 99.
  e.status = SolutionStatus::Single;
  e.num_sats = -1;
  EXPECT_EQ(fields(sentence(NmeaSentence::Gga, e))[7], "");
  e.num_sats = 120;
  EXPECT_EQ(fields(sentence(NmeaSentence::Gga, e))[7], "99");
}

TEST(Nmea, SmallBufferWritesNothing) {
  const TrajectoryEpoch e = epoch_at(test::gpst(2020, 5, 18, 3, 0, 18.0), 30.0, 114.0, 20.0);
  char buf[40];
  EXPECT_EQ(format_nmea(NmeaSentence::Gga, e, "GN", buf, sizeof buf), 0u);
  char big[kNmeaMaxSentence];
  for (NmeaSentence s : {NmeaSentence::Gga, NmeaSentence::Rmc, NmeaSentence::Gst, NmeaSentence::Vtg})
    EXPECT_GT(format_nmea(s, e, "GN", big, sizeof big), 20u) << nmea_sentence_name(s);
  EXPECT_FALSE(parse_nmea_sentence("GSV"));
  EXPECT_EQ(parse_nmea_sentence("GST"), NmeaSentence::Gst);
}
