// Trajectories: what estimators write and what `gilnav eval` compares.
//
// Files the project writes (a contract later benchmarks read):
//   trajectory.csv  comma-separated, one header line naming the columns:
//                   week,tow,x_ecef,y_ecef,z_ecef,lat_deg,lon_deg,h_m            (always; GPST, metres)
//                   [,vx_ecef,vy_ecef,vz_ecef]                                   (m/s, where estimated)
//                   [,roll_deg,pitch_deg,heading_deg]                           (FRD body w.r.t. NED)
//                   [,sd_e,sd_n,sd_u]                                           (m, 1 sigma)
//                   [,sd_ve,sd_vn,sd_vu]                                        (m/s, 1 sigma)
//                   [,sd_roll_deg,sd_pitch_deg,sd_heading_deg]
//                   ,status,num_sats                                            (always)
//                   Readers need only week,tow,x_ecef,y_ecef,z_ecef (what evo and other tools write). A
//                   missing status column or an empty status cell is "unknown" (the epoch is used); only
//                   an explicit 0 is "no solution".
//   TUM             "t tx ty tz qx qy qz qw": t absolute GPST seconds since 1980-01-06, position and
//                   orientation (body FRD -> ENU) in a local ENU frame whose origin is a comment line.
//   KITTI           12 numbers per line (3x4 [R|t] row-major, same ENU frame), times in a sidecar file.
// Readers: the CSV above, TUM with that origin comment, RTKLIB .pos (xyz or llh, GPST/UTC, week/tow or
// calendar time), the UrbanNav SPAN-CPT ground truth (NovAtel Inertial Explorer export, with or without
// its two header lines). Every number is range-checked (bounds below): a value outside them, or a time
// beyond GpsTime's range, is a ParseError naming file:line, never an infinity in the results.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "gilnav/core/rotation.hpp"
#include "gilnav/core/time.hpp"

namespace gilnav {

// Solution status, RTKLIB's Q convention extended for the fusion modes.
enum class SolutionStatus : int {
  Unknown = -1,  // the file does not say (TUM, a CSV without status): the epoch is used
  None = 0,      // no solution: the epoch is not used
  Fix = 1,
  Float = 2,
  Sbas = 3,
  Dgps = 4,
  Single = 5,
  Ppp = 6,
  DeadReckoning = 7,  // INS/LiDAR only, no GNSS update at this epoch
};

struct TrajectoryEpoch {
  GpsTime t;
  Eigen::Vector3d p_ecef = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> v_ecef;
  std::optional<Euler> attitude;            // FRD body w.r.t. local NED at p_ecef
  std::optional<Eigen::Vector3d> sd_enu;    // position 1-sigma [m]
  std::optional<Eigen::Vector3d> sd_v_enu;  // velocity 1-sigma [m/s]
  std::optional<Eigen::Vector3d> sd_att;    // roll/pitch/heading 1-sigma [rad]
  SolutionStatus status = SolutionStatus::None;
  int num_sats = -1;  // -1: unknown
};

// The epoch's sd from ECEF covariances (R_n_e: NED from ECEF at the epoch): position and velocity in ENU;
// the attitude error (ECEF, left perturbation) about the forward and right horizontal axes and the local
// down of the epoch's heading (small angles on a nearly level vehicle; needs e.attitude). A null matrix
// leaves that sd as it is; a non-finite result clears all three.
void set_sd_from_ecef(TrajectoryEpoch& e, const Eigen::Matrix3d& R_n_e, const Eigen::Matrix3d* P_pos, const Eigen::Matrix3d* P_vel,
                      const Eigen::Matrix3d* P_att);

struct Trajectory {
  std::string source;  // file it was read from, for messages
  std::vector<TrajectoryEpoch> epochs;
  std::vector<std::string> warnings;  // from the reader: records skipped, a cut-off last line (file:line)
};

// Plausibility bounds of the readers (a value beyond them is a ParseError naming file:line).
constexpr double kMaxAbsEcefM = 1.0e8;         // |x|, |y|, |z| (GEO is at 4.2e7 m)
constexpr double kMaxAbsHeightM = 1.0e8;       // ellipsoidal height, and TUM/KITTI local ENU coordinates
constexpr double kMaxAbsVelocityMps = 1.0e5;   // each velocity component
constexpr double kMaxAbsAngleDeg = 360.0;      // roll, pitch, heading; longitude (latitude: 90)
constexpr double kMaxStdDev = 1.0e8;           // standard deviations, in their unit (m, m/s, deg)

enum class TrajectoryFormat { Auto, Csv, Tum, RtklibPos, UrbanNavTruth };

// Parses "auto", "csv", "tum", "pos", "urbannav"; throws Error otherwise.
TrajectoryFormat parse_trajectory_format(const std::string& name);

// Reads a trajectory; Auto picks the format from the content (a headerless UrbanNav export by its 20
// numeric columns). Throws ParseError (file:line) for a malformed line, a non-finite or out-of-range
// value, an empty file, or time not strictly increasing (backwards or duplicate stamps).
Trajectory read_trajectory(const std::string& path, TrajectoryFormat format = TrajectoryFormat::Auto);
Trajectory read_trajectory_csv(const std::string& path);
Trajectory read_trajectory_tum(const std::string& path);
Trajectory read_rtklib_pos(const std::string& path);
Trajectory read_urbannav_truth(const std::string& path);

// Writers. Columns/fields present in any epoch are written for all epochs (empty CSV cells where an
// epoch lacks them; an Unknown status is an empty cell). Throw Error naming the file and the system's
// reason when it cannot be opened or written (a full disk included).
void write_trajectory_csv(const std::string& path, const Trajectory& traj);
// origin_ecef: the ENU origin (the first epoch's position when not given).
void write_trajectory_tum(const std::string& path, const Trajectory& traj,
                          std::optional<Eigen::Vector3d> origin_ecef = std::nullopt);
void write_trajectory_kitti(const std::string& path, const std::string& times_path, const Trajectory& traj,
                            std::optional<Eigen::Vector3d> origin_ecef = std::nullopt);

// Orientation of the FRD body in the ENU frame at origin (for TUM/KITTI); identity when no attitude.
Eigen::Matrix3d R_enu0_body(const TrajectoryEpoch& e, const Eigen::Vector3d& origin_ecef);

// Checks strictly increasing time; throws ParseError naming the file and the offending record index.
void check_time_order(const Trajectory& traj, const std::vector<int>& line_numbers);

}  // namespace gilnav
