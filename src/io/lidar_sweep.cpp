// read_point_cloud: .pcd (point_cloud.cpp), KITTI .bin and .ply readers (see lidar_sweep.hpp).
#include "gilnav/io/lidar_sweep.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "gilnav/core/error.hpp"
#include "point_fields.hpp"

namespace gilnav {
namespace {

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<PointXYZIRT> read_kitti_bin(const std::string& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) throw Error("cannot open " + path);
  const auto bytes = static_cast<std::size_t>(f.tellg());
  if (bytes % 16 != 0)
    throw ParseError(path, 0, "KITTI .bin size " + std::to_string(bytes) + " is not a multiple of 16 bytes (x y z reflectance float32): truncated");
  f.seekg(0);
  std::vector<float> buf(bytes / 4);
  f.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(bytes));
  if (static_cast<std::size_t>(f.gcount()) != bytes) throw ParseError(path, 0, "KITTI .bin read failed (truncated)");
  std::vector<PointXYZIRT> out(bytes / 16);
  for (std::size_t i = 0; i < out.size(); ++i) {  // little-endian hosts only (x86, ARM)
    out[i].x = buf[4 * i];
    out[i].y = buf[4 * i + 1];
    out[i].z = buf[4 * i + 2];
    out[i].intensity = buf[4 * i + 3];
  }
  return out;
}

// PLY (http://paulbourke.net/dataformats/ply/): the vertex element's scalar properties.
struct PlyProp {
  std::string name;
  int size = 4;
  char kind = 'f';  // f float, i signed, u unsigned
  int slot = -1;    // 0..2 xyz, 3 intensity, 4 ring, 5 time
};

bool ply_type(const std::string& t, int* size, char* kind) {
  static const struct {
    const char* name;
    int size;
    char kind;
  } types[] = {{"char", 1, 'i'},  {"int8", 1, 'i'},   {"uchar", 1, 'u'},   {"uint8", 1, 'u'},   {"short", 2, 'i'},
               {"int16", 2, 'i'}, {"ushort", 2, 'u'}, {"uint16", 2, 'u'},  {"int", 4, 'i'},     {"int32", 4, 'i'},
               {"uint", 4, 'u'},  {"uint32", 4, 'u'}, {"float", 4, 'f'},   {"float32", 4, 'f'}, {"double", 8, 'f'},
               {"float64", 8, 'f'}};
  for (const auto& x : types)
    if (t == x.name) {
      *size = x.size;
      *kind = x.kind;
      return true;
    }
  return false;
}

int ply_slot(const std::string& name) {
  const std::string n = lower(name);
  if (n == "x") return 0;
  if (n == "y") return 1;
  if (n == "z") return 2;
  if (n == "intensity" || n == "scalar_intensity" || n == "reflectance" || n == "scalar_reflectance" || n == "remission")
    return 3;
  if (n == "ring" || n == "scalar_ring" || n == "laser_id" || n == "scalar_laser_id") return 4;
  if (n == "time" || n == "t" || n == "scalar_time" || n == "timestamp_s") return 5;
  return -1;
}

double ply_binary_value(const unsigned char* p, const PlyProp& pr, bool big_endian) {
  return point_fields::decode(p, pr.size, pr.kind, big_endian);
}

using point_fields::assign;

