#include "gilnav/io/nmea.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>

#include "gilnav/core/frames.hpp"
#include "gilnav/core/time.hpp"

namespace gilnav {
namespace {

constexpr double kKnotsPerMps = 3600.0 / 1852.0;

// Appends formatted text to a fixed buffer; remembers when it did not fit.
class Out {
 public:
  Out(char* buf, size_t cap) : buf_(buf), cap_(cap) {}
  void printf(const char* fmt, ...)
#if defined(__GNUC__)
      __attribute__((format(printf, 2, 3)))
#endif
  {
    if (!ok_) return;
    va_list ap;
    va_start(ap, fmt);
    const int n = std::vsnprintf(buf_ + len_, cap_ - len_, fmt, ap);
    va_end(ap);
    if (n < 0 || static_cast<size_t>(n) >= cap_ - len_) {
      ok_ = false;
      return;
    }
    len_ += static_cast<size_t>(n);
  }
  char* data() { return buf_; }
  size_t size() const { return len_; }
  bool ok() const { return ok_; }

 private:
  char* buf_;
  size_t cap_;
  size_t len_ = 0;
  bool ok_ = true;
};

// UTC of an epoch, rounded to 0.01 s (in GPST, before the conversion, so that 59.996 s becomes the
// next minute rather than "60.00").
struct UtcStamp {
  CalendarTime c;
  int centis = 0;  // seconds * 100 of the minute (6000..6099 inside a leap second)
};

UtcStamp utc_stamp(const GpsTime& t) {
  const double f = std::round(t.frac() * 100.0) / 100.0;
  const GpsTime r = GpsTime::from_seconds(t.sec(), f);
  UtcStamp u;
  u.c = utc_from_gpst(r);
  u.centis = static_cast<int>(std::lround(u.c.second * 100.0));
  return u;
}

void put_time(Out& o, const UtcStamp& u) { o.printf(",%02d%02d%02d.%02d", u.c.hour, u.c.minute, u.centis / 100, u.centis % 100); }

// ",ddmm.mmmmmmm,N" (deg_digits 2) or ",dddmm.mmmmmmm,E" (3); rounded in units of 1e-7 minute so that
// the minutes never print as 60.
void put_angle(Out& o, double deg, int deg_digits, char pos, char neg) {
  constexpr long long kUnitsPerMinute = 10000000LL;
  const long long u = std::llround(std::abs(deg) * 60.0 * static_cast<double>(kUnitsPerMinute));
  const long long d = u / (60 * kUnitsPerMinute);
  const long long rem = u % (60 * kUnitsPerMinute);
  o.printf(",%0*lld%02lld.%07lld,%c", deg_digits, d, rem / kUnitsPerMinute, rem % kUnitsPerMinute, deg < 0 ? neg : pos);
}

// Horizontal speed [m/s] and course over ground [deg, 0..360) from the ECEF velocity.
struct GroundTrack {
  double speed_mps = 0.0, course_deg = 0.0;
};

std::optional<GroundTrack> ground_track(const TrajectoryEpoch& e, const Geodetic& g) {
  if (!e.v_ecef || !e.v_ecef->allFinite()) return std::nullopt;
  const Eigen::Vector3d v = R_enu_ecef(g.lat, g.lon) * *e.v_ecef;
  GroundTrack gt;
  gt.speed_mps = std::hypot(v.x(), v.y());
  double c = std::atan2(v.x(), v.y()) * kRadToDeg;
  if (c < 0.0) c += 360.0;
  if (c >= 359.995) c = 0.0;  // would print as 360.00
  gt.course_deg = c;
  return gt;
}

bool has_position(const TrajectoryEpoch& e) { return e.status != SolutionStatus::None && e.p_ecef.allFinite(); }

void gga(Out& o, const TrajectoryEpoch& e, const UtcStamp& u, const Geodetic& g) {
  put_time(o, u);
  if (has_position(e)) {
    put_angle(o, g.lat * kRadToDeg, 2, 'N', 'S');
    put_angle(o, g.lon * kRadToDeg, 3, 'E', 'W');
  } else {
    o.printf(",,,,");
  }
  o.printf(",%d", nmea_gga_quality(e.status));
  if (e.num_sats >= 0) o.printf(",%02d", e.num_sats > 99 ? 99 : e.num_sats);
  else o.printf(",");
  if (has_position(e)) o.printf(",,%.3f,M,0.000,M,,", g.h);  // HDOP empty, ellipsoidal height, separation 0
  else o.printf(",,,M,,M,,");
}

void rmc(Out& o, const TrajectoryEpoch& e, const UtcStamp& u, const Geodetic& g) {
  put_time(o, u);
  const bool valid = has_position(e);
  o.printf(",%c", valid ? 'A' : 'V');
  if (valid) {
    put_angle(o, g.lat * kRadToDeg, 2, 'N', 'S');
    put_angle(o, g.lon * kRadToDeg, 3, 'E', 'W');
  } else {
    o.printf(",,,,");
  }
  const auto gt = valid ? ground_track(e, g) : std::nullopt;
  if (gt) o.printf(",%.3f,%.2f", gt->speed_mps * kKnotsPerMps, gt->course_deg);
  else o.printf(",,");
  o.printf(",%02d%02d%02d,,,%c,V", u.c.day, u.c.month, u.c.year % 100, nmea_mode_indicator(e.status));
}

void gst(Out& o, const TrajectoryEpoch& e, const UtcStamp& u) {
  put_time(o, u);
  if (!e.sd_enu || !e.sd_enu->allFinite() || !has_position(e)) {
    o.printf(",,,,,,,");
    return;
  }
  const double se = (*e.sd_enu)[0], sn = (*e.sd_enu)[1], su = (*e.sd_enu)[2];
  const bool north_major = sn >= se;
  o.printf(",,%.3f,%.3f,%.1f,%.3f,%.3f,%.3f", north_major ? sn : se, north_major ? se : sn, north_major ? 0.0 : 90.0, sn, se, su);
}

void vtg(Out& o, const TrajectoryEpoch& e, const Geodetic& g) {
  const auto gt = has_position(e) ? ground_track(e, g) : std::nullopt;
  if (gt) o.printf(",%.2f,T,,M,%.3f,N,%.3f,K", gt->course_deg, gt->speed_mps * kKnotsPerMps, gt->speed_mps * 3.6);
  else o.printf(",,T,,M,,N,,K");
  o.printf(",%c", nmea_mode_indicator(e.status));
}

}  // namespace

std::optional<NmeaSentence> parse_nmea_sentence(std::string_view name) {
  if (name == "GGA") return NmeaSentence::Gga;
  if (name == "RMC") return NmeaSentence::Rmc;
  if (name == "GST") return NmeaSentence::Gst;
  if (name == "VTG") return NmeaSentence::Vtg;
  return std::nullopt;
}

const char* nmea_sentence_name(NmeaSentence s) {
  switch (s) {
    case NmeaSentence::Gga: return "GGA";
    case NmeaSentence::Rmc: return "RMC";
    case NmeaSentence::Gst: return "GST";
    case NmeaSentence::Vtg: return "VTG";
  }
  return "?";
}

int nmea_gga_quality(SolutionStatus s) {
  switch (s) {
    case SolutionStatus::None: return 0;
    case SolutionStatus::Fix: return 4;
    case SolutionStatus::Float: return 5;
    case SolutionStatus::Ppp: return 5;
    case SolutionStatus::Sbas: return 2;
    case SolutionStatus::Dgps: return 2;
    case SolutionStatus::DeadReckoning: return 6;
    case SolutionStatus::Single:
    case SolutionStatus::Unknown: return 1;
  }
  return 1;
}

char nmea_mode_indicator(SolutionStatus s) {
  switch (s) {
    case SolutionStatus::None: return 'N';
    case SolutionStatus::Fix: return 'R';
    case SolutionStatus::Float:
    case SolutionStatus::Ppp: return 'F';
    case SolutionStatus::Sbas:
    case SolutionStatus::Dgps: return 'D';
    case SolutionStatus::DeadReckoning: return 'E';
    case SolutionStatus::Single:
    case SolutionStatus::Unknown: return 'A';
  }
  return 'A';
}

unsigned nmea_checksum(std::string_view body) {
  unsigned c = 0;
  for (char ch : body) c ^= static_cast<unsigned char>(ch);
  return c;
}

size_t format_nmea(NmeaSentence s, const TrajectoryEpoch& e, const char* talker, char* buf, size_t cap) {
  if (cap < 16) return 0;
  Out o(buf, cap);
  o.printf("$%.2s%s", talker, nmea_sentence_name(s));
  const UtcStamp u = utc_stamp(e.t);
  const Geodetic g = e.p_ecef.allFinite() ? geodetic_from_ecef(e.p_ecef) : Geodetic{};
  switch (s) {
    case NmeaSentence::Gga: gga(o, e, u, g); break;
    case NmeaSentence::Rmc: rmc(o, e, u, g); break;
    case NmeaSentence::Gst: gst(o, e, u); break;
    case NmeaSentence::Vtg: vtg(o, e, g); break;
  }
  if (!o.ok()) return 0;
  const unsigned cs = nmea_checksum(std::string_view(o.data() + 1, o.size() - 1));
  o.printf("*%02X\r\n", cs);
  return o.ok() ? o.size() : 0;
}

}  // namespace gilnav
