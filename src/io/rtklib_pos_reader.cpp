// RTKLIB solution files (.pos): '%' header lines, then one solution per line in xyz-ecef or llh form,
// time as "week tow" or "yyyy/mm/dd hh:mm:ss.sss", time system GPST or UTC (column header says which).
// Velocities (RTKLIB's "output velocity" option) are read where the column header names them: after
// age/ratio, "vn(m/s) ve(m/s) vu(m/s) sdvn sdve sdvu sdvne sdveu sdvun" (llh form; local north/east/up at
// the solution) or "vx(m/s) vy(m/s) vz(m/s) sdvx sdvy sdvz sdvxy sdvyz sdvzx" (xyz form, ECEF). Without a
// column header velocities are not guessed from the field count. The llh form's correlation terms
// (sdne/sdeu/sdun of the position, sdvne/sdveu/sdvun of the velocity) are not kept: TrajectoryEpoch holds
// only the ENU standard deviations. The xyz form's cross terms are used to rotate the covariance to ENU
// (of which the diagonal is kept). Velocity sigmas that are all zero mean "not given" (no sd_v_enu).
#include <Eigen/Dense>
#include <cmath>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/io/text_fields.hpp"
#include "gilnav/io/text_file.hpp"
#include "gilnav/io/trajectory.hpp"
#include "trajectory_parse.hpp"

