// ANTEX 1.4 and NGS .pcv readers and the PCO/PCV evaluation helpers: fixtures (validity periods,
// NOAZI vs azimuth grids, radomes, malformed antennas) and the real files of the ESBC data set.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/antenna_model.hpp"
#include "gilnav/io/antex.hpp"

namespace gilnav {
namespace {

std::string fixture(const std::string& name) { return std::string(GILNAV_SOURCE_DIR) + "/test/data/products/" + name; }
std::string products(const std::string& name) {
  return std::string(GILNAV_SHARED_DATA) + "/esbc-2020-177/products/" + name;
}
bool have_products() { return std::filesystem::exists(products("igs20_pasa_scoa_gps.atx")); }

GpsTime at(int y, int mo, int d, int h = 0, int mi = 0, double s = 0) {
  return gpst_from_calendar(CalendarTime{y, mo, d, h, mi, s});
}

const SatId kG01{GnssSystem::GPS, 1};

TEST(AntexReader, FixtureSatelliteValidityPeriods) {
  const AntennaSet set = read_antex(fixture("mini.atx"));
  EXPECT_EQ(set.pcv_type, 'A');
  EXPECT_EQ(set.antennas.size(), 4u);  // BROKEN1 dropped
  ASSERT_EQ(set.warnings.size(), 1u);
  EXPECT_NE(set.warnings[0].find("mini.atx:"), std::string::npos) << set.warnings[0];

  const AntennaCalibration* iif = set.find_satellite(kG01, at(2020, 6, 24, 12));
  ASSERT_NE(iif, nullptr);
  EXPECT_EQ(iif->type, "BLOCK IIF");
  EXPECT_EQ(iif->svn, "G063");
  EXPECT_EQ(iif->cospar, "2011-036A");
  EXPECT_TRUE(iif->is_satellite());
  ASSERT_TRUE(iif->valid_until.has_value());
  EXPECT_NEAR(*iif->valid_until - at(2020, 6, 25), -1e-7, 1e-9);
  const auto pco = antenna_pco_m(*iif, "G01");
  ASSERT_TRUE(pco.has_value());
  EXPECT_NEAR(pco->x(), 0.394, 1e-12);  // mm -> m
  EXPECT_NEAR(pco->y(), 0.0, 1e-12);
  EXPECT_NEAR(pco->z(), 1.42147, 1e-12);
  // Nadir 3.5 deg: halfway between 6.10 (0 deg) and 4.40 mm (7 deg); beyond 14 deg: edge value.
  EXPECT_NEAR(satellite_pcv_m(*iif, "G02", 3.5).value(), 5.25e-3, 1e-12);
  EXPECT_NEAR(satellite_pcv_m(*iif, "G02", 16.0).value(), 2.80e-3, 1e-12);
  EXPECT_FALSE(satellite_pcv_m(*iif, "G05", 3.0).has_value());

  // From 2020-06-25 00:00 the PRN is served by the IIR-M entry (open-ended validity).
  const AntennaCalibration* iirm = set.find_satellite(kG01, at(2020, 6, 25));
  ASSERT_NE(iirm, nullptr);
  EXPECT_EQ(iirm->svn, "G049");
  EXPECT_FALSE(iirm->valid_until.has_value());
  EXPECT_NEAR(antenna_pco_m(*iirm, "G01")->z(), 0.86542, 1e-12);
  EXPECT_EQ(set.find_satellite(kG01, at(2005, 1, 1)), nullptr);  // before any VALID FROM
  EXPECT_EQ(set.find_satellite(SatId{GnssSystem::Galileo, 11}, at(2020, 6, 25)), nullptr);

  // Body-frame PCO rotated to ECEF.
  Eigen::Matrix3d R;
  R << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  EXPECT_NEAR((satellite_pco_ecef_m(*iif, "G01", R).value() - Eigen::Vector3d(0, -0.394, 1.42147)).norm(), 0, 1e-12);
}

TEST(AntexReader, FixtureReceiverGridsAndRadomes) {
  const AntennaSet set = read_antex(fixture("mini.atx"));
  const AntennaCalibration* a1 = set.find_receiver("TESTANT1");
  ASSERT_NE(a1, nullptr);
  EXPECT_EQ(a1->radome, "NONE");
  EXPECT_FALSE(a1->is_satellite());
  EXPECT_EQ(a1->num_azimuth(), 3);
  EXPECT_EQ(a1->num_zenith(), 3);
  const AntennaFrequency* f = a1->frequency("G01");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->grid_m.size(), 9u);  // FREQ RMS block not mixed in
  EXPECT_NEAR(f->pco_m.x(), 1.0e-3, 1e-12);  // north
  EXPECT_NEAR(f->pco_m.y(), 2.0e-3, 1e-12);  // east
  EXPECT_NEAR(f->pco_m.z(), 60.0e-3, 1e-12);
  // Bilinear: zenith 5 deg, azimuth 90 deg: between -1.0 (az 0) and -3.0 mm (az 180).
  EXPECT_NEAR(antenna_pcv_m(*a1, "G01", 5.0, 90.0).value(), -2.0e-3, 1e-12);
  EXPECT_NEAR(antenna_pcv_m(*a1, "G01", 7.5, 270.0).value(), -2.5e-3, 1e-12);
  EXPECT_NEAR(antenna_pcv_m(*a1, "G01", 7.5, 180.0).value(), -3.5e-3, 1e-12);
  EXPECT_NEAR(antenna_pcv_m(*a1, "G01", 5.0, 90.0, false).value(), -1.0e-3, 1e-12);  // NOAZI
  EXPECT_NEAR(antenna_pcv_m(*a1, "G01", 30.0, 0.0).value(), -2.0e-3, 1e-12);         // clamped
  // Range correction for a satellite at the zenith: -U + PCV(0).
  EXPECT_NEAR(receiver_antenna_range_correction_m(*a1, "G01", Eigen::Vector3d(0, 0, 1)).value(), -0.060, 1e-12);
  // Toward the east at zenith 5 deg (azimuth 90): -(E sin z + U cos z) + PCV.
  const double z = 5.0 * kPi / 180.0;
  EXPECT_NEAR(receiver_antenna_range_correction_m(*a1, "G01", Eigen::Vector3d(std::sin(z), 0, std::cos(z))).value(),
              -(2.0e-3 * std::sin(z) + 60e-3 * std::cos(z)) - 2.0e-3, 1e-9);
  EXPECT_FALSE(receiver_antenna_range_correction_m(*a1, "G02", Eigen::Vector3d(0, 0, 1)).has_value());

