#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

#include "gilnav/core/error.hpp"
#include "gilnav/io/point_cloud.hpp"
#include "test_util.hpp"

using namespace gilnav;

TEST(PointCloud, BinaryRoundTripExactAndHeaderToSpec) {
  const auto dir = test::temp_dir("pcd_rt");
  std::mt19937 g(5);
  std::vector<PointXYZIRT> pts(1000);
  for (auto& p : pts) {
    p.x = static_cast<float>(g()) * 1e-7f - 200.0f;
    p.y = -static_cast<float>(g()) * 3e-8f;
    p.z = static_cast<float>(g() % 1000) * 0.0137f;
    p.intensity = static_cast<float>(g() % 256);
    p.ring = static_cast<std::uint16_t>(g() % 65536);
    p.time = static_cast<float>(g() % 100000) * 1e-6f;
  }
  const std::string path = (dir / "a.pcd").string();
  write_pcd_binary(path, pts);
  const auto back = read_pcd(path);
  ASSERT_EQ(back.size(), pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(back[i].x, pts[i].x);
    EXPECT_EQ(back[i].y, pts[i].y);
    EXPECT_EQ(back[i].z, pts[i].z);
    EXPECT_EQ(back[i].intensity, pts[i].intensity);
    EXPECT_EQ(back[i].ring, pts[i].ring);
    EXPECT_EQ(back[i].time, pts[i].time);
  }
  const std::string text = test::read_file(path);
  const std::string header =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION .7\nFIELDS x y z intensity ring time\nSIZE 4 4 4 4 2 4\n"
      "TYPE F F F F U F\nCOUNT 1 1 1 1 1 1\nWIDTH 1000\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1000\nDATA binary\n";
  ASSERT_EQ(text.substr(0, header.size()), header);
  EXPECT_EQ(text.size(), header.size() + 22u * 1000u);
  // Little-endian packing of the first record: x bytes, then ring at offset 16.
  std::uint32_t xb;
  std::memcpy(&xb, &pts[0].x, 4);
  EXPECT_EQ(static_cast<unsigned char>(text[header.size()]), xb & 0xff);
  EXPECT_EQ(static_cast<unsigned char>(text[header.size() + 16]), pts[0].ring & 0xff);
  EXPECT_EQ(static_cast<unsigned char>(text[header.size() + 17]), pts[0].ring >> 8);
  // Empty cloud.
  write_pcd_binary(path, {});
  EXPECT_TRUE(read_pcd(path).empty());
  std::filesystem::remove_all(dir);
}

TEST(PointCloud, AsciiAndOtherLayouts) {
  const auto dir = test::temp_dir("pcd_ascii");
  const std::string a = test::write_file(dir / "a.pcd",
                                         "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\n"
                                         "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                                         "POINTS 2\nDATA ascii\n1.5 -2 3 7\n4 5 6.25 0\n");
  const auto p = read_pcd(a);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].x, 1.5f);
  EXPECT_EQ(p[0].y, -2.0f);
  EXPECT_EQ(p[0].intensity, 7.0f);
  EXPECT_EQ(p[1].z, 6.25f);
  EXPECT_EQ(p[1].ring, 0);
  // Binary with an extra double field and an int8 field between the ones we take.
  std::string bin = "VERSION .7\nFIELDS x y z extra ring\nSIZE 4 4 4 8 1\nTYPE F F F F I\nCOUNT 1 1 1 1 1\n"
                    "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary\n";
  const float xyz[3] = {1.0f, 2.0f, 3.0f};
  const double extra = 9.0;
  bin.append(reinterpret_cast<const char*>(xyz), 12);
  bin.append(reinterpret_cast<const char*>(&extra), 8);
  bin.push_back(static_cast<char>(5));
  test::write_file(dir / "b.pcd", bin);
  const auto q = read_pcd((dir / "b.pcd").string());
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q[0].z, 3.0f);
  EXPECT_EQ(q[0].ring, 5);
  // Truncated binary data and a malformed header are ParseErrors.
  test::write_file(dir / "c.pcd", bin.substr(0, bin.size() - 3));
  EXPECT_THROW(read_pcd((dir / "c.pcd").string()), ParseError);
  test::write_file(dir / "d.pcd", "VERSION .7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  EXPECT_THROW(read_pcd((dir / "d.pcd").string()), ParseError);
  EXPECT_THROW(read_pcd((dir / "missing.pcd").string()), Error);
  std::filesystem::remove_all(dir);
}

TEST(PointCloud, ReadsUrbanNavAsciiScan) {
  const std::string path = std::string(GILNAV_SHARED_DATA) + "/urbannav-tst-2021-05-17/lidar/urbannav_hdl32e_single_scan_2.pcd";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "absent: " << path;
  const auto p = read_pcd(path);
  ASSERT_EQ(p.size(), 64672u);
  EXPECT_FLOAT_EQ(p[0].x, 4.3059993f);
  EXPECT_FLOAT_EQ(p[0].y, 9.884244f);
  EXPECT_FLOAT_EQ(p[0].z, -1.7713289f);
  size_t finite = 0;
  for (const auto& q : p) finite += std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
  EXPECT_GT(finite, 60000u);
}

TEST(PointCloud, ScanIndexCsvRoundTrip) {
  const auto dir = test::temp_dir("scan_index");
  const std::string path = (dir / "scan_index.csv").string();
  write_scan_index_csv(path, {{0, 2200, 345600.0, "scan_000000.pcd"}, {1, 2200, 345600.1, "scan_000001.pcd"}});
  EXPECT_EQ(test::read_file(path),
            "scan,gps_week,tow_s,file\n0,2200,345600.000000,scan_000000.pcd\n1,2200,345600.100000,scan_000001.pcd\n");
  const auto e = read_scan_index_csv(path);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[1].index, 1);
  EXPECT_EQ(e[1].gps_week, 2200);
  EXPECT_DOUBLE_EQ(e[1].tow_s, 345600.1);
  EXPECT_EQ(e[1].file, "scan_000001.pcd");
  std::filesystem::remove_all(dir);
}
