// SP3 reader: hand-made fixtures (units, missing-value markers, flags, time system, malformed lines)
// and the real GRG files of 2020-06-24/25 (joined).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gilnav/core/error.hpp"
#include "gilnav/io/sp3.hpp"

namespace gilnav {
namespace {

std::string fixture(const std::string& name) { return std::string(GILNAV_SOURCE_DIR) + "/test/data/products/" + name; }
std::string products(const std::string& name) {
  return std::string(GILNAV_SHARED_DATA) + "/esbc-2020-177/products/" + name;
}
bool have_products() { return std::filesystem::exists(products("GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz")); }

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / ("gilnav_sp3_test_" + name)).string();
  std::ofstream(path) << text;
  return path;
}

GpsTime at(int y, int mo, int d, int h, int mi, double s) { return gpst_from_calendar(CalendarTime{y, mo, d, h, mi, s}); }

TEST(Sp3Reader, FixtureHeaderUnitsAndMissingMarkers) {
  const Sp3Data d = read_sp3(fixture("mini.sp3"));
  EXPECT_TRUE(d.warnings.empty()) << d.warnings.front();
  EXPECT_EQ(d.header.version, 'c');
  EXPECT_TRUE(d.header.has_velocity);
  EXPECT_EQ(d.header.num_epochs, 3);
  EXPECT_DOUBLE_EQ(d.header.interval_s, 900.0);
  EXPECT_EQ(d.header.coord_system, "IGb14");
  EXPECT_EQ(d.header.orbit_type, "FIT");
  EXPECT_EQ(d.header.agency, "TEST");
  EXPECT_EQ(d.header.time_system, "GPS");
  EXPECT_EQ(d.header.first_epoch, at(2020, 6, 25, 0, 0, 0));
  ASSERT_EQ(d.header.satellites.size(), 3u);
  EXPECT_EQ(d.header.satellites[2].str(), "R05");

  const SatId g01{GnssSystem::GPS, 1}, g02{GnssSystem::GPS, 2}, r05{GnssSystem::GLONASS, 5};
  ASSERT_EQ(d.samples.at(g01).size(), 3u);
  const Sp3Sample& s0 = d.samples.at(g01)[0];
  EXPECT_EQ(s0.t, at(2020, 6, 25, 0, 0, 0));
  EXPECT_NEAR(s0.p_ecef_m.x(), 10000000.001, 1e-6);  // km -> m
  EXPECT_NEAR(s0.p_ecef_m.y(), -20000500.0, 1e-6);
  EXPECT_NEAR(s0.p_ecef_m.z(), 15000250.0, 1e-6);
  EXPECT_NEAR(s0.clock_s, 123.456789e-6, 1e-15);  // microseconds -> s
  ASSERT_TRUE(s0.has_velocity);
  EXPECT_NEAR(s0.v_ecef_mps.x(), 1000.0, 1e-9);  // dm/s -> m/s
  EXPECT_NEAR(s0.v_ecef_mps.z(), 3000.0, 1e-9);
  EXPECT_NEAR(s0.clock_rate, 1.5e-10, 1e-20);  // 1e-4 us/s -> s/s
  const Sp3Sample& s1 = d.samples.at(g01)[1];
  EXPECT_TRUE(s1.clock_event);
  EXPECT_TRUE(s1.maneuver);
  EXPECT_FALSE(s1.has_velocity);  // all-zero velocity = missing
  EXPECT_FALSE(s0.clock_event);

  // G02 position 0.000000 at 00:15: no sample there.
  ASSERT_EQ(d.samples.at(g02).size(), 2u);
  EXPECT_EQ(d.samples.at(g02)[1].t, at(2020, 6, 25, 0, 30, 0));
  // R05 clock 999999.999999 at 00:00: NaN, position kept.
  ASSERT_EQ(d.samples.at(r05).size(), 3u);
  EXPECT_TRUE(std::isnan(d.samples.at(r05)[0].clock_s));
  EXPECT_TRUE(std::isnan(d.samples.at(r05)[0].clock_rate));
  EXPECT_NEAR(d.samples.at(r05)[1].clock_s, 0.25e-6, 1e-18);

  const auto miss = d.missing({g01, SatId{GnssSystem::BeiDou, 1}});
  ASSERT_EQ(miss.size(), 1u);
  EXPECT_EQ(miss[0].str(), "C01");
}

TEST(Sp3Reader, HeaderTimeSystemUtcIsConvertedToGpst) {
  std::string text = slurp(fixture("mini.sp3"));
  const size_t p = text.find("%c M  cc GPS");
  ASSERT_NE(p, std::string::npos);
  text.replace(p + 9, 3, "UTC");
  const Sp3Data d = read_sp3(write_temp("utc.sp3", text));
  EXPECT_EQ(d.header.time_system, "UTC");
  EXPECT_EQ(d.header.first_epoch, at(2020, 6, 25, 0, 0, 18));  // GPS-UTC = 18 s in 2020
  EXPECT_EQ(d.samples.at(SatId{GnssSystem::GPS, 1})[0].t, at(2020, 6, 25, 0, 0, 18));
}

