#include "gilnav/io/imu_file.hpp"

#include <cstdio>
#include <memory>

#include "gilnav/core/error.hpp"
#include "gilnav/io/text_fields.hpp"
#include "gilnav/io/text_file.hpp"

namespace gilnav {
namespace {

constexpr const char* kHeader = "week,tow,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_m_s,dv_y_m_s,dv_z_m_s";
constexpr const char* kNames[8] = {"week", "tow", "dtheta_x_rad", "dtheta_y_rad", "dtheta_z_rad", "dv_x_m_s", "dv_y_m_s", "dv_z_m_s"};

struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};

}  // namespace

ImuData read_imu_file(const std::string& path) {
  TextFile file(path);
  ImuData data;
  data.source = path;
  std::string line;
  std::vector<std::string_view> f;
  bool header = false;
  while (file.getline(line)) {
    const std::string_view tl = trim(line);
    if (tl.empty() || tl.front() == '#') continue;
    const int ln = file.line_number();
    split_fields(tl, ',', f);
    if (!header) {
      if (f.size() != 8) throw ParseError(path, ln, std::string("expected the header line '") + kHeader + "'");
      for (int i = 0; i < 8; ++i)
        if (f[i] != kNames[i])
          throw ParseError(path, ln, "header column " + std::to_string(i + 1) + " is '" + std::string(f[i]) + "', expected '" + kNames[i] + "'");
      header = true;
      continue;
    }
    if (f.size() != 8) throw ParseError(path, ln, "expected 8 comma-separated fields, got " + std::to_string(f.size()));
    int week = 0;
    if (!parse_int(f[0], week) || week < 0) throw ParseError(path, ln, "column 'week': not a GPS week: '" + std::string(f[0]) + "'");
    double v[8] = {};
    for (int i = 1; i < 8; ++i)
      if (!parse_number(f[i], v[i]))
        throw ParseError(path, ln, std::string("column '") + kNames[i] + "': not a finite number: '" + std::string(f[i]) + "'");
    if (v[1] < 0.0 || v[1] >= kSecondsPerWeek) throw ParseError(path, ln, "column 'tow' out of [0, 604800)");
    ImuRecord r;
    r.t = GpsTime::from_week_tow(week, v[1]);
    r.dtheta_b = Eigen::Vector3d(v[2], v[3], v[4]);
    r.dv_b = Eigen::Vector3d(v[5], v[6], v[7]);
    if (!data.records.empty()) {
      const double dt = r.t - data.records.back().t;
      if (dt == 0.0) throw ParseError(path, ln, "duplicate time stamp " + to_string(r.t, 6) + " GPST");
      if (dt < 0.0) throw ParseError(path, ln, "time goes backwards by " + std::to_string(-dt) + " s (to " + to_string(r.t, 6) + " GPST)");
      r.dt = dt;
    }
    data.records.push_back(r);
  }
  if (!header) throw ParseError(path, 0, std::string("empty file (expected the header line '") + kHeader + "')");
  if (data.records.empty()) throw ParseError(path, file.line_number(), "no records after the header");
  if (data.records.size() > 1) data.records[0].dt = data.records[1].dt;
  return data;
}

void write_imu_file(const std::string& path, const std::vector<ImuRecord>& records) {
  std::unique_ptr<FILE, FileCloser> f(std::fopen(path.c_str(), "w"));
  if (!f) throw Error(path + ": cannot open for writing");
  std::fprintf(f.get(),
               "# gilnav IMU file: GPST; body FRD; increments of w_ib_b [rad] and f_b [m/s] over (previous tow, tow]\n%s\n",
               kHeader);
  for (const ImuRecord& r : records)
    std::fprintf(f.get(), "%d,%.9f,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", r.t.week(), r.t.tow(), r.dtheta_b.x(), r.dtheta_b.y(),
                 r.dtheta_b.z(), r.dv_b.x(), r.dv_b.y(), r.dv_b.z());
  if (std::ferror(f.get())) throw Error(path + ": write failed");
}

}  // namespace gilnav
