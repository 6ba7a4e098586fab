// CODE DCB and Bias-SINEX readers: fixtures (units, code mapping, validity, receivers, bad records)
// and the real CODE P1-C1 file.
#include <gtest/gtest.h>

#include <filesystem>

#include "gilnav/core/error.hpp"
#include "gilnav/io/code_bias.hpp"

namespace gilnav {
namespace {

std::string fixture(const std::string& name) { return std::string(GILNAV_SOURCE_DIR) + "/test/data/products/" + name; }
std::string products(const std::string& name) {
  return std::string(GILNAV_SHARED_DATA) + "/esbc-2020-177/products/" + name;
}

GpsTime at(int y, int mo, int d, int h = 0) { return gpst_from_calendar(CalendarTime{y, mo, d, h, 0, 0.0}); }

const SatId kG01{GnssSystem::GPS, 1};

TEST(CodeBiasDcb, FixtureP1P2MappingAndReceivers) {
  const BiasSet b = read_code_dcb(fixture("mini.dcb"));
  ASSERT_EQ(b.warnings.size(), 1u);  // G0X
  EXPECT_NE(b.warnings[0].find("mini.dcb:11:"), std::string::npos) << b.warnings[0];
  EXPECT_NEAR(b.satellite_dsb_s(kG01, "C1W", "C2W").value(), 10.496e-9, 1e-20);  // ns -> s
  EXPECT_NEAR(b.satellite_dsb_s(kG01, "C2W", "C1W").value(), -10.496e-9, 1e-20);
  EXPECT_NEAR(b.satellite_dsb_s(SatId{GnssSystem::GLONASS, 5}, "C1P", "C2P").value(), 2.25e-9, 1e-20);
  EXPECT_FALSE(b.satellite_dsb_s(kG01, "C1W", "C1C").has_value());
  EXPECT_NEAR(b.receiver_dsb_s("ALGO", GnssSystem::GPS, "C1W", "C2W").value(), -3.125e-9, 1e-20);
  // Validity: the month of the title line.
  EXPECT_TRUE(b.satellite_dsb_s(kG01, "C1W", "C2W", at(2020, 6, 30, 23)).has_value());
  EXPECT_FALSE(b.satellite_dsb_s(kG01, "C1W", "C2W", at(2020, 7, 1)).has_value());
  EXPECT_EQ(b.missing({kG01, SatId{GnssSystem::GPS, 3}}).size(), 1u);
}

TEST(CodeBiasDcb, RealP1C1) {
  const std::string path = products("P1C12011.DCB");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  const BiasSet b = read_code_dcb(path);
  EXPECT_TRUE(b.warnings.empty());
  EXPECT_EQ(b.biases.size(), 32u);
  // "G01                           1.496       0.005"
  EXPECT_NEAR(b.satellite_dsb_s(kG01, "C1W", "C1C").value(), 1.496e-9, 1e-20);
  EXPECT_NEAR(b.satellite_dsb_s(SatId{GnssSystem::GPS, 22}, "C1W", "C1C").value(), -2.701e-9, 1e-20);
  // November 2020 file: not valid in June unless the caller ignores the period.
  EXPECT_FALSE(b.satellite_dsb_s(kG01, "C1W", "C1C", at(2020, 6, 25)).has_value());
  EXPECT_TRUE(b.satellite_dsb_s(kG01, "C1W", "C1C", at(2020, 11, 15)).has_value());
  EXPECT_FALSE(b.satellite_dsb_s(SatId{GnssSystem::Galileo, 1}, "C1W", "C1C").has_value());
}

TEST(CodeBiasSinex, FixtureOsbDsbUnitsValidity) {
  const BiasSet b = read_bias_sinex(fixture("mini.bsx"));
  ASSERT_EQ(b.warnings.size(), 2u);  // XSB type, bad epoch
  EXPECT_NE(b.warnings[0].find("mini.bsx:13:"), std::string::npos) << b.warnings[0];
  EXPECT_EQ(b.biases.size(), 5u);
  const GpsTime t = at(2020, 6, 25, 12);
  EXPECT_NEAR(b.satellite_osb_s(kG01, "C1C", t).value(), 10.2472e-9, 1e-20);
  EXPECT_NEAR(b.satellite_osb_s(kG01, "C1W").value(), 10.7302e-9, 1e-20);
  EXPECT_FALSE(b.satellite_osb_s(kG01, "C1C", at(2020, 6, 26, 12)).has_value());  // after BIAS_END
  EXPECT_FALSE(b.satellite_osb_s(kG01, "L1C").has_value());                      // phase bias
  bool found_phase = false;
  for (const SignalBias& s : b.biases)
    if (s.phase) {
      found_phase = true;
      EXPECT_NEAR(s.value_cyc, 0.1234, 1e-12);
    }
  EXPECT_TRUE(found_phase);
  const SatId e11{GnssSystem::Galileo, 11};
  EXPECT_NEAR(b.satellite_dsb_s(e11, "C1C", "C5Q", at(2030, 1, 1)).value(), -2.5e-9, 1e-20);  // open end
  EXPECT_NEAR(b.receiver_dsb_s("ESBC00DNK", GnssSystem::GPS, "C1W", "C1C", t).value(), -1.5e-9, 1e-20);
  EXPECT_FALSE(b.satellite_osb_s(SatId{GnssSystem::BeiDou, 1}, "C2I").has_value());
}

TEST(CodeBiasSinex, NotABiasSinexThrows) {
  EXPECT_THROW(read_bias_sinex(fixture("mini.dcb")), ParseError);
  EXPECT_THROW(read_code_dcb(fixture("mini.bsx")), ParseError);
}

}  // namespace
}  // namespace gilnav
