// An outside reader agrees (issue 4): the Point Cloud Library reads the simulator's binary PCD scans
// with the fields, types and values our own reader sees.
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cstring>
#include <filesystem>

#include "gilnav/io/point_cloud.hpp"
#include "gilnav/sim/lidar_sim.hpp"
#include "gilnav/sim/scene.hpp"
#include "gilnav/sim/trajectory_generator.hpp"

namespace gilnav {
namespace {

TEST(PclReadsPcd, SimulatedScanFieldsAndValues) {
  const TrajectoryGenerator traj(demo_trajectory_options());
  SceneOptions so;
  so.density = CityDensity::DenseHighRise;
  so.seed = 3;
  const Scene scene = generate_scene(traj.options().waypoints_en_m, so);
  LidarOptions lo;
  const LidarSimulator sim(scene, traj, lo);
  const LidarScan scan = sim.scan(30);
  const std::vector<PointXYZIRT> ours = scan.to_pcd_points();
  ASSERT_GT(ours.size(), 10000u);
  const auto dir = std::filesystem::temp_directory_path() / "gilnav_pcl_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "scan.pcd").string();
  write_pcd_binary(path, ours);

  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile(path, blob), 0) << "PCL could not read " << path;
  ASSERT_EQ(static_cast<size_t>(blob.width) * blob.height, ours.size());
  const char* names[] = {"x", "y", "z", "intensity", "ring", "time"};
  const uint8_t types[] = {pcl::PCLPointField::FLOAT32, pcl::PCLPointField::FLOAT32, pcl::PCLPointField::FLOAT32,
                           pcl::PCLPointField::FLOAT32, pcl::PCLPointField::UINT16,  pcl::PCLPointField::FLOAT32};
  int offset[6];
  for (int i = 0; i < 6; ++i) {
    const int idx = pcl::getFieldIndex(blob, names[i]);
    ASSERT_GE(idx, 0) << "PCL sees no field " << names[i];
    EXPECT_EQ(blob.fields[static_cast<size_t>(idx)].datatype, types[i]) << names[i];
    offset[i] = static_cast<int>(blob.fields[static_cast<size_t>(idx)].offset);
  }
  for (size_t k = 0; k < ours.size(); k += 97) {
    const uint8_t* rec = blob.data.data() + k * blob.point_step;
    float f[4], t;
    uint16_t ring;
    for (int i = 0; i < 4; ++i) std::memcpy(&f[i], rec + offset[i], 4);
    std::memcpy(&ring, rec + offset[4], 2);
    std::memcpy(&t, rec + offset[5], 4);
    ASSERT_EQ(f[0], ours[k].x) << k;
    ASSERT_EQ(f[1], ours[k].y) << k;
    ASSERT_EQ(f[2], ours[k].z) << k;
    ASSERT_EQ(f[3], ours[k].intensity) << k;
    ASSERT_EQ(ring, ours[k].ring) << k;
    ASSERT_EQ(t, ours[k].time) << k;
  }
  // The typed path users take: PointXYZI ignores ring/time and keeps the geometry.
  pcl::PointCloud<pcl::PointXYZI> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile(path, cloud), 0);
  ASSERT_EQ(cloud.size(), ours.size());
  EXPECT_EQ(cloud.points[123].x, ours[123].x);
  EXPECT_EQ(cloud.points[123].intensity, ours[123].intensity);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gilnav
