// Point-cloud readers (io/lidar_sweep.hpp): KITTI .bin, PLY (ascii, binary LE/BE), PCD incl.
// binary_compressed (written by PCL), malformed / truncated / NaN / empty input, and the shared real files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include "gilnav/core/error.hpp"
#include "gilnav/io/lidar_sweep.hpp"
#include "test_util.hpp"

using namespace gilnav;
namespace fs = std::filesystem;

namespace {

std::string write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return p.string();
}

template <class T>
void put(std::string& s, T v, bool big_endian = false) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}

std::string expect_parse_error(const std::string& path) {
  try {
    read_point_cloud(path);
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a ParseError: " << e.what();
    return "";
  }
  ADD_FAILURE() << "no error for " << path;
  return "";
}

}  // namespace

TEST(LidarIo, KittiBinPointsNanDroppedTruncatedAndEmpty) {
  const auto d = test::temp_dir("lidar_io_bin");
  std::string b;
  for (float v : {1.0f, 2.0f, 3.0f, 0.5f, NAN, 1.0f, 1.0f, 0.1f, -4.0f, 5.5f, -0.25f, 0.9f}) put(b, v);
  int dropped = -1;
  const LidarSweep s = read_point_cloud(write_bytes(d / "a.bin", b), &dropped);
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_EQ(dropped, 1);
  EXPECT_FALSE(s.has_ring);
  EXPECT_FALSE(s.has_time);
  EXPECT_FLOAT_EQ(s.points[1].x, -4.0f);
  EXPECT_FLOAT_EQ(s.points[1].z, -0.25f);
  EXPECT_FLOAT_EQ(s.points[1].intensity, 0.9f);
  expect_parse_error(write_bytes(d / "t.bin", b.substr(0, 20)));
  EXPECT_TRUE(read_point_cloud(write_bytes(d / "e.bin", "")).points.empty());
  EXPECT_THROW(read_point_cloud((d / "missing.bin").string()), Error);
  EXPECT_THROW(read_point_cloud(write_bytes(d / "x.xyz", "1 2 3\n")), Error);
}

TEST(LidarIo, PlyAsciiWithTimeRingAndErrors) {
  const auto d = test::temp_dir("lidar_io_ply");
  const std::string head =
      "ply\nformat ascii 1.0\ncomment test\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float intensity\nproperty double time\nproperty ushort ring\nproperty uchar red\nend_header\n";
  const std::string body = "1 2 3 10 0.01 4 255\nnan 0 0 1 0 0 0\n-1 -2 -3.5 20 0.05 15 0\n";
  int dropped = 0;
  const LidarSweep s = read_point_cloud(test::write_file(d / "a.ply", head + body), &dropped);
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_EQ(dropped, 1);
  EXPECT_TRUE(s.has_ring && s.has_time);
  EXPECT_EQ(s.points[1].ring, 15);
  EXPECT_FLOAT_EQ(s.points[1].z, -3.5f);
  EXPECT_NEAR(s.points[1].time, 0.05, 1e-7);
  EXPECT_NEAR(s.duration_s, 0.05, 1e-7);
  // Truncated: names the file and the last line read.
  const std::string msg = expect_parse_error(test::write_file(d / "t.ply", head + "1 2 3 10 0.01 4 255\n"));
  EXPECT_NE(msg.find("t.ply:13"), std::string::npos) << msg;
  EXPECT_NE(expect_parse_error(test::write_file(d / "b.ply", head + "1 2 x 10 0.01 4 255\n" + body)).find(":13"), std::string::npos);
  expect_parse_error(test::write_file(d / "nh.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"));
  expect_parse_error(test::write_file(d / "noxyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n"));
  expect_parse_error(test::write_file(d / "notply.ply", "hello\n"));
  const LidarSweep e = read_point_cloud(test::write_file(
      d / "e.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n"));
  EXPECT_TRUE(e.points.empty());
}