  EXPECT_EQ(set.find_receiver("TESTANT2"), nullptr);  // only with its radome
  const AntennaCalibration* a2 = set.find_receiver("TESTANT2", "TZGD");
  ASSERT_NE(a2, nullptr);
  EXPECT_EQ(set.find_receiver_name("TESTANT2        TZGD"), a2);
  EXPECT_EQ(set.find_receiver_name("TESTANT2 TZGD"), a2);
  EXPECT_NEAR(antenna_pcv_m(*a2, "G02", 2.5).value(), 1.0e-3, 1e-12);
  EXPECT_EQ(set.find_receiver("BROKEN1"), nullptr);
  EXPECT_EQ(set.find_receiver("ASH701945E_M", "SCIS"), nullptr);  // absent: not available
}

TEST(AntexReader, BadHeaderThrows) {
  EXPECT_THROW(read_antex(fixture("mini.clk")), ParseError);
  EXPECT_THROW(read_ngs_pcv(fixture("mini.clk")), ParseError);
}

TEST(AntexNgs, FixtureOffsetsAndElevationOrder) {
  const AntennaSet set = read_ngs_pcv(fixture("mini.pcv"));
  ASSERT_EQ(set.antennas.size(), 2u);
  ASSERT_EQ(set.warnings.size(), 1u);
  EXPECT_NE(set.warnings[0].find("mini.pcv:15:"), std::string::npos) << set.warnings[0];
  const AntennaCalibration* a = set.find_receiver("TESTNGS1", "SCIS");
  ASSERT_NE(a, nullptr);
  EXPECT_NEAR(antenna_pco_m(*a, "G01")->z(), 0.089, 1e-12);
  EXPECT_NEAR(antenna_pco_m(*a, "G02")->x(), -0.0006, 1e-12);
  EXPECT_NEAR(antenna_pcv_m(*a, "G01", 5.0).value(), -0.4e-3, 1e-12);  // first value = elevation 90
  const AntennaCalibration* b = set.find_receiver("TESTNGS2");
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->radome, "NONE");
  EXPECT_NEAR(antenna_pcv_m(*b, "G01", 12.5).value(), 2.5e-3, 1e-12);
  EXPECT_NEAR(antenna_pcv_m(*b, "G01", 90.0).value(), 18.0e-3, 1e-12);  // elevation 0
}

