// Preparing a raw sweep for the feature extraction: per-point ring and time where the file has none
// (estimated from elevation and azimuth), and de-skew of every point to the sweep's reference time
// (t_start + duration_s) with the sensor's motion inside the sweep.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "gilnav/io/lidar_sweep.hpp"

namespace gilnav {

// What the estimation of ring and time needs to know of the sensor (from config, or guessed).
struct LidarGeometry {
  int rings = 0;                 // lasers; 0 = estimate from the elevation histogram
  double min_elevation_deg = 0;  // lowest / highest beam (used when rings > 0 and both differ)
  double max_elevation_deg = 0;
  double rotation_hz = 10.0;     // sweep rate (time from azimuth)
  bool clockwise = true;         // Velodyne: the head turns clockwise seen from above
};

// Fills ring when !has_ring: with geometry.rings > 0, elevation binned into that many lasers; with 0,
// from the file order when the points come one scan line after the other (KITTI .bin: a line ends
// after a full turn of azimuth or a jump back; lines ranked by mean elevation; a laser with returns at
// a few azimuths only can merge with the next), else from an elevation histogram
// (0.05 deg bins, one laser a run of well-filled bins). Fills time when !has_time: the azimuth swept
// since the first point (in the turning direction), over 1 / rotation_hz. Sets duration_s from the
// largest time. Returns the ring count used (the estimate when geometry.rings == 0).
int complete_ring_and_time(LidarSweep& sweep, const LidarGeometry& geometry);

// The LiDAR's motion inside a sweep: poses T_ref_l(t) of the LiDAR at times t (seconds since t_start,
// increasing) relative to the LiDAR at the reference time. Between samples: linear in position, slerp in
// attitude; outside the samples: the nearest sample.
struct SweepMotion {
  std::vector<double> t_s;
  std::vector<Eigen::Matrix3d> R_ref_l;
  std::vector<Eigen::Vector3d> p_ref_l;
  void clear() {
    t_s.clear();
    R_ref_l.clear();
    p_ref_l.clear();
  }
};

// x_ref = R_ref_l(t) x + p_ref_l(t) for every point, in place. An empty motion leaves the points as they
// are (no motion known: no de-skew).
void deskew(std::vector<PointXYZIRT>& points, const SweepMotion& motion);

}  // namespace gilnav
