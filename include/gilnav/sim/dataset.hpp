// A complete simulated dataset on disk (issue 4), written by `gilnav sim`. The folder layout is a
// contract the benchmarks and `gilnav replay --dataset` rely on:
//   manifest.yaml     every file, frame, extrinsic, noise figure and scenario parameter, and the
//                     realism figures (below); no wall-clock times, so the folder is byte-identical
//                     for the same scenario and seed
//   truth.csv         IMU-point truth at the IMU rate (trajectory contract, io/trajectory.hpp)
//   imu.csv           IMU increments (io/imu_file.hpp), body FRD
//   gnss/rover.obs    RINEX 3.04 rover observations (antenna at gnss.p_b_antenna_m from the IMU)
//   gnss/base.obs     RINEX 3.04 static base station (when gnss.base)
//   gnss/nav.rnx      RINEX 3.04 broadcast ephemerides
//   gnss/orbit.sp3    SP3-d precise orbits (true orbits, centre of mass), gnss/clock.clk RINEX clock 3.00
//   gnss/satellites.atx  ANTEX 1.4 satellite antenna PCO/PCV (when gnss.satellite_antenna_offsets)
//   lidar/scan_NNNNNN.pcd  one binary PCD per sweep (x y z intensity ring time, LiDAR frame at each
//                     point's firing time), lidar/index.csv scan start times (when lidar.enabled)
#pragma once

#include <Eigen/Core>
#include <array>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "gilnav/sim/gnss_obs_sim.hpp"
#include "gilnav/sim/scenario.hpp"

namespace gilnav {

// Per-system means over the rover's epochs: satellites above the elevation mask, of those received on
// the direct path (LOS), only via a facade reflection or a building edge (NLOS; of those, diffracted:
// via an edge), not at all (blocked).
struct SatelliteCounts {
  double above_mask = 0.0, los = 0.0, nlos = 0.0, blocked = 0.0, diffracted = 0.0;
};

struct RealismFigures {
  int gnss_epochs = 0;
  std::map<std::string, SatelliteCounts> sats_by_system;  // "G", "E", "C", and "all"
  // PDOP (one receiver clock, the conventional figure RTKLIB prints) of the received satellites
  // (LOS + NLOS) over the epochs with >= 4 of them.
  double pdop_mean = 0.0, pdop_median = 0.0, pdop_p90 = 0.0, pdop_max = 0.0;
  double pdop_above_6_share = 0.0;    // of all epochs; an epoch with < 4 received satellites counts as above 6
  double epochs_lt4_los_share = 0.0;  // epochs with fewer than 4 line-of-sight satellites
  double epochs_lt4_received_share = 0.0;
  double nlos_delay_median_m = 0.0, nlos_delay_p90_m = 0.0;  // extra path of the NLOS receptions
  double nlos_delay_max_m = 0.0;
  int lidar_scans = 0;
  double lidar_points_per_scan_mean = 0.0, lidar_points_per_scan_min = 0.0, lidar_points_per_scan_max = 0.0;
};

// The scene the LiDAR sees: the city plus its street life (add_street_life and add_ego_lane_traffic,
// scene.street_life), the ego vehicle's driven path sampled from traj every 0.1 s. The GNSS visibility uses the city alone.
Scene lidar_scene(const Scenario& sc, const TrajectoryGenerator& traj, const Scene& city);

RealismFigures gnss_realism(const std::vector<SimEpoch>& rover, const std::vector<GnssSystem>& systems);

struct DatasetResult {
  std::string dir;
  int imu_samples = 0, gnss_epochs = 0, base_epochs = 0, lidar_scans = 0;
  RealismFigures realism;
  Eigen::Vector3d imu_gyro_bias_rad_s = Eigen::Vector3d::Zero();  // drawn constant biases (truth)
  Eigen::Vector3d imu_accel_bias_m_s2 = Eigen::Vector3d::Zero();
  std::map<std::string, double> seconds;  // wall time per part ("scene", "imu", "gnss", "lidar", ...)
};

using ProgressFn = std::function<void(const std::string&)>;

// Generates the scenario into out_dir (created; files of the layout from an earlier run are replaced or,
// when this run does not produce them, removed; other files are left alone).
// scenario_yaml: the effective scenario parameters (Config::effective_yaml), copied into the manifest.
// Throws Error naming the file that cannot be written.
DatasetResult write_sim_dataset(const Scenario& scenario, const std::string& scenario_yaml, const std::string& out_dir,
                                const ProgressFn& progress = {});

}  // namespace gilnav