TEST(AntexReal, GpsSatelliteBlockSpecificPco) {
  if (!have_products()) GTEST_SKIP() << "shared data absent: " << products("");
  const AntennaSet set = read_antex(products("igs20_pasa_scoa_gps.atx"));
  EXPECT_TRUE(set.warnings.empty()) << set.warnings.front();
  int sats = 0, rcvs = 0;
  for (const auto& a : set.antennas) (a.is_satellite() ? sats : rcvs)++;
  EXPECT_EQ(sats, 116);
  EXPECT_EQ(rcvs, 2);
  // From the file:
  //   BLOCK IIF           G01                 G063      2011-036A TYPE / SERIAL NO
  //     2011     7    16     0     0    0.0000000                 VALID FROM
  //     2024     4    11    23    59   59.9999999                 VALID UNTIL
  //      394.00      0.00   1421.47                              NORTH / EAST / UP   (G01 and G02)
  const AntennaCalibration* g01 = set.find_satellite(kG01, at(2020, 6, 25, 12));
  ASSERT_NE(g01, nullptr);
  EXPECT_EQ(g01->type, "BLOCK IIF");
  EXPECT_EQ(g01->svn, "G063");
  for (const char* f : {"G01", "G02"}) {
    const auto pco = antenna_pco_m(*g01, f);
    ASSERT_TRUE(pco.has_value());
    EXPECT_NEAR((*pco - Eigen::Vector3d(0.394, 0.0, 1.42147)).norm(), 0.0, 1e-9) << f;
  }
  EXPECT_NEAR(satellite_pcv_m(*g01, "G01", 0.0).value(), 6.10e-3, 1e-12);
  EXPECT_EQ(g01->num_zenith(), 18);
  // Receiver antenna with an azimuth grid (DAZI 5).
  const AntennaCalibration* lei = set.find_receiver("LEIAR20", "LEIM");
  ASSERT_NE(lei, nullptr);
  EXPECT_EQ(lei->num_azimuth(), 73);
  EXPECT_EQ(lei->frequencies.size(), 25u);
  EXPECT_NEAR(antenna_pco_m(*lei, "G01")->z(), 0.12488, 1e-12);
  EXPECT_NEAR(antenna_pcv_m(*lei, "G01", 10.0, 0.0).value(), -0.20e-3, 1e-12);
  EXPECT_NEAR(antenna_pcv_m(*lei, "G01", 10.0, 0.0, false).value(), -0.22e-3, 1e-12);
  // Not in the file: Galileo satellites, the ESBC antenna.
  EXPECT_EQ(set.find_satellite(SatId{GnssSystem::Galileo, 1}, at(2020, 6, 25)), nullptr);
  EXPECT_EQ(set.find_receiver("ASH701945E_M", "SCIS"), nullptr);
  const SatId e01{GnssSystem::Galileo, 1};
  EXPECT_EQ(set.missing_satellites({kG01, e01}, at(2020, 6, 25)), std::vector<SatId>{e01});
  // The NGS file supplies the receiver antenna the ANTEX lacks.
  AntennaSet both = set;
  both.append(read_ngs_pcv(products("ngs_abs.pcv")));
  EXPECT_NE(both.find_receiver("ASH701945E_M", "SCIS"), nullptr);
}

TEST(AntexReal, NgsReceiverAsh701945eSciS) {
  if (!have_products()) GTEST_SKIP() << "shared data absent: " << products("");
  const AntennaSet set = read_ngs_pcv(products("ngs_abs.pcv"));
  EXPECT_TRUE(set.warnings.empty()) << set.warnings.front();
  EXPECT_GT(set.antennas.size(), 100u);
  // ASH701945E_M    SCIS ...: L1 0.5 0.0 89.0 mm, L2 -0.6 0.0 119.0 mm (north, east, up).
  const AntennaCalibration* a = set.find_receiver_name("ASH701945E_M    SCIS");
  ASSERT_NE(a, nullptr);
  EXPECT_NEAR((antenna_pco_m(*a, "G01").value() - Eigen::Vector3d(0.5e-3, 0.0, 89.0e-3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((antenna_pco_m(*a, "G02").value() - Eigen::Vector3d(-0.6e-3, 0.0, 119.0e-3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(antenna_pcv_m(*a, "G01", 45.0).value(), -9.9e-3, 1e-12);   // [45] elevation
  EXPECT_NEAR(antenna_pcv_m(*a, "G02", 42.5).value(), -5.95e-3, 1e-12);  // between 40 and 45 zenith
  EXPECT_NE(set.find_receiver("ASH701945E_M", "NONE"), a);
}

}  // namespace
}  // namespace gilnav