TEST(LidarIo, PlyBinaryLittleAndBigEndian) {
  const auto d = test::temp_dir("lidar_io_plyb");
  for (const bool big : {false, true}) {
    std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\nelement vertex 2\nproperty double x\nproperty float y\nproperty float z\nproperty float "
                    "scalar_intensity\nproperty uchar ring\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n";
    put(s, 1.25, big);
    put(s, -2.5f, big);
    put(s, 3.0f, big);
    put(s, 7.0f, big);
    put(s, static_cast<unsigned char>(9), big);
    put(s, 100.0, big);
    put(s, 0.5f, big);
    put(s, -0.75f, big);
    put(s, 1.0f, big);
    put(s, static_cast<unsigned char>(2), big);
    const std::string name = big ? "be.ply" : "le.ply";
    const LidarSweep sw = read_point_cloud(write_bytes(d / name, s));
    ASSERT_EQ(sw.points.size(), 2u) << name;
    EXPECT_FLOAT_EQ(sw.points[0].x, 1.25f);
    EXPECT_FLOAT_EQ(sw.points[0].y, -2.5f);
    EXPECT_FLOAT_EQ(sw.points[0].intensity, 7.0f);
    EXPECT_EQ(sw.points[0].ring, 9);
    EXPECT_FLOAT_EQ(sw.points[1].x, 100.0f);
    EXPECT_FLOAT_EQ(sw.points[1].z, -0.75f);
    EXPECT_TRUE(sw.has_ring);
    EXPECT_FALSE(sw.has_time);
    expect_parse_error(write_bytes(d / ("t" + name), s.substr(0, s.size() - 5)));
  }
}

TEST(LidarIo, PcdBinaryCompressedWrittenByPclAndNanDropped) {
  const auto d = test::temp_dir("lidar_io_pcd");
  pcl::PointCloud<pcl::PointXYZI> c;
  for (int i = 0; i < 500; ++i) {
    pcl::PointXYZI p;
    p.x = 0.1f * i;
    p.y = std::sin(0.01f * i);
    p.z = -1.5f;  // repeated values: LZF back references
    p.intensity = static_cast<float>(i % 7);
    c.push_back(p);
  }
  c[10].x = NAN;
  const std::string path = (d / "c.pcd").string();
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(path, c), 0);
  int dropped = 0;
  const LidarSweep s = read_point_cloud(path, &dropped);
  EXPECT_EQ(dropped, 1);
  ASSERT_EQ(s.points.size(), 499u);
  EXPECT_FLOAT_EQ(s.points[20].x, c[21].x);
  EXPECT_FLOAT_EQ(s.points[20].y, c[21].y);
  EXPECT_FLOAT_EQ(s.points[20].z, -1.5f);
  EXPECT_FLOAT_EQ(s.points[20].intensity, c[21].intensity);
  EXPECT_FALSE(s.has_ring);
  // Truncated and corrupt compressed data.
  std::ifstream f(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  expect_parse_error(write_bytes(d / "t.pcd", bytes.substr(0, bytes.size() - 10)));
  std::string bad = bytes;
  const auto data = bad.find("DATA binary_compressed\n") + 23 + 8;
  for (std::size_t k = data; k < data + 40 && k < bad.size(); ++k) bad[k] = static_cast<char>(0xff);
  expect_parse_error(write_bytes(d / "bad.pcd", bad));
  // ASCII PCD with a NaN point, and an empty cloud.
  const std::string head = "VERSION .7\nFIELDS x y z ring time\nSIZE 4 4 4 2 4\nTYPE F F F U F\nCOUNT 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                           "POINTS 2\nDATA ascii\n";
  const LidarSweep a = read_point_cloud(test::write_file(d / "a.pcd", head + "1 2 3 5 0.02\nnan nan nan 0 0\n"), &dropped);
  EXPECT_EQ(dropped, 1);
  ASSERT_EQ(a.points.size(), 1u);
  EXPECT_TRUE(a.has_ring && a.has_time);
  EXPECT_EQ(a.points[0].ring, 5);
  const LidarSweep e = read_point_cloud(test::write_file(
      d / "e.pcd", "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA binary\n"));
  EXPECT_TRUE(e.points.empty());
}

TEST(LidarIo, SharedRealFiles) {
  const std::string kitti = std::string(GILNAV_SHARED_DATA) + "/kitti00-pair-94-95/velodyne/000094.bin";
  const std::string ply = std::string(GILNAV_SHARED_DATA) + "/small-gicp-pair/source.ply";
  if (!fs::exists(kitti) || !fs::exists(ply)) GTEST_SKIP() << "shared data absent (" << kitti << ", " << ply << ")";
  EXPECT_EQ(read_point_cloud(kitti).points.size(), 121618u);  // SOURCE.md
  EXPECT_EQ(read_point_cloud(ply).points.size(), 69792u);
}