std::vector<PointXYZIRT> read_ply(const std::string& path, bool* has_ring, bool* has_time) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("cannot open " + path);
  std::string line;
  int line_no = 0;
  auto next = [&]() {
    if (!std::getline(f, line)) throw ParseError(path, line_no, "PLY header ends before end_header");
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
  };
  next();
  if (line != "ply") throw ParseError(path, 1, "not a PLY file (first line '" + line + "')");
  std::string format;
  long long vertices = -1, skip_before = 0;  // ascii: lines of elements before the vertex element
  std::size_t skip_bytes_before = 0;
  std::vector<PlyProp> props;
  enum { kNone, kBefore, kVertex, kAfter } state = kNone;
  long long cur_count = 0;
  std::size_t cur_bytes = 0;
  bool before_has_list = false;
  for (;;) {
    next();
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "end_header") break;
    if (key.empty() || key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      std::string ver;
      ss >> format >> ver;
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
        throw ParseError(path, line_no, "unknown PLY format '" + format + "'");
    } else if (key == "element") {
      if (state == kBefore) {
        skip_before += cur_count;
        skip_bytes_before += cur_bytes * static_cast<std::size_t>(cur_count);
      }
      std::string name;
      long long n = -1;
      if (!(ss >> name >> n) || n < 0) throw ParseError(path, line_no, "bad PLY element line '" + line + "'");
      if (name == "vertex") {
        state = kVertex;
        vertices = n;
      } else {
        state = state == kNone || state == kBefore ? kBefore : kAfter;
        cur_count = n;
        cur_bytes = 0;
      }
    } else if (key == "property") {
      std::string type, name;
      ss >> type;
      if (type == "list") {
        if (state == kVertex) throw ParseError(path, line_no, "PLY vertex list properties are not supported");
        if (state == kBefore) before_has_list = true;
        continue;
      }
      ss >> name;
      PlyProp pr;
      if (!ply_type(type, &pr.size, &pr.kind) || name.empty())
        throw ParseError(path, line_no, "bad PLY property line '" + line + "'");
      if (state == kVertex) {
        pr.name = name;
        pr.slot = ply_slot(name);
        props.push_back(pr);
      } else if (state == kBefore) {
        cur_bytes += static_cast<std::size_t>(pr.size);
      } else if (state == kNone) {
        throw ParseError(path, line_no, "PLY property before any element");
      }
    } else {
      throw ParseError(path, line_no, "unexpected PLY header line '" + line + "'");
    }
  }
  if (format.empty()) throw ParseError(path, line_no, "PLY header without a format line");
  if (vertices < 0) throw ParseError(path, line_no, "PLY without a vertex element");
  bool have[6] = {false, false, false, false, false, false};
  std::size_t record = 0;
  for (const auto& p : props) {
    if (p.slot >= 0) have[p.slot] = true;
    record += static_cast<std::size_t>(p.size);
  }
  if (!have[0] || !have[1] || !have[2]) throw ParseError(path, line_no, "PLY vertex element without x y z");
  *has_ring = have[4];
  *has_time = have[5];
  std::vector<PointXYZIRT> out(static_cast<std::size_t>(vertices));
  if (format == "ascii") {
    for (long long k = 0; k < skip_before; ++k) {
      if (!std::getline(f, line)) throw ParseError(path, line_no, "PLY data truncated before the vertices");
      ++line_no;
    }
    for (std::size_t k = 0; k < out.size(); ++k) {
      if (!std::getline(f, line))
        throw ParseError(path, line_no, "PLY ascii data ends after " + std::to_string(k) + " of " + std::to_string(out.size()) + " vertices");
      ++line_no;
      std::istringstream ss(line);
      for (const auto& p : props) {
        std::string tok;
        if (!(ss >> tok)) throw ParseError(path, line_no, "PLY vertex with too few values");
        if (p.slot < 0) continue;
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        if (end == tok.c_str() || *end != '\0') throw ParseError(path, line_no, "bad number '" + tok + "'");
        assign(out[k], p.slot, v);
      }
    }
  } else {
    if (before_has_list) throw ParseError(path, 0, "binary PLY with list properties before the vertices is not supported");
    const bool big = format == "binary_big_endian";
    f.ignore(static_cast<std::streamsize>(skip_bytes_before));
    std::vector<unsigned char> buf(record * out.size());
    f.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
    if (static_cast<std::size_t>(f.gcount()) != buf.size())
      throw ParseError(path, 0, "PLY binary data truncated (" + std::to_string(f.gcount()) + " of " + std::to_string(buf.size()) +
                                    " vertex bytes)");
    for (std::size_t k = 0; k < out.size(); ++k) {
      std::size_t off = k * record;
      for (const auto& p : props) {
        if (p.slot >= 0) assign(out[k], p.slot, ply_binary_value(&buf[off], p, big));
        off += static_cast<std::size_t>(p.size);
      }
    }
  }
  return out;
}

}  // namespace

LidarSweep read_point_cloud(const std::string& path, int* dropped) {
  const auto dot = path.find_last_of('.');
  const std::string ext = dot == std::string::npos ? std::string() : lower(path.substr(dot + 1));
  LidarSweep sweep;
  sweep.source = path;
  if (ext == "pcd")
    sweep.points = read_pcd(path, &sweep.has_ring, &sweep.has_time);
  else if (ext == "bin")
    sweep.points = read_kitti_bin(path);
  else if (ext == "ply")
    sweep.points = read_ply(path, &sweep.has_ring, &sweep.has_time);
  else
    throw Error(path + ": unknown point-cloud extension '" + ext + "' (.pcd, .bin (KITTI), .ply)");
  auto& pts = sweep.points;
  const auto bad = [](const PointXYZIRT& p) {
    return !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(p.time) || !std::isfinite(p.intensity);
  };
  const auto it = std::remove_if(pts.begin(), pts.end(), bad);
  const int n_bad = static_cast<int>(pts.end() - it);
  pts.erase(it, pts.end());
  if (dropped) *dropped = n_bad;
  if (sweep.has_time) {
    float tmax = 0.0f;
    for (const auto& p : pts) tmax = std::max(tmax, p.time);
    if (tmax > 0) sweep.duration_s = tmax;
  }
  return sweep;
}

}  // namespace gilnav
