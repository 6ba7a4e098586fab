// RINEX clock reader and PreciseClock interpolation: fixtures (3.00 and 3.04 layouts, continuation
// lines, bad and truncated records) and the real GRG 30 s clocks of 2020-06-25.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gilnav/core/error.hpp"
#include "gilnav/gnss/precise_clock.hpp"
#include "gilnav/gnss/precise_orbit.hpp"
#include "gilnav/io/rinex_clock.hpp"
#include "gilnav/io/sp3.hpp"

namespace gilnav {
namespace {

std::string fixture(const std::string& name) { return std::string(GILNAV_SOURCE_DIR) + "/test/data/products/" + name; }
std::string products(const std::string& name) {
  return std::string(GILNAV_SHARED_DATA) + "/esbc-2020-177/products/" + name;
}
const char* kClk = "GRG0MGXFIN_20201770000_01D_30S_CLK.CLK.gz";
bool have_products() { return std::filesystem::exists(products(kClk)); }
std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("gilnav_clk_test_" + name)).string();
}

GpsTime at(int h, int mi, double s) { return gpst_from_calendar(CalendarTime{2020, 6, 25, h, mi, s}); }

const SatId kG01{GnssSystem::GPS, 1}, kG02{GnssSystem::GPS, 2}, kE11{GnssSystem::Galileo, 11};

TEST(RinexClockReader, FixtureValuesUnitsAndWarnings) {
  const RinexClockData d = read_rinex_clock(fixture("mini.clk"));
  EXPECT_DOUBLE_EQ(d.header.version, 3.0);
  EXPECT_EQ(d.header.time_system, "GPS");
  EXPECT_EQ(d.header.analysis_center, "TST  gilnav test centre");
  ASSERT_EQ(d.header.pcvs_applied.size(), 1u);
  EXPECT_EQ(d.header.data_types, (std::vector<std::string>{"AR", "AS"}));
  ASSERT_EQ(d.satellites.size(), 3u);
  ASSERT_EQ(d.satellites.at(kG01).size(), 4u);
  EXPECT_EQ(d.satellites.at(kG01)[1].t, at(0, 0, 30));
  EXPECT_DOUBLE_EQ(d.satellites.at(kG01)[1].bias_s, 1.0003e-4);  // seconds in the file
  EXPECT_DOUBLE_EQ(d.satellites.at(kG01)[1].sigma_s, 2.0e-11);
  ASSERT_EQ(d.satellites.at(kG02).size(), 2u);  // 4-value records with continuation lines
  EXPECT_DOUBLE_EQ(d.satellites.at(kG02)[1].bias_s, -1.9997e-4);
  EXPECT_TRUE(d.receivers.empty());  // AR skipped by default
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_NE(d.warnings[0].find("mini.clk:17:"), std::string::npos) << d.warnings[0];

  RinexClockReadOptions opt;
  opt.keep_receivers = true;
  const RinexClockData r = read_rinex_clock(fixture("mini.clk"), opt);
  ASSERT_EQ(r.receivers.count("BRUX"), 1u);
  ASSERT_EQ(r.receivers.at("BRUX").size(), 2u);
  EXPECT_DOUBLE_EQ(r.receivers.at("BRUX")[1].bias_s, 2.0e-9);
}

TEST(RinexClockReader, Version304WideNames) {
  RinexClockReadOptions opt;
  opt.keep_receivers = true;
  const RinexClockData d = read_rinex_clock(fixture("mini_304.clk"), opt);
  EXPECT_TRUE(d.warnings.empty());
  const SatId g05{GnssSystem::GPS, 5};
  ASSERT_EQ(d.satellites.at(g05).size(), 2u);
  EXPECT_DOUBLE_EQ(d.satellites.at(g05)[1].bias_s, 1.5003e-4);
  ASSERT_EQ(d.receivers.count("BRUX00BEL"), 1u);
}

TEST(RinexClockReader, TruncatedFileKeepsRecordsBeforeTheCut) {
  const RinexClockData d = read_rinex_clock(fixture("truncated.clk"));
  ASSERT_EQ(d.warnings.size(), 2u);  // the garbage line and the cut last record
  EXPECT_NE(d.warnings[1].find("truncated.clk:21:"), std::string::npos) << d.warnings[1];
  EXPECT_EQ(d.satellites.count(kE11), 0u);
  EXPECT_EQ(d.satellites.at(kG01).size(), 4u);
  const PreciseClock clk(d);
  EXPECT_FALSE(clk.dt_s(kE11, at(0, 0, 0)).has_value());
  EXPECT_TRUE(clk.dt_s(kG01, at(0, 0, 0)).has_value());
}

TEST(RinexClockReader, MissingContinuationLineDoesNotEatTheNextRecord) {
  const std::string path = temp_path("nocont.clk");
  {
    std::ifstream in(fixture("mini.clk"));
    std::ofstream out(path);
    std::string line;
    for (int i = 1; std::getline(in, line); ++i)
      if (i != 13) out << line << "\n";  // drop the continuation line of G02 at 00:00:00
  }
  const RinexClockData d = read_rinex_clock(path);
  ASSERT_EQ(d.warnings.size(), 2u);
  EXPECT_NE(d.warnings[0].find("nocont.clk:12:"), std::string::npos) << d.warnings[0];
  EXPECT_EQ(d.satellites.at(kG01).size(), 4u);  // the record after the cut one is read
  EXPECT_EQ(d.satellites.at(kG02).size(), 1u);
}

TEST(RinexClockReader, BadHeaderThrows) {
  EXPECT_THROW(read_rinex_clock(fixture("mini.sp3")), ParseError);
  const std::string path = temp_path("noend.clk");
  {
    std::ifstream in(fixture("mini.clk"));
    std::ofstream out(path);
    std::string line;
    for (int i = 0; i < 5 && std::getline(in, line); ++i) out << line << "\n";
  }
  EXPECT_THROW(read_rinex_clock(path), ParseError);
}

