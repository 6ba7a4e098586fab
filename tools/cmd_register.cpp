// gilnav register: scan-to-scan registration of two point clouds (lidar/scan_registration.hpp).
//
//   gilnav register --source A --target B [--init FILE] [--json]
// Prints T_target_source (4x4: x_target = T x_source) and its 6x6 covariance (left perturbation in the
// target frame, [dtheta rad, dp m]). --init FILE: the starting T_target_source as 16 numbers (4x4
// row-major) or 12 numbers (3x4 row-major [R | t], KITTI pose style), separated by white space or commas;
// '#' starts a comment. Exit status 0 when converged, 1 on an error or when the registration did not
// converge (the result is printed all the same).
#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/io/lidar_sweep.hpp"
#include "gilnav/io/output_file.hpp"
#include "gilnav/lidar/scan_registration.hpp"

namespace gilnav::cli {
namespace {

Eigen::Matrix4d read_init(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw Error("cannot open --init file " + path);
  std::vector<double> v;
  std::string line;
  int line_no = 0;
  while (std::getline(f, line)) {
    ++line_no;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    for (auto& c : line)
      if (c == ',') c = ' ';
    std::istringstream ss(line);
    std::string tok;
    while (ss >> tok) {
      char* end = nullptr;
      const double x = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0' || !std::isfinite(x)) throw ParseError(path, line_no, "bad number '" + tok + "'");
      v.push_back(x);
    }
  }
  if (v.size() != 16 && v.size() != 12)
    throw ParseError(path, 0, "expected 16 (4x4) or 12 (3x4) numbers, found " + std::to_string(v.size()));
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int r = 0; r < (v.size() == 16 ? 4 : 3); ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = v[static_cast<std::size_t>(4 * r + c)];
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() < 0)
    throw ParseError(path, 0, "the rotation part is not a rotation (R R' != I within 1e-3, or det < 0)");
  if (v.size() == 16 && (T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
    throw ParseError(path, 0, "the last row of the 4x4 matrix must be 0 0 0 1");
  return T;
}

}  // namespace

Action add_register_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("register", "Scan-to-scan registration of two point clouds (.pcd, .bin KITTI, .ply)");
  struct Args {
    std::string source, target, init;
    bool json = false;
    RegistrationOptions opt;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--source", a->source, "Source point cloud (moved onto the target)")->required();
  cmd->add_option("--target", a->target, "Target point cloud")->required();
  cmd->add_option("--init", a->init,
                  "Initial T_target_source: a file with 16 numbers (4x4 row-major) or 12 (3x4 [R|t] row-major)");
  cmd->add_option("--source-voxel-m", a->opt.source_voxel_m, "Source voxel grid [m]")->check(CLI::PositiveNumber);
  cmd->add_option("--target-voxel-m", a->opt.target_voxel_m, "Target voxel grid [m]")->check(CLI::PositiveNumber);
  cmd->add_option("--min-range-m", a->opt.min_range_m, "Points nearer than this to their scan's origin are not used [m]")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-range-m", a->opt.max_range_m, "Points farther than this are not used [m]")->check(CLI::PositiveNumber);
  cmd->add_flag("--json", a->json, "Print one JSON object");
  return [a]() {
    const Eigen::Matrix4d init = a->init.empty() ? Eigen::Matrix4d::Identity() : read_init(a->init);
    int dropped_s = 0, dropped_t = 0;
    const LidarSweep src = read_point_cloud(a->source, &dropped_s);
    const LidarSweep tgt = read_point_cloud(a->target, &dropped_t);
    const RegistrationResult r = register_scans(src.points, tgt.points, init, a->opt);
    if (dropped_s > 0) std::fprintf(stderr, "gilnav register: %s: %d non-finite points dropped\n", a->source.c_str(), dropped_s);
    if (dropped_t > 0) std::fprintf(stderr, "gilnav register: %s: %d non-finite points dropped\n", a->target.c_str(), dropped_t);
    std::ostringstream out;
    if (a->json) {
      nlohmann::json j;
      j["T_target_source"] = nlohmann::json::array();
      for (int i = 0; i < 4; ++i) {
        auto row = nlohmann::json::array();
        for (int c = 0; c < 4; ++c) row.push_back(r.T_target_source(i, c));
        j["T_target_source"].push_back(row);
      }
      j["covariance"] = nlohmann::json::array();
      for (int i = 0; i < 6; ++i) {
        auto row = nlohmann::json::array();
        for (int c = 0; c < 6; ++c) row.push_back(r.covariance(i, c));
        j["covariance"].push_back(row);
      }
      j["iterations"] = r.iterations;
      j["inliers"] = r.inliers;
      j["converged"] = r.converged;
      j["rms_m"] = r.rms_m;
      j["source_points"] = r.source_points;
      j["target_points"] = r.target_points;
      j["message"] = r.message;
      out << j.dump() << "\n";
    } else {
      char buf[256];
      out << "T_target_source (x_target = T x_source):\n";
      for (int i = 0; i < 4; ++i) {
        std::snprintf(buf, sizeof buf, "%14.9f %14.9f %14.9f %14.9f\n", r.T_target_source(i, 0), r.T_target_source(i, 1),
                      r.T_target_source(i, 2), r.T_target_source(i, 3));
        out << buf;
      }
      out << "covariance [dtheta rad, dp m] (left perturbation, target frame):\n";
      for (int i = 0; i < 6; ++i) {
        for (int c = 0; c < 6; ++c) {
          std::snprintf(buf, sizeof buf, "%s%12.4e", c ? " " : "", r.covariance(i, c));
          out << buf;
        }
        out << "\n";
      }
      std::snprintf(buf, sizeof buf, "iterations %d, inliers %d of %d source points, rms %.4f m, %s\n", r.iterations, r.inliers,
                    r.source_points, r.rms_m, r.message.c_str());
      out << buf;
    }
    write_stdout_checked(out.str());
    if (!r.converged) {
      std::fprintf(stderr, "gilnav register: not converged: %s\n", r.message.c_str());
      return 1;
    }
    return 0;
  };
}

}  // namespace gilnav::cli
