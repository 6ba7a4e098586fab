// UrbanNav ground truth: NovAtel Inertial Explorer export of the SPAN-CPT solution, whitespace separated,
// two header lines, columns
//   UTCTime Week GPSTime Lat(D M S) Lon(D M S) H-Ell VelBdyX VelBdyY VelBdyZ AccBdyX AccBdyY AccBdyZ Roll Pitch Heading Q
// The SPAN body frame is x right, y forward, z up; IE's attitude is azimuth (clockwise from north),
// pitch about the right axis (nose up positive) and roll about the forward axis, applied as
// R_enu_rfu = Rz(-azimuth) Rx(pitch) Ry(roll). They are converted here to the project's convention
// (FRD body w.r.t. NED) and the body velocity to ECEF.
#include <Eigen/Geometry>
#include <cmath>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/io/text_fields.hpp"
#include "gilnav/io/text_file.hpp"
#include "gilnav/io/trajectory.hpp"

namespace gilnav {
namespace {

// Swaps x/y and flips z: maps ENU <-> NED and RFU <-> FRD (its own inverse).
Eigen::Matrix3d axis_swap() {
  Eigen::Matrix3d P;
  P << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return P;
}

bool parse_dms(std::string_view d, std::string_view m, std::string_view s, double& deg) {
  double dd, mm, ss;
  if (!parse_number(d, dd) || !parse_number(m, mm) || !parse_number(s, ss)) return false;
  if (mm < 0 || mm >= 60 || ss < 0 || ss >= 60) return false;
  const bool negative = trim(d).front() == '-';
  deg = (negative ? -1.0 : 1.0) * (std::abs(dd) + mm / 60.0 + ss / 3600.0);
  return true;
}

}  // namespace

Trajectory read_urbannav_truth(const std::string& path) {
  TextFile file(path);
  Trajectory traj;
  traj.source = path;
  std::string line;
  std::vector<std::string_view> f;
  std::vector<int> lines;
  const Eigen::Matrix3d P = axis_swap();
  while (file.getline(line)) {
    const int ln = file.line_number();
    const std::string_view s = trim(line);
    if (s.empty()) continue;
    if (ln <= 2) {
      if (ln == 1 && s.find("GPSTime") == std::string_view::npos)
        throw ParseError(path, ln, "not an UrbanNav/Inertial Explorer truth file (no 'GPSTime' in the header)");
      continue;
    }
    split_fields(s, ' ', f);
    if (f.size() != 20) throw ParseError(path, ln, "expected 20 fields, got " + std::to_string(f.size()));
    double v[20];
    for (int i : {1, 2, 9, 10, 11, 12, 16, 17, 18})
      if (!parse_number(f[i], v[i])) throw ParseError(path, ln, "field " + std::to_string(i + 1) + " is not a number: '" + std::string(f[i]) + "'");
    double lat, lon;
    if (!parse_dms(f[3], f[4], f[5], lat) || !parse_dms(f[6], f[7], f[8], lon))
      throw ParseError(path, ln, "malformed latitude/longitude (D M S)");
    int q = 0;
    if (!parse_int(f[19], q)) throw ParseError(path, ln, "quality field is not an integer");
    TrajectoryEpoch e;
    e.t = GpsTime::from_week_tow(static_cast<int>(v[1]), v[2]);
    const Geodetic g{lat * kDegToRad, lon * kDegToRad, v[9]};
    e.p_ecef = ecef_from_geodetic(g);
    const double az = v[18] * kDegToRad, pitch = v[17] * kDegToRad, roll = v[16] * kDegToRad;
    const Eigen::Matrix3d R_enu_rfu = (Eigen::AngleAxisd(-az, Eigen::Vector3d::UnitZ()) *
                                       Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
                                       Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitY()))
                                          .toRotationMatrix();
    e.attitude = euler_from_R_n_b(P * R_enu_rfu * P);
    e.v_ecef = R_enu_ecef(g.lat, g.lon).transpose() * (R_enu_rfu * Eigen::Vector3d(v[10], v[11], v[12]));
    // IE quality 1 (best) .. 6; kept as a fix/float-like status for display only.
    e.status = q <= 1 ? SolutionStatus::Fix : SolutionStatus::Float;
    traj.epochs.push_back(e);
    lines.push_back(ln);
  }
  if (traj.epochs.empty()) throw ParseError(path, file.line_number(), "empty file: no truth epochs");
  check_time_order(traj, lines);
  return traj;
}

}  // namespace gilnav
