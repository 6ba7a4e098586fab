// Point cloud files: PCD v0.7 (Point Cloud Library format, http://pointclouds.org/documentation/tutorials/
// pcd_file_format.html) writer and reader, own code, and the LiDAR scan index CSV.
//
// Writer: binary PCD with fields x y z intensity ring time (SIZE 4 4 4 4 2 4, TYPE F F F F U F,
// COUNT 1 each, WIDTH n, HEIGHT 1, VIEWPOINT 0 0 0 1 0 0 0, POINTS n, DATA binary), records packed
// (22 bytes) little-endian. Reader: DATA ascii, binary or binary_compressed (LZF), any field layout;
// x y z are required, intensity/ring/time are taken when present (0 otherwise), other fields skipped.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gilnav {

struct PointXYZIRT {
  float x = 0.0f, y = 0.0f, z = 0.0f;  // [m] in the sensor frame
  float intensity = 0.0f;
  std::uint16_t ring = 0;  // laser index, 0 = lowest elevation
  float time = 0.0f;       // [s] since the scan start
};

void write_pcd_binary(const std::string& path, const std::vector<PointXYZIRT>& points);
// Throws ParseError (file, line) for a malformed header or truncated data.
std::vector<PointXYZIRT> read_pcd(const std::string& path);
// Same, telling whether the file had ring / time fields (either pointer may be null).
std::vector<PointXYZIRT> read_pcd(const std::string& path, bool* has_ring, bool* has_time);

struct ScanIndexEntry {
  int index = 0;
  int gps_week = 0;
  double tow_s = 0.0;  // GPST seconds of week of the scan start
  std::string file;    // PCD file name (relative to the index file)
};
// CSV: header "scan,gps_week,tow_s,file", tow with 6 decimals.
void write_scan_index_csv(const std::string& path, const std::vector<ScanIndexEntry>& entries);
std::vector<ScanIndexEntry> read_scan_index_csv(const std::string& path);

}  // namespace gilnav
