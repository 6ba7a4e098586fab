// Input from a simulated dataset folder (`gilnav sim` output, include/gilnav/sim/dataset.hpp): its
// manifest.yaml names the files, the extrinsics and the noise figures; `gilnav replay --dataset DIR`
// turns them into the configuration keys every mode reads (input.*, extrinsics.*).
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace gilnav {

class Config;

struct DatasetInput {
  std::string dir;
  std::string scenario;
  // Absolute or DIR-relative paths as found; empty when the manifest does not name the file.
  std::string truth, imu, rover_obs, base_obs, nav, sp3, clk, lidar_index;
  std::string antex;  // files.antex: the simulated satellite antennas (gnss/satellites.atx), when written
  Eigen::Vector3d p_b_antenna_m = Eigen::Vector3d::Zero();  // IMU -> GNSS antenna, body FRD
  Eigen::Matrix3d R_b_l = Eigen::Matrix3d::Identity();       // T_imu_lidar rotation (LiDAR -> body)
  Eigen::Vector3d p_b_l_m = Eigen::Vector3d::Zero();
  std::vector<std::string> systems;             // gnss.systems ("G", "E", "C")
  std::map<std::string, bool> simulated_effects;  // gnss.simulated_effects (solid_tide, shapiro, ...)
};

// Reads DIR/manifest.yaml. Throws ParseError naming the manifest (and line) when it is missing a
// required entry or is not a gilnav dataset, Error when a file it names does not exist.
DatasetInput read_dataset_manifest(const std::string& dir);

// Sets input.obs, input.nav, input.sp3, input.clk, input.satellite_antex (files.antex, when named) and
// extrinsics.p_b_antenna_m from the dataset, the systems of spp/ppp to the simulated ones, and the PPP models of effects the simulator did not put
// into the observations off (ppp.solid_tide, ppp.shapiro, ppp.wind_up; no satellite antenna offsets:
// ppp.galileo_fallback_pco_m = 0). Call before applying --set, so the command line wins.
void apply_dataset(Config& cfg, const DatasetInput& d);

}  // namespace gilnav