TEST(RinexClockInterp, LinearExactGapsAndEnds) {
  const RinexClockData d = read_rinex_clock(fixture("mini.clk"));
  const PreciseClock clk(d);
  EXPECT_DOUBLE_EQ(clk.dt_s(kG01, at(0, 0, 30)).value(), 1.0003e-4);                  // sample: exact
  EXPECT_NEAR(clk.dt_s(kG01, at(0, 0, 15)).value(), 1.00015e-4, 1e-18);               // linear
  EXPECT_NEAR(clk.rate(kG01, at(0, 0, 15)).value(), 0.0003e-4 / 30.0, 1e-20);
  EXPECT_FALSE(clk.dt_s(kG01, at(0, 2, 0)).has_value());                                // 120 s gap
  EXPECT_NEAR(clk.dt_s(kG01, at(0, 0, 0) - 0.5).value(), 1e-4 - 0.5 * 1e-9, 1e-18);     // 0.5 s before start
  EXPECT_FALSE(clk.dt_s(kG01, at(0, 0, 0) - 2.0).has_value());
  EXPECT_DOUBLE_EQ(clk.dt_s(kE11, at(0, 0, 0)).value(), 5e-5);  // single sample: only exactly there
  EXPECT_FALSE(clk.dt_s(kE11, at(0, 0, 1)).has_value());
  const SatId c01{GnssSystem::BeiDou, 1};
  EXPECT_FALSE(clk.dt_s(c01, at(0, 0, 0)).has_value());
  EXPECT_EQ(clk.missing({kG01, c01}), std::vector<SatId>{c01});
}

TEST(RinexClockInterp, Sp3FallbackForSatellitesAbsentFromClk) {
  const Sp3Data sp3 = read_sp3(fixture("mini.sp3"));
  const PreciseOrbit orb(sp3);
  const PreciseClock clk(read_rinex_clock(fixture("mini.clk")), &orb);
  const SatId r05{GnssSystem::GLONASS, 5};
  // R05 is not in the clock file: SP3 clock (0.25 us at 00:15, bad at 00:00).
  EXPECT_NEAR(clk.dt_s(r05, at(0, 15, 0)).value(), 0.25e-6, 1e-18);
  EXPECT_NEAR(clk.dt_s(r05, at(0, 22, 30)).value(), 0.375e-6, 1e-18);
  EXPECT_FALSE(clk.dt_s(r05, at(0, 5, 0)).has_value());
  // G01 is in the clock file: never mixed with the SP3 clock.
  EXPECT_FALSE(clk.dt_s(kG01, at(0, 15, 0)).has_value());
  EXPECT_TRUE(clk.has(r05));
}

TEST(RinexClockReal, ReadFastAndInterpolateExactlyAtSamples) {
  if (!have_products()) GTEST_SKIP() << "shared data absent: " << products("");
  const auto t0 = std::chrono::steady_clock::now();
  const RinexClockData d = read_rinex_clock(products(kClk));
  const double read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[ real ] CLK read in %.2f s\n", read_s);
  EXPECT_TRUE(d.warnings.empty());
  EXPECT_EQ(d.satellites.size(), 75u);
  ASSERT_EQ(d.satellites.at(kG01).size(), 2880u);
  EXPECT_EQ(d.header.dcbs_applied.size(), 1u);
  const PreciseClock clk(d);
  for (const auto& [sat, v] : d.satellites)
    for (size_t i = 0; i < v.size(); i += 97) ASSERT_EQ(clk.dt_s(sat, v[i].t).value(), v[i].bias_s) << sat.str();
  // First AS record of the file: E01 at 00:00:00.
  EXPECT_DOUBLE_EQ(clk.dt_s(SatId{GnssSystem::Galileo, 1}, at(0, 0, 0)).value(), -0.884707516318E-03);
  // Signal travel time before the first epoch of the day: 0.07 s extrapolation allowed.
  EXPECT_TRUE(clk.dt_s(kG01, at(0, 0, 0) - 0.07).has_value());
  // CLK and SP3 clocks of the same analysis centre agree at the SP3 epochs (SP3 rounds to 1e-12 s).
  const PreciseOrbit orb(read_sp3(products("GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz")));
  for (const SatId& sat : orb.satellites()) {
    const auto a = clk.dt_s(sat, at(6, 0, 0));
    const auto b = orb.sp3_clock_s(sat, at(6, 0, 0));
    if (!a || !b) continue;
    EXPECT_NEAR(*a, *b, 2e-12) << sat.str();
  }
  EXPECT_FALSE(clk.dt_s(SatId{GnssSystem::BeiDou, 10}, at(6, 0, 0)).has_value());
}

TEST(RinexClockReal, TruncatedGzipKeepsWhatWasRead) {
  if (!have_products()) GTEST_SKIP() << "shared data absent: " << products("");
  const std::string path = temp_path("cut.clk.gz");
  {
    std::ifstream in(products(kClk), std::ios::binary);
    std::string bytes(1 << 20, '\0');
    in.read(&bytes[0], static_cast<std::streamsize>(bytes.size()));
    std::ofstream(path, std::ios::binary).write(bytes.data(), in.gcount());
  }
  const RinexClockData d = read_rinex_clock(path);
  ASSERT_FALSE(d.warnings.empty());
  EXPECT_NE(d.warnings.back().find("truncated"), std::string::npos) << d.warnings.back();
  EXPECT_GT(d.satellites.at(kG01).size(), 100u);
  EXPECT_LT(d.satellites.at(kG01).size(), 2880u);
}

}  // namespace
}  // namespace gilnav