namespace gilnav {
namespace {

// RTKLIB writes covariances as sign(c) * sqrt(|c|).
double signed_sq(double v) { return v < 0 ? -v * v : v * v; }

// ENU standard deviations (the diagonal of R P R^T) of an ECEF covariance as RTKLIB writes it: sdx sdy
// sdz and the signed square roots of the xy, yz, zx terms. R: ENU <- ECEF.
Eigen::Vector3d enu_sigmas_from_ecef(double sx, double sy, double sz, double sxy, double syz, double szx, const Eigen::Matrix3d& R) {
  Eigen::Matrix3d P;
  P << sx * sx, signed_sq(sxy), signed_sq(szx),  //
      signed_sq(sxy), sy * sy, signed_sq(syz),   //
      signed_sq(szx), signed_sq(syz), sz * sz;
  return (R * P * R.transpose()).diagonal().cwiseMax(0.0).cwiseSqrt();
}

// "yyyy/mm/dd" "hh:mm:ss.sss", each part a full-field number (no sscanf: an overlong year is no
// overflow), the year within GpsTime's range.
bool parse_calendar(std::string_view date, std::string_view time, CalendarTime& c) {
  std::vector<std::string_view> d, t;
  split_fields(date, '/', d);
  split_fields(time, ':', t);
  if (d.size() != 3 || t.size() != 3) return false;
  int y, mo, dd, h, mi;
  double s;
  if (!parse_int(d[0], y) || !parse_int(d[1], mo) || !parse_int(d[2], dd) || !parse_int(t[0], h) || !parse_int(t[1], mi) ||
      !parse_number(t[2], s))
    return false;
  if (y < 1900 || y > 4000 || mo < 1 || mo > 12 || dd < 1 || dd > 31 || h < 0 || h > 23 || mi < 0 || mi > 59 || s < 0 || s >= 61)
    return false;
  c = CalendarTime{y, mo, dd, h, mi, s};
  return true;
}

// Fields a solution line has under a column header: one per column name after the '%', plus one
// because the time column ("GPST", "UTC") holds two fields (week tow, or date time).
int fields_under_header(std::string_view header) {
  std::vector<std::string_view> f;
  split_fields(header.substr(1), ' ', f);
  return static_cast<int>(f.size()) + 1;
}

// Where the column header puts the velocity and its standard deviations (field indices of a solution
// line; -1: absent). Column k of the header (k >= 1, after the two-field time) is field k + 1.
struct VelocityColumns {
  int v[3] = {-1, -1, -1};       // vn ve vu, or vx vy vz
  int sd[3] = {-1, -1, -1};      // sdvn sdve sdvu, or sdvx sdvy sdvz
  int cross[3] = {-1, -1, -1};   // sdvxy sdvyz sdvzx (xyz form only)
  bool enu = false;              // vn/ve/vu (local frame) rather than vx/vy/vz (ECEF)
  bool has_velocity() const { return v[0] >= 0 && v[1] >= 0 && v[2] >= 0; }
  bool has_sd() const { return sd[0] >= 0 && sd[1] >= 0 && sd[2] >= 0; }
  bool has_cross() const { return cross[0] >= 0 && cross[1] >= 0 && cross[2] >= 0; }
};

VelocityColumns velocity_columns(std::string_view header) {
  std::vector<std::string_view> f;
  split_fields(header.substr(1), ' ', f);
  VelocityColumns c;
  for (size_t k = 1; k < f.size(); ++k) {
    const std::string_view name = f[k].substr(0, f[k].find('('));
    const int field = static_cast<int>(k) + 1;
    static const char* const enu_v[] = {"vn", "ve", "vu"}, *const enu_sd[] = {"sdvn", "sdve", "sdvu"};
    static const char* const xyz_v[] = {"vx", "vy", "vz"}, *const xyz_sd[] = {"sdvx", "sdvy", "sdvz"};
    static const char* const xyz_cross[] = {"sdvxy", "sdvyz", "sdvzx"};
    for (int i = 0; i < 3; ++i) {
      if (name == enu_v[i]) c.v[i] = field, c.enu = true;
      if (name == xyz_v[i]) c.v[i] = field;
      if (name == enu_sd[i] || name == xyz_sd[i]) c.sd[i] = field;
      if (name == xyz_cross[i]) c.cross[i] = field;
    }
  }
  return c;
}

// The three numbers at the given field indices; false when one is absent or not a number.
bool parse_three(const std::vector<std::string_view>& f, const int (&idx)[3], double (&out)[3]) {
  for (int i = 0; i < 3; ++i)
    if (idx[i] < 0 || idx[i] >= static_cast<int>(f.size()) || !parse_number(f[static_cast<size_t>(idx[i])], out[i])) return false;
  return true;
}

// The velocity of one solution line into e.v_ecef (and e.sd_v_enu where the sigmas are given and not
// all zero). A field that is not a number is a ParseError naming the column.
void read_velocity(const std::string& path, int ln, const std::vector<std::string_view>& f, const VelocityColumns& c,
                   TrajectoryEpoch& e) {
  namespace tp = trajectory_parse;
  double v[3];
  if (!parse_three(f, c.v, v))
    throw ParseError(path, ln, std::string("velocity field (") + (c.enu ? "vn/ve/vu" : "vx/vy/vz") + ") is not a number");
  const Geodetic g = geodetic_from_ecef(e.p_ecef);
  const Eigen::Matrix3d R = R_enu_ecef(g.lat, g.lon);  // ENU <- ECEF
  // v[] is in header order: north, east, up (llh form) or x, y, z.
  const Eigen::Vector3d v_file(v[0], v[1], v[2]);
  const Eigen::Vector3d v_enu(v[1], v[0], v[2]);
  e.v_ecef = c.enu ? Eigen::Vector3d(R.transpose() * v_enu) : v_file;
  tp::check_velocity(path, ln, *e.v_ecef);
  if (!c.has_sd()) return;
  double sd[3];
  if (!parse_three(f, c.sd, sd))
    throw ParseError(path, ln, std::string("velocity standard deviation (") + (c.enu ? "sdvn/sdve/sdvu" : "sdvx/sdvy/sdvz") +
                                   ") is not a number");
  const Eigen::Vector3d sd_file(sd[0], sd[1], sd[2]);
  tp::check_std_devs(path, ln, sd_file, c.enu ? "sdvn/sdve/sdvu" : "sdvx/sdvy/sdvz");
  if (sd_file.maxCoeff() == 0.0) return;  // RTKLIB's zeros: no velocity covariance
  if (c.enu) {
    e.sd_v_enu = Eigen::Vector3d(sd[1], sd[0], sd[2]);
    return;
  }
  double x[3] = {0.0, 0.0, 0.0};
  if (c.has_cross() && !parse_three(f, c.cross, x))
    throw ParseError(path, ln, "velocity covariance term (sdvxy/sdvyz/sdvzx) is not a number");
  for (double y : x) tp::check_abs(path, ln, "velocity covariance term", y, kMaxStdDev, "m/s");
  e.sd_v_enu = enu_sigmas_from_ecef(sd[0], sd[1], sd[2], x[0], x[1], x[2], R);
}

}  // namespace

Trajectory read_rtklib_pos(const std::string& path) {
  namespace tp = trajectory_parse;
  TextFile file(path);
  Trajectory traj;
  traj.source = path;
  std::string line;
  std::vector<std::string_view> f;
  std::vector<int> lines;
  bool llh = false, utc = false, header_seen = false;
  int expected_fields = 0;  // from the column header; 0: no header
  VelocityColumns vcols;
  int cut_lines = 0, first_cut = 0, last_line = 0;
  bool last_was_cut = false;
  while (file.getline(line)) {
    const int ln = last_line = file.line_number();
    const std::string_view s = trim(line);
    if (s.empty()) continue;
    last_was_cut = false;
    if (s.front() == '%') {
      const bool columns = s.find("latitude(") != std::string_view::npos || s.find("x-ecef(") != std::string_view::npos;
      if (s.find("latitude(") != std::string_view::npos) llh = true, header_seen = true;
      if (s.find("x-ecef(") != std::string_view::npos) llh = false, header_seen = true;
      if (columns) expected_fields = fields_under_header(s), vcols = velocity_columns(s);
      if (s.find("  UTC ") != std::string_view::npos || s.find("%  UTC") != std::string_view::npos) utc = true;
      if (s.find("latitude(d'\")") != std::string_view::npos)
        throw ParseError(path, ln, "degree-minute-second positions are not supported (write RTKLIB output with out-degform=deg)");
      continue;
    }
    split_fields(s, ' ', f);
    // A line with fewer fields than the column header names was cut off (a solver stopped while
    // writing, a truncated copy): skipped, counted and reported in the warnings.
    if (expected_fields > 0 && static_cast<int>(f.size()) < expected_fields) {
      if (cut_lines++ == 0) first_cut = ln;
      last_was_cut = true;
      continue;
    }
    // Time: either "week tow" or "date time".
    TrajectoryEpoch e;
    const bool calendar = !f.empty() && f[0].find('/') != std::string_view::npos;
    if (f.size() < 7) throw ParseError(path, ln, "too few fields for a solution line");
    if (calendar) {
      CalendarTime c;
      if (!parse_calendar(f[0], f[1], c)) throw ParseError(path, ln, "malformed date/time '" + std::string(f[0]) + " " + std::string(f[1]) + "'");
      e.t = utc ? gpst_from_utc(c) : gpst_from_calendar(c);
    } else {
      double week = 0.0, tow = 0.0;
      if (!parse_number(f[0], week) || !parse_number(f[1], tow) || week < 0 || week != std::floor(week) || tow < 0 ||
          tow >= kSecondsPerWeek)
        throw ParseError(path, ln, "malformed 'week tow' time");
      e.t = tp::time_from_week_tow(path, ln, week, tow);
      if (utc) {  // UTC given as week/tow: shift to GPST
        const GpsTime naive = e.t;
        e.t = tp::time_plus(path, ln, naive, gps_minus_utc(tp::time_plus(path, ln, naive, 18.0)));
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
      tp::check_abs(path, ln, "latitude", v[0], 90.0, "deg");
      tp::check_abs(path, ln, "longitude", v[1], kMaxAbsAngleDeg, "deg");
      tp::check_abs(path, ln, "height", v[2], kMaxAbsHeightM, "m");
      e.p_ecef = ecef_from_geodetic(Geodetic{v[0] * kDegToRad, v[1] * kDegToRad, v[2]});
    } else {
      e.p_ecef = Eigen::Vector3d(v[0], v[1], v[2]);
      tp::check_ecef(path, ln, e.p_ecef, {"x-ecef", "y-ecef", "z-ecef"});
    }
    double sd[6];
    bool have_sd = f.size() >= 13;
    for (int i = 0; have_sd && i < 6; ++i) have_sd = parse_number(f[7 + i], sd[i]);
    if (have_sd) {
      for (double x : sd) tp::check_abs(path, ln, "standard deviation", x, kMaxStdDev, "m");
      const Geodetic g = geodetic_from_ecef(e.p_ecef);
      if (llh) {  // sdn sde sdu sdne sdeu sdun
        e.sd_enu = Eigen::Vector3d(std::abs(sd[1]), std::abs(sd[0]), std::abs(sd[2]));
      } else {  // sdx sdy sdz sdxy sdyz sdzx
        e.sd_enu = enu_sigmas_from_ecef(sd[0], sd[1], sd[2], sd[3], sd[4], sd[5], R_enu_ecef(g.lat, g.lon));
      }
    }
    if (vcols.has_velocity()) read_velocity(path, ln, f, vcols, e);
    traj.epochs.push_back(e);
    lines.push_back(ln);
  }
  if (cut_lines > 0)
    traj.warnings.push_back(path + ":" + std::to_string(first_cut) + ": " + std::to_string(cut_lines) + " solution line" +
                            (cut_lines > 1 ? "s" : "") + " with fewer than the header's " + std::to_string(expected_fields) +
                            " fields (cut off) skipped, the first here");
  if (traj.epochs.empty())
    throw ParseError(path, file.line_number(), header_seen ? "no solutions after the header" + std::string(cut_lines ? " (all cut off)" : "")
                                                           : "empty file: no RTKLIB solutions");
  check_time_order(traj, lines);
  if (!last_was_cut) tp::warn_if_cut_off(traj, last_line);
  return traj;
}

}  // namespace gilnav
