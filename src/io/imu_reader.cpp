#include "gilnav/io/imu_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>

#include "gilnav/core/error.hpp"
#include "gilnav/io/text_fields.hpp"
#include "gilnav/io/text_file.hpp"
#include "gilnav/io/timetag.hpp"
#include "imu_columns.hpp"

namespace gilnav {
namespace {

using imu_detail::ColumnLayout;

constexpr double kStandardGravity = 9.80665;  // m/s^2 per g (the unit g_n)
constexpr double kDeg = M_PI / 180.0;
constexpr double kUnixToGpsEpochS = 315964800.0;
constexpr const char* kGilnavHeader = "week,tow,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_m_s,dv_y_m_s,dv_z_m_s";

enum Kind { kMalformed, kNonFinite, kDuplicateStamp, kBackward, kGap, kKinds };
constexpr const char* kKindText[kKinds] = {"malformed rows", "rows with a NaN or infinite value", "rows repeating the previous stamp",
                                           "rows going back in time", "gaps"};

enum class Num { Ok, NotNumber, NonFinite };

// parse_number, telling a field that is not a number from one that is NaN or infinite.
Num parse_value(std::string_view field, double& v) {
  if (parse_number(field, v)) return Num::Ok;
  const std::string s(trim(field));
  if (s.empty()) return Num::NotNumber;
  char* end = nullptr;
  const double d = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && !std::isfinite(d) ? Num::NonFinite : Num::NotNumber;
}

bool is_data_line(std::string_view trimmed) { return !trimmed.empty() && trimmed.front() != '#'; }

void split_row(std::string_view line, char delim, size_t n, std::vector<std::string_view>& f) {
  split_fields(line, delim, f);
  if (f.size() == n + 1 && f.back().empty()) f.pop_back();  // a trailing delimiter
}

std::string fmt(double v, int decimals = 3) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

std::string delimiter_text(char c) { return c == ' ' ? "blanks" : c == '\t' ? "tabs" : "'" + std::string(1, c) + "'"; }

}  // namespace

struct ImuReader::Impl {
  struct Sample {
    GpsTime t;
    Eigen::Vector3d a = Eigen::Vector3d::Zero();  // body; m/s^2 or m/s (increment)
    Eigen::Vector3d g = Eigen::Vector3d::Zero();  // body; rad/s or rad (increment)
    double own_dt = 0.0;  // increments: the row's own interval, back to the previous row with a time (0: unknown)
    int line = 0;
  };

  ImuInputOptions opt;  // effective (gilnav_csv fixes the layout keys)
  ColumnLayout lay;
  std::unique_ptr<TextFile> file;
  std::vector<std::string> warnings;
  ImuReadStats st;
  int64_t kind_count[kKinds] = {};

  double accel_scale = 1.0, gyro_scale = 1.0;
  bool accel_incr = true, gyro_incr = true, rotate = false;
  Eigen::Matrix3d R_b_s = Eigen::Matrix3d::Identity();
  double gap_s = 0.0;

  // TIMETAG clock
  std::optional<TimeTag> tag;
  ArrivalEnvelopeFit::Line clock;
  uint64_t pos = 0;  // end offset of the current line in the logged file
  double latency_sum = 0.0;
  int64_t latency_n = 0;

  // reading state
  std::string buf;
  std::vector<std::string_view> f;
  double prev_values[6] = {};
  bool have_prev_values = false;
  GpsTime last_t;       // the last accepted row
  GpsTime row_t;        // the last row with a valid time after it (accepted, or lost: NaN, dropped duplicate)
  GpsTime delivered_t;  // the last record delivered
  bool have_last = false, have_row_t = false;
  bool started = false, finished = false, have_pending = false;
  Sample pending;
  Eigen::Vector3d startup_dv = Eigen::Vector3d::Zero(), startup_dtheta = Eigen::Vector3d::Zero();
  bool startup_open = true;