TEST(Sp3Reader, VersionDHeaderAccepted) {
  std::string text = slurp(fixture("mini.sp3"));
  text[1] = 'd';
  const Sp3Data d = read_sp3(write_temp("d.sp3", text));
  EXPECT_EQ(d.header.version, 'd');
  EXPECT_EQ(d.samples.size(), 3u);
  EXPECT_TRUE(d.warnings.empty());
}

TEST(Sp3Reader, MalformedEpochAndRecordBecomeWarnings) {
  const Sp3Data d = read_sp3(fixture("bad_epoch.sp3"));
  ASSERT_EQ(d.warnings.size(), 2u);
  EXPECT_NE(d.warnings[0].find("bad_epoch.sp3:21:"), std::string::npos) << d.warnings[0];
  EXPECT_NE(d.warnings[0].find("epoch"), std::string::npos);
  EXPECT_NE(d.warnings[1].find("bad_epoch.sp3:29:"), std::string::npos) << d.warnings[1];
  // The 00:15 epoch is lost for all; G01's 00:30 record was malformed.
  EXPECT_EQ(d.samples.at(SatId{GnssSystem::GPS, 1}).size(), 1u);
  EXPECT_EQ(d.samples.at(SatId{GnssSystem::GLONASS, 5}).size(), 2u);
}

TEST(Sp3Reader, BadHeaderThrowsParseError) {
  try {
    read_sp3(fixture("bad_header.sp3"));
    FAIL() << "no exception";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_NE(std::string(e.what()).find("bad_header.sp3"), std::string::npos);
  }
  EXPECT_THROW(read_sp3(fixture("does_not_exist.sp3")), Error);
  // A file cut after the first epoch: the samples read are kept, a warning says so.
  {
    const std::string text = slurp(fixture("mini.sp3"));
    const Sp3Data d = read_sp3(write_temp("cut.sp3", text.substr(0, text.find("*  2020  6 25  0 15"))));
    ASSERT_EQ(d.warnings.size(), 1u);
    EXPECT_NE(d.warnings[0].find("truncated"), std::string::npos) << d.warnings[0];
    EXPECT_EQ(d.samples.at(SatId{GnssSystem::GPS, 1}).size(), 1u);
  }
  // A header cut before any epoch is structural.
  std::string text = slurp(fixture("mini.sp3"));
  EXPECT_THROW(read_sp3(write_temp("noepoch.sp3", text.substr(0, text.find("*  2020")))), ParseError);
}

TEST(Sp3Reader, SeamDuplicatesKeptOnceLaterFileWins) {
  Sp3Data a = read_sp3(fixture("mini.sp3"));
  Sp3Data b = a;
  b.files = {"second.sp3"};
  const SatId g01{GnssSystem::GPS, 1};
  b.samples[g01][2].p_ecef_m.x() += 0.5;  // small difference: no warning
  b.samples[g01][1].p_ecef_m.x() += 5.0;  // large: warning
  merge_sp3(a, b);
  ASSERT_EQ(a.samples.at(g01).size(), 3u);
  EXPECT_NEAR(a.samples.at(g01)[2].p_ecef_m.x(), 10002000.5, 1e-6);
  ASSERT_EQ(a.warnings.size(), 1u);
  EXPECT_NE(a.warnings[0].find("G01"), std::string::npos);
  EXPECT_EQ(a.files.size(), 2u);
}

TEST(Sp3Reader, RealFilesJoined) {
  if (!have_products()) GTEST_SKIP() << "shared data absent: " << products("");
  const Sp3Data d177 = read_sp3(products("GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz"));
  EXPECT_EQ(d177.header.version, 'c');
  EXPECT_EQ(d177.header.satellites.size(), 75u);
  EXPECT_EQ(d177.header.coord_system, "IGb14");
  EXPECT_EQ(d177.header.time_system, "GPS");
  EXPECT_EQ(d177.header.num_epochs, 96);
  EXPECT_EQ(d177.samples.size(), 75u);
  EXPECT_TRUE(d177.warnings.empty());
  const SatId g01{GnssSystem::GPS, 1};
  // First record of the day 177 file (E01 at 00:00, read off the file).
  const auto& first = d177.samples.at(SatId{GnssSystem::Galileo, 1})[0];
  EXPECT_NEAR(first.p_ecef_m.x(), -11562163.582, 1e-6);
  EXPECT_NEAR(first.clock_s, -884.707516e-6, 1e-15);

  const Sp3Data joined = read_sp3(std::vector<std::string>{products("GRG0MGXFIN_20201760000_01D_15M_ORB.SP3.gz"),
                                                           products("GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz")});
  EXPECT_TRUE(joined.warnings.empty()) << joined.warnings.front();
  ASSERT_EQ(joined.samples.at(g01).size(), 192u);
  EXPECT_EQ(joined.samples.at(g01).front().t, at(2020, 6, 24, 0, 0, 0));
  EXPECT_EQ(joined.samples.at(g01).back().t, at(2020, 6, 25, 23, 45, 0));
  for (size_t i = 1; i < joined.samples.at(g01).size(); ++i)
    ASSERT_DOUBLE_EQ(joined.samples.at(g01)[i].t - joined.samples.at(g01)[i - 1].t, 900.0);
  EXPECT_FALSE(joined.has(SatId{GnssSystem::BeiDou, 1}));
  EXPECT_FALSE(joined.has(SatId{GnssSystem::QZSS, 1}));
}

}  // namespace
}  // namespace gilnav
