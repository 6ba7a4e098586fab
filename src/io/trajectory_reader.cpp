// Format dispatch for trajectory files.
#include "gilnav/core/error.hpp"
#include "gilnav/io/text_file.hpp"
#include "gilnav/io/trajectory.hpp"

namespace gilnav {

TrajectoryFormat parse_trajectory_format(const std::string& name) {
  if (name == "auto") return TrajectoryFormat::Auto;
  if (name == "csv") return TrajectoryFormat::Csv;
  if (name == "tum") return TrajectoryFormat::Tum;
  if (name == "pos") return TrajectoryFormat::RtklibPos;
  if (name == "urbannav") return TrajectoryFormat::UrbanNavTruth;
  throw Error("unknown trajectory format '" + name + "' (auto, csv, tum, pos, urbannav)");
}

namespace {

TrajectoryFormat detect(const std::string& path) {
  TextFile f(path);
  std::string line;
  bool any = false;
  while (f.getline(line)) {
    any = true;
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (line.rfind("week,tow", 0) == 0) return TrajectoryFormat::Csv;
    if (line[0] == '%') return TrajectoryFormat::RtklibPos;
    if (line.find("GPSTime") != std::string::npos && line.find("UTCTime") != std::string::npos) return TrajectoryFormat::UrbanNavTruth;
    if (line[0] == '#') {
      if (line.find("TUM") != std::string::npos || line.find("origin_ecef") != std::string::npos) return TrajectoryFormat::Tum;
      continue;
    }
    throw ParseError(path, f.line_number(),
                     "cannot tell the trajectory format (expected a 'week,tow,...' CSV header, an RTKLIB '%' header, "
                     "a TUM file with '# origin_ecef', or an UrbanNav truth header); name it with --format");
  }
  throw ParseError(path, 0, any ? "file has only blank lines" : "empty file");
}

}  // namespace

Trajectory read_trajectory(const std::string& path, TrajectoryFormat format) {
  if (format == TrajectoryFormat::Auto) format = detect(path);
  switch (format) {
    case TrajectoryFormat::Csv: return read_trajectory_csv(path);
    case TrajectoryFormat::Tum: return read_trajectory_tum(path);
    case TrajectoryFormat::RtklibPos: return read_rtklib_pos(path);
    case TrajectoryFormat::UrbanNavTruth: return read_urbannav_truth(path);
    default: break;
  }
  throw Error(path + ": no reader for this format");
}

}  // namespace gilnav