  explicit Impl(const ImuInputOptions& o) : opt(o) {
    opt.validate();
    if (opt.format == ImuFormat::GilnavCsv) {
      opt.columns = ImuInputOptions().columns;
      opt.delimiter = ',';
      opt.header_lines = 0;
      opt.accel_unit = AccelUnit::MetrePerSIncrement;
      opt.gyro_unit = GyroUnit::RadIncrement;
      opt.time_base = ImuTimeBase::GpstWeekTow;
      lay = ColumnLayout::gilnav_csv();
    } else {
      lay = ColumnLayout::from_options(opt);
    }
    accel_incr = opt.accel_unit == AccelUnit::MetrePerSIncrement;
    accel_scale = opt.accel_unit == AccelUnit::G ? kStandardGravity : 1.0;
    gyro_incr = opt.gyro_unit == GyroUnit::RadIncrement || opt.gyro_unit == GyroUnit::DegIncrement;
    gyro_scale = opt.gyro_unit == GyroUnit::DegPerS || opt.gyro_unit == GyroUnit::DegIncrement ? kDeg : 1.0;
    R_b_s = opt.R_b_s();
    rotate = !R_b_s.isIdentity(0.0);
    gap_s = opt.gap_threshold_s();
    if (opt.time_base == ImuTimeBase::SensorMsTimetag) fit_clock();
    file = std::make_unique<TextFile>(opt.file);
    if (opt.format == ImuFormat::GilnavCsv) read_gilnav_header();
  }

  const std::string& path() const { return opt.file; }

  void warn(const std::string& text) { warnings.push_back(text); }

  // A bad row: an error in strict mode, else counted and (the first few of a kind) listed.
  void bad(Kind k, int line, const std::string& what) {
    if (opt.strict && k != kGap) throw ParseError(path(), line, what);
    if (++kind_count[k] <= kMaxWarningsPerKind) warn(path() + ":" + std::to_string(line) + ": " + what);
    switch (k) {
      case kMalformed: ++st.malformed_rows; break;
      case kNonFinite: ++st.nan_rows; break;
      case kDuplicateStamp: ++st.duplicate_stamps; break;
      case kBackward: ++st.backward_stamps; break;
      default: break;
    }
  }

  void read_gilnav_header() {
    const ColumnLayout g = ColumnLayout::gilnav_csv();
    while (file->getline(buf)) {
      ++st.lines;
      const std::string_view tl = trim(buf);
      if (!is_data_line(tl)) continue;
      const int ln = file->line_number();
      split_fields(tl, ',', f);
      if (f.size() != 8) throw ParseError(path(), ln, std::string("expected the header line '") + kGilnavHeader + "'");
      for (int i = 0; i < 8; ++i)
        if (f[i] != g.names[i])
          throw ParseError(path(), ln, "header column " + std::to_string(i + 1) + " is '" + std::string(f[i]) + "', expected '" + g.names[i] + "'");
      return;
    }
    throw ParseError(path(), 0, std::string("empty file (expected the header line '") + kGilnavHeader + "')");
  }

  // When the log held a row ending at `end` (its line end included; the last line may have none).
  std::optional<uint32_t> arrival_tick(uint64_t end, int eol) const {
    if (const auto a = tag->arrival_tick_ms(end)) return a;
    if (end - eol == tag->records.back().file_pos) return tag->records.back().tick_ms;
    return std::nullopt;
  }

