// Every module's options, loaded from one configuration in one place. A key no module reads is an
// error (Config::require_all_used), so a typo never passes silently.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "gilnav/eval/evaluation.hpp"
#include "gilnav/fgo/fgo_estimator.hpp"
#include "gilnav/filter/ins_estimator.hpp"
#include "gilnav/filter/position_updater.hpp"
#include "gilnav/filter/ppp_filter.hpp"
#include "gilnav/filter/spp.hpp"
#include "gilnav/filter/vehicle_constraints.hpp"
#include "gilnav/filter/doppler_updater.hpp"
#include "gilnav/gnss/doppler_velocity.hpp"
#include "gilnav/gnss/ephemeris.hpp"
#include "gilnav/gnss/signal_selection.hpp"
#include "gilnav/ins/ins_options.hpp"
#include "gilnav/io/imu_reader.hpp"
#include "gilnav/lidar/feature_frame.hpp"
#include "gilnav/pipeline/rt_options.hpp"

namespace gilnav {

class Config;

struct OutputOptions {
  // Trajectory files written next to trajectory.csv (always written): tum, kitti, pos (RTKLIB
  // trajectory.pos), kml (trajectory.kml, Google Earth / gpsbabel).
  std::vector<std::string> trajectory_formats{"tum"};
  bool update_log = false;  // DIR/updates.csv: every update with its outcome and NIS (tuning, debugging)
  std::string pos_time = "calendar";  // .pos time column: calendar (yyyy/mm/dd hh:mm:ss.sss GPST) | week_tow
  double kml_interval_s = 1.0;        // KML track: one point per this much data time [s] (0: every solution)
  // NMEA 0183 outputs (io/byte_output.hpp): URIs file:PATH, tcp:PORT, tcp:HOST:PORT, udp:HOST:PORT, "-"
  // (stdout); `--nmea URI` adds to them.
  std::vector<std::string> nmea;
  double nmea_rate_hz = 1.0;  // sentence sets per second of data time (at most one per solution)
  std::vector<std::string> nmea_sentences{"GGA", "RMC", "GST", "VTG"};  // written in this order
  std::string nmea_talker = "GN";  // two upper-case letters (GN multi-GNSS, GP GPS)
  int nmea_tcp_max_clients = 4;    // clients a tcp: output serves at once (more are refused)
  double nmea_tcp_stall_s = 5.0;   // a tcp client that takes nothing this long [s, wall clock] is closed
  int nmea_tcp_send_buffer_bytes = 65536;  // kernel send buffer per tcp client (0: the system's, megabytes)
  // Keys: output.trajectory_formats, output.update_log, output.pos_time, output.kml_interval_s,
  // output.nmea, output.nmea_rate_hz, output.nmea_sentences, output.nmea_talker,
  // output.nmea_tcp_max_clients, output.nmea_tcp_stall_s, output.nmea_tcp_send_buffer_bytes.
  void load(Config& cfg);
};

// Input files. Relative paths are taken relative to the working directory (run from the repository
// root for the shipped configurations, which read ../shared/data/...).
struct InputOptions {
  std::string obs;                       // RINEX observation file (plain, .gz, Hatanaka .crx[.gz])
  std::vector<std::string> nav;          // RINEX navigation files
  std::vector<std::string> sp3;          // precise orbits (several days joined)
  std::vector<std::string> clk;          // RINEX clock files
  std::string satellite_antex;           // ANTEX with satellite antennas
  std::string receiver_antenna;          // ANTEX or NGS .pcv with the receiver antenna
  std::vector<std::string> code_biases;  // CODE DCB or Bias-SINEX files
  std::string position_fixes;            // positions of another solution for lc_ins (RTKLIB .pos, trajectory CSV)
  std::string base_obs;                  // base station observations (fgo.factors.gnss dd: double differences)
  std::string lidar_index;               // LiDAR sweeps for gil / lio: index CSV (scan,gps_week,tow_s,file; io/point_cloud.hpp)
  // Keys: input.obs, input.nav, input.sp3, input.clk, input.satellite_antex, input.receiver_antenna,
  // input.code_biases, input.position_fixes, input.lidar_index (the IMU file is imu.file, with its layout: ImuInputOptions)
  void load(Config& cfg);
};

// The estimator modes run.mode accepts (replay and rt), in this order.
const std::vector<std::string>& run_modes();

// What to run and over which span.
struct RunOptions {
  // spp | ppp_static | ppp_kinematic (GNSS only) | ppp_ins | lc_ins | ins_only (INS filters) |
  // gil (PPP + INS + LiDAR) | lio (INS + LiDAR; GNSS only for the alignment)
  std::string mode = "spp";
  std::optional<GpsTime> start, end;  // GPST; default: the whole file
  double interval_s = 0.0;            // process every epoch whose time is a multiple (0: all)
  // GNSS outages: GPST time-of-week windows "TOW0:TOW1" [s] in which every GNSS input (observations,
  // position fixes) is cut, in every mode (--outage on the command line adds to them).
  std::vector<std::pair<double, double>> outages;
  bool ins_mode() const { return mode == "ppp_ins" || mode == "lc_ins" || mode == "ins_only" || lidar_mode() || fgo_mode(); }
  bool lidar_mode() const { return mode == "gil" || mode == "lio"; }
  bool fgo_mode() const { return mode == "fgo_ss" || mode == "fgo_ds"; }  // the factor graph (FgoOptions)
  // Keys: run.mode, run.start_week, run.start_tow, run.end_week, run.end_tow, run.interval_s, run.outages
  void load(Config& cfg);
};

// Sensor placement on the vehicle (body frame FRD at the IMU, the point the trajectory refers to).
struct ExtrinsicsOptions {
  // IMU -> GNSS antenna reference point, body FRD [m]. GNSS-only modes have no attitude: they move
  // their antenna solution to the IMU point assuming a level vehicle, which is exact for the vertical
  // component only (a horizontal part is reported in the run summary and left uncorrected).
  Eigen::Vector3d p_b_antenna_m = Eigen::Vector3d::Zero();
  // T_imu_lidar: LiDAR -> body rotation (row-major 3x3, orthonormal) and the LiDAR origin in the body [m].
  Eigen::Matrix3d R_b_l = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_b_l_m = Eigen::Vector3d::Zero();
  void load(Config& cfg);  // keys: extrinsics.p_b_antenna_m, extrinsics.R_b_l_row_major, extrinsics.p_b_l_m
};

// The LiDAR of gil / lio: sensor geometry (for sweeps without per-point ring/time), sweep length, the
// features, the window and its update.
struct LidarRunOptions {
  LidarGeometry geometry;  // lidar.rings (0 = estimate), lidar.rotation_hz
  int min_features = 30;   // lidar.min_features
  FeatureOptions features;  // lidar.features.*
  LidarUpdateOptions update;  // lidar.update.*, lidar.match.*
  void load(Config& cfg);
};

struct RunConfig {
  RunOptions run;
  ExtrinsicsOptions extrinsics;
  InputOptions input;
  OutputOptions output;
  SignalPriorities signals;
  EphemerisOptions ephemeris;
  SppOptions spp;
  PppOptions ppp;
  EvalOptions eval;
  InsOptions ins;
  InsFilterOptions filter;
  PositionUpdateOptions lc;
  VehicleConstraintOptions vehicle;
  DopplerVelocityOptions doppler;
  DopplerUpdateOptions doppler_update;
  ImuInputOptions imu;
  LidarRunOptions lidar;
  RtOptions rt;  // gilnav rt
  FgoOptions fgo;  // fgo.* (modes fgo_ss, fgo_ds)

  // Which inputs the run reads: the factor graph's follow fgo.factors.*.
  bool fgo_gnss(const char* kind) const { return run.fgo_mode() && fgo.gnss_factors == kind; }

  // Reads every module's section and rejects unknown keys. Throws ConfigError naming key and file:line.
  static RunConfig load(Config& cfg);
};

// The options of the INS estimator (modes ppp_ins, lc_ins, ins_only) from a run's configuration, as
// `gilnav replay` builds it (also for tests and benchmarks that feed an InsEstimator themselves).
InsEstimatorOptions ins_estimator_options(const RunConfig& cfg);

}  // namespace gilnav
