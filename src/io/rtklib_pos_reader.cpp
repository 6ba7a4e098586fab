// RTKLIB solution files (.pos): '%' header lines, then one solution per line in xyz-ecef or llh form,
// time as "week tow" or "yyyy/mm/dd hh:mm:ss.sss", time system GPST or UTC (column header says which).
#include <Eigen/Dense>
#include <cmath>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/io/text_fields.hpp"
#include "gilnav/io/text_file.hpp"
#include "gilnav/io/trajectory.hpp"

namespace gilnav {
namespace {

// RTKLIB writes covariances as sign(c) * sqrt(|c|).
double signed_sq(double v) { return v < 0 ? -v * v : v * v; }

bool parse_calendar(std::string_view date, std::string_view time, CalendarTime& c) {
  int y, mo, d, h, mi;
  double s;
  if (std::sscanf(std::string(date).c_str(), "%d/%d/%d", &y, &mo, &d) != 3) return false;
  if (std::sscanf(std::string(time).c_str(), "%d:%d:%lf", &h, &mi, &s) != 3) return false;
  if (mo < 1 || mo > 12 || d < 1 || d > 31 || h < 0 || h > 23 || mi < 0 || mi > 59 || s < 0 || s >= 61) return false;
  c = CalendarTime{y, mo, d, h, mi, s};
  return true;
}

}  // namespace

Trajectory read_rtklib_pos(const std::string& path) {
  TextFile file(path);
  Trajectory traj;
  traj.source = path;
  std::string line;
  std::vector<std::string_view> f;
  std::vector<int> lines;
  bool llh = false, utc = false, header_seen = false;
  while (file.getline(line)) {
    const int ln = file.line_number();
    const std::string_view s = trim(line);
    if (s.empty()) continue;
    if (s.front() == '%') {
      if (s.find("latitude(") != std::string_view::npos) llh = true, header_seen = true;
      if (s.find("x-ecef(") != std::string_view::npos) llh = false, header_seen = true;
      if (s.find("  UTC ") != std::string_view::npos || s.find("%  UTC") != std::string_view::npos) utc = true;
      if (s.find("latitude(d'\")") != std::string_view::npos)
        throw ParseError(path, ln, "degree-minute-second positions are not supported (write RTKLIB output with out-degform=deg)");
      continue;
    }
    split_fields(s, ' ', f);
    // Time: either "week tow" or "date time".
    TrajectoryEpoch e;
    const bool calendar = !f.empty() && f[0].find('/') != std::string_view::npos;
    if (f.size() < 7) throw ParseError(path, ln, "too few fields for a solution line");
    if (calendar) {
      CalendarTime c;
      if (!parse_calendar(f[0], f[1], c)) throw ParseError(path, ln, "malformed date/time '" + std::string(f[0]) + " " + std::string(f[1]) + "'");
      e.t = utc ? gpst_from_utc(c) : gpst_from_calendar(c);
    } else {
      int week = 0;
      double tow = 0.0;
      if (!parse_int(f[0], week) || !parse_number(f[1], tow) || week < 0 || tow < 0 || tow >= kSecondsPerWeek)
        throw ParseError(path, ln, "malformed 'week tow' time");
      e.t = GpsTime::from_week_tow(week, tow);
      if (utc) {  // UTC given as week/tow: shift to GPST
        const GpsTime naive = e.t;
        e.t = naive + gps_minus_utc(naive + 18.0);
      }
    }
    double v[3];
    for (int i = 0; i < 3; ++i)
      if (!parse_number(f[2 + i], v[i])) throw ParseError(path, ln, "position field " + std::to_string(i + 1) + " is not a number: '" + std::string(f[2 + i]) + "'");
    int q = 0, ns = 0;
    if (!parse_int(f[5], q) || q < 0 || q > 7) throw ParseError(path, ln, "quality flag Q is not 0..7");
    if (!parse_int(f[6], ns)) throw ParseError(path, ln, "number of satellites is not an integer");
    e.status = static_cast<SolutionStatus>(q);
    e.num_sats = ns;
    if (llh) {
      e.p_ecef = ecef_from_geodetic(Geodetic{v[0] * kDegToRad, v[1] * kDegToRad, v[2]});
    } else {
      e.p_ecef = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    double sd[6];
    bool have_sd = f.size() >= 13;
    for (int i = 0; have_sd && i < 6; ++i) have_sd = parse_number(f[7 + i], sd[i]);
    if (have_sd) {
      const Geodetic g = geodetic_from_ecef(e.p_ecef);
      if (llh) {  // sdn sde sdu sdne sdeu sdun
        e.sd_enu = Eigen::Vector3d(std::abs(sd[1]), std::abs(sd[0]), std::abs(sd[2]));
      } else {  // sdx sdy sdz sdxy sdyz sdzx
        Eigen::Matrix3d P;
        P << sd[0] * sd[0], signed_sq(sd[3]), signed_sq(sd[5]),  //
            signed_sq(sd[3]), sd[1] * sd[1], signed_sq(sd[4]),   //
            signed_sq(sd[5]), signed_sq(sd[4]), sd[2] * sd[2];
        const Eigen::Matrix3d R = R_enu_ecef(g.lat, g.lon);
        e.sd_enu = (R * P * R.transpose()).diagonal().cwiseMax(0.0).cwiseSqrt();
      }
    }
    traj.epochs.push_back(e);
    lines.push_back(ln);
  }
  if (traj.epochs.empty())
    throw ParseError(path, file.line_number(), header_seen ? "no solutions after the header" : "empty file: no RTKLIB solutions");
  check_time_order(traj, lines);
  return traj;
}

}  // namespace gilnav