  // First pass over the file: each row's arrival tick from its end offset, for both line-end
  // conventions; the tag's last position says which one the logged file had.
  void fit_clock() {
    const std::string tag_path = opt.timetag_file.empty() ? opt.file + ".tag" : opt.timetag_file;
    tag = read_timetag(tag_path, &warnings);
    struct Variant {
      explicit Variant(int e) : eol(e) {}
      int eol;
      uint64_t pos = 0;
      ArrivalEnvelopeFit fit;
    } v[2] = {Variant(2), Variant(1)};
    TextFile pre(opt.file);
    while (pre.getline(buf)) {
      for (auto& x : v) x.pos += buf.size() + x.eol;
      if (pre.line_number() <= opt.header_lines) continue;
      const std::string_view tl = trim(buf);
      if (!is_data_line(tl)) continue;
      split_row(tl, opt.delimiter, lay.n_fields, f);
      double ms = 0.0;
      if (static_cast<int>(f.size()) != lay.n_fields || !parse_number(f[lay.t], ms)) continue;
      for (auto& x : v)
        if (const auto a = arrival_tick(x.pos, x.eol)) x.fit.add(ms, *a);
    }
    // The size matches exactly, or without the last line's end when the file does not end in one.
    const uint64_t last = tag->records.back().file_pos;
    auto fits = [&](const Variant& x) { return x.pos == last || x.pos - x.eol == last; };
    int pick = fits(v[0]) ? 0 : fits(v[1]) ? 1 : -1;
    if (pick < 0) {
      auto dist = [&](uint64_t p) { return p > last ? p - last : last - p; };
      pick = dist(v[0].pos) <= dist(v[1].pos) ? 0 : 1;
      warn(tag_path + ": the last TIMETAG position " + std::to_string(last) + " matches neither the size of " + opt.file +
           " with CR LF line ends (" + std::to_string(v[0].pos) + " bytes) nor with LF (" + std::to_string(v[1].pos) +
           "): the tag may not belong to the file; assuming " + (pick == 0 ? "CR LF" : "LF"));
    }
    if (v[pick].fit.points() == 0)
      throw ParseError(tag_path, 0, "no row of " + opt.file + " lies within the TIMETAG positions: the sensor clock cannot be mapped");
    clock = v[pick].fit.fit();
    if (std::abs(clock.slope - 1.0) > 1e-3)
      warn(tag_path + ": the sensor clock runs at " + fmt(clock.slope, 7) +
           " tag ms per ms (more than 1000 ppm off): is the time column in ms and the tag this file's?");
    st.timetag = true;
    st.timetag_start = tag->start;
    st.clock_slope = clock.slope;
    st.clock_offset_ms = clock.offset_ms;
    st.clock_x0_ms = clock.x0_ms;
    st.line_end_bytes = v[pick].eol;
    st.timetag_rows = v[pick].fit.points();
  }

  // The row's GPST (reports the row and returns nullopt when it has none).
  std::optional<GpsTime> parse_time(int ln, double& sensor_ms) {
    auto field = [&](int idx, double& x) {
      const Num r = parse_value(f[idx], x);
      if (r == Num::Ok) return true;
      bad(r == Num::NonFinite ? kNonFinite : kMalformed, ln,
          "column '" + lay.names[idx] + "': not a " + (r == Num::NonFinite ? "finite number" : "number") + ": '" + std::string(f[idx]) + "'");
      return false;
    };
    std::optional<GpsTime> t;
    double x = 0.0;
    switch (opt.time_base) {
      case ImuTimeBase::GpstWeekTow: {
        double week = 0.0;
        if (parse_value(f[lay.week], week) != Num::Ok || week < 0.0 || week != std::floor(week)) {
          bad(kMalformed, ln, "column '" + lay.names[lay.week] + "': not a GPS week: '" + std::string(f[lay.week]) + "'");
          return std::nullopt;
        }
        if (!field(lay.tow, x)) return std::nullopt;
        if (x < 0.0 || x >= kSecondsPerWeek) {
          bad(kMalformed, ln, "column '" + lay.names[lay.tow] + "' out of [0, 604800): " + std::string(f[lay.tow]));
          return std::nullopt;
        }
        t = GpsTime::checked_from_week_tow(week, x);
        break;
      }
      case ImuTimeBase::GpstSeconds:
        if (!field(lay.t, x)) return std::nullopt;
        t = GpsTime::checked_from_seconds(x);
        break;
      case ImuTimeBase::GpstUnixSeconds:
        if (!field(lay.t, x)) return std::nullopt;
        t = GpsTime::checked_from_seconds(x - kUnixToGpsEpochS);
        break;
      case ImuTimeBase::SensorMsTimetag:
        if (!field(lay.t, x)) return std::nullopt;
        sensor_ms = x;
        t = tag->start.checked_plus(clock.at(x) / 1000.0);
        break;
    }
    if (t && opt.time_offset_s != 0.0) t = t->checked_plus(opt.time_offset_s);
    if (!t) bad(kMalformed, ln, "time out of range: '" + std::string(f[lay.t >= 0 ? lay.t : lay.tow]) + "'");
    return t;
  }

