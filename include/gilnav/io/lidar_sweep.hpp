// One LiDAR sweep as the readers deliver it (the LiDAR measurement struct of the pipeline), and the
// point-cloud file readers (own code): PCD, KITTI .bin, PLY.
//
// Points are raw: each in the LiDAR frame at its own firing time, `time` seconds since t_start, `ring` the
// laser index (0 = lowest elevation). Files without per-point time or ring get them estimated by
// complete_ring_and_time() (lidar/sweep_preparation.hpp); has_time / has_ring say what the file held.
#pragma once

#include <string>
#include <vector>

#include "gilnav/core/time.hpp"
#include "gilnav/io/point_cloud.hpp"

namespace gilnav {

struct LidarSweep {
  GpsTime t_start;           // first firing (GPST)
  double duration_s = 0.1;   // sweep length: the reference (de-skew) time is t_start + duration_s
  std::vector<PointXYZIRT> points;
  bool has_time = false, has_ring = false;
  std::string source;        // file name, for messages
  GpsTime t_end() const { return t_start + duration_s; }
};

// Reads a point cloud by extension: .pcd (ascii, binary, binary_compressed), .bin (KITTI: float32 x y z
// reflectance), .ply (ascii or binary little/big endian, vertex x y z, optional intensity / time / ring
// properties under common names). Non-finite points are dropped and counted in *dropped (when given).
// Throws ParseError naming the file (and line for text formats) for a malformed or truncated file.
LidarSweep read_point_cloud(const std::string& path, int* dropped = nullptr);

}  // namespace gilnav