  // The next accepted row, or false at the end of the file.
  bool read_sample(Sample& s) {
    while (file->getline(buf)) {
      ++st.lines;
      const int ln = file->line_number();
      if (tag) pos += buf.size() + st.line_end_bytes;
      if (ln <= opt.header_lines) continue;
      const std::string_view tl = trim(buf);
      if (!is_data_line(tl)) continue;
      ++st.rows;
      split_row(tl, opt.delimiter, lay.n_fields, f);
      if (static_cast<int>(f.size()) != lay.n_fields) {
        bad(kMalformed, ln, "expected " + std::to_string(lay.n_fields) + " fields separated by " + delimiter_text(opt.delimiter) + ", got " +
                                std::to_string(f.size()));
        continue;
      }
      double sensor_ms = 0.0;
      const std::optional<GpsTime> t = parse_time(ln, sensor_ms);
      if (!t) continue;
      if (have_last && *t <= last_t) {
        if (*t == last_t)
          bad(kDuplicateStamp, ln, "duplicate time stamp " + to_string(*t, 6) + " GPST: row skipped");
        else
          bad(kBackward, ln, "time goes backwards by " + fmt(last_t - *t, 6) + " s (to " + to_string(*t, 6) + " GPST): row skipped");
        continue;
      }
      double v[6];
      bool ok = true;
      for (int k = 0; k < 6 && ok; ++k) {
        const int idx = k < 3 ? lay.accel[k] : lay.gyro[k - 3];
        const Num r = parse_value(f[idx], v[k]);
        if (r == Num::Ok) continue;
        bad(r == Num::NonFinite ? kNonFinite : kMalformed, ln,
            "column '" + lay.names[idx] + "': not a " + (r == Num::NonFinite ? "finite number" : "number") + ": '" + std::string(f[idx]) + "'");
        ok = false;
      }
      // A row lost with a time: its interval goes to the next accepted row (see the header).
      if (!ok) {
        row_t = *t;
        have_row_t = true;
        continue;
      }
      const bool repeated = have_prev_values && std::equal(v, v + 6, prev_values);
      std::copy(v, v + 6, prev_values);
      have_prev_values = true;
      if (repeated) {
        ++st.repeated_rows;
        if (opt.drop_duplicates) {
          ++st.duplicates_dropped;
          row_t = *t;
          have_row_t = true;
          continue;
        }
      }
      s.t = *t;
      s.line = ln;
      s.a = Eigen::Vector3d(v[0], v[1], v[2]) * accel_scale;
      s.g = Eigen::Vector3d(v[3], v[4], v[5]) * gyro_scale;
      if (rotate) {
        s.a = R_b_s * s.a;
        s.g = R_b_s * s.g;
      }
      s.own_dt = have_row_t ? *t - row_t : 0.0;
      row_t = *t;
      have_row_t = true;
      last_t = *t;
      have_last = true;
      if (tag) {
        if (const auto a = arrival_tick(pos, st.line_end_bytes)) {
          const double lat = *a - clock.at(sensor_ms);
          latency_sum += lat;
          ++latency_n;
          st.max_latency_ms = std::max(st.max_latency_ms, lat);
          st.mean_latency_ms = latency_sum / static_cast<double>(latency_n);
        } else {
          ++st.rows_beyond_timetag;
        }
      }
      return true;
    }
    return false;
  }

  void deliver(const Sample& s, double dt, bool first, ImuRecord& out) {
    out.t = s.t;
    out.dt = dt;
    // An increment after a gap holds one sample interval of motion (the sensor's samples in the gap are
    // lost), not the whole gap: its own interval is the nominal one, and the scaling below bridges the gap
    // at the sample's rate (was: the increment of 5 ms taken for 0.3 s, a 2.9 m/s vertical jump).
    const double own_dt = s.own_dt > gap_s && opt.rate_hz > 0.0 ? 1.0 / opt.rate_hz : s.own_dt;
    const double scale = !first && own_dt > 0.0 && own_dt != dt ? dt / own_dt : 1.0;
    out.dv_b = accel_incr ? Eigen::Vector3d(s.a * scale) : Eigen::Vector3d(s.a * dt);
    out.dtheta_b = gyro_incr ? Eigen::Vector3d(s.g * scale) : Eigen::Vector3d(s.g * dt);
    out.after_gap = !first && dt > gap_s;
    if (out.after_gap) {
      ++st.gaps;
      if (dt > st.longest_gap_s) {
        st.longest_gap_s = dt;
        st.longest_gap_end = s.t;
      }
      bad(kGap, s.line, "gap of " + fmt(dt, 3) + " s after " + to_string(delivered_t, 3) + " GPST (longer than " + fmt(gap_s, 4) + " s)");
    }
    if (first) {
      st.first = s.t;
      st.min_dt_s = st.max_dt_s = dt;
    }
    st.min_dt_s = std::min(st.min_dt_s, dt);
    st.max_dt_s = std::max(st.max_dt_s, dt);
    st.last = s.t;
    ++st.records;
    delivered_t = s.t;
    if (startup_open && s.t - st.first <= opt.startup_window_s) {
      ImuStartupStats& u = st.startup;
      startup_dv += out.dv_b;
      startup_dtheta += out.dtheta_b;
      ++u.records;
      u.span_s += dt;
      u.mean_f_b = startup_dv / u.span_s;
      u.mean_w_b = startup_dtheta / u.span_s;
      u.mean_f_norm = u.mean_f_b.norm();
    } else {
      startup_open = false;
    }
  }

  bool finish() {
    finished = true;
    if (st.records == 0) {
      if (opt.strict) throw ParseError(path(), file->line_number(), opt.format == ImuFormat::GilnavCsv ? "no records after the header" : "no records");
      warn(path() + ": no records");
    }
    for (int k = 0; k < kKinds; ++k)
      if (kind_count[k] > kMaxWarningsPerKind)
        warn(path() + ": " + std::to_string(kind_count[k] - kMaxWarningsPerKind) + " more " + kKindText[k] + " not listed (" +
             std::to_string(kind_count[k]) + " in all)");
    if (st.duplicates_dropped > 0)
      warn(path() + ": " + std::to_string(st.duplicates_dropped) + " rows repeating the previous row's values exactly dropped (imu.drop_duplicates)");
    else if (st.repeated_rows > 0)
      warn(path() + ": " + std::to_string(st.repeated_rows) + " rows repeat the previous row's values exactly (kept; imu.drop_duplicates drops them)");
    if (st.rows_beyond_timetag > 0)
      warn(path() + ": " + std::to_string(st.rows_beyond_timetag) + " rows lie after the last TIMETAG position: their times are extrapolated");
    return false;
  }

  bool next(ImuRecord& out) {
    if (finished) return false;
    Sample s;
    if (!started) {
      started = true;
      if (!read_sample(s)) return finish();
      have_pending = read_sample(pending);
      deliver(s, have_pending ? pending.t - s.t : 1.0 / opt.rate_hz, true, out);
      return true;
    }
    if (have_pending) {
      s = pending;
      have_pending = false;
    } else if (!read_sample(s)) {
      return finish();
    }
    deliver(s, s.t - delivered_t, false, out);
    return true;
  }
};

ImuReader::ImuReader(const ImuInputOptions& opt) : impl_(std::make_unique<Impl>(opt)) {}
ImuReader::~ImuReader() = default;
bool ImuReader::next(ImuRecord& out) { return impl_->next(out); }
const std::vector<std::string>& ImuReader::warnings() const { return impl_->warnings; }
const ImuReadStats& ImuReader::stats() const { return impl_->st; }
const ImuInputOptions& ImuReader::options() const { return impl_->opt; }

}  // namespace gilnav
