// SP3-c / SP3-d writer (layout: "The Extended Standard Product 3 Orbit Format (SP3-c)", and SP3-d for
// more than 85 satellites).
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <set>

#include "gilnav/core/error.hpp"
#include "gilnav/core/strings.hpp"
#include "gilnav/io/text_file.hpp"
#include "gilnav/io/product_writers.hpp"

#include "rinex_text.hpp"

namespace gilnav {

namespace {

using rinex_text::col;



constexpr double kMissing = 999999.999999;

// GPST rounded to 1e-8 s, as whole seconds + count of 1e-8 s.
struct Epoch8 {
  int64_t sec = 0;
  long long n8 = 0;
  bool operator<(const Epoch8& o) const { return sec < o.sec || (sec == o.sec && n8 < o.n8); }
  bool operator==(const Epoch8& o) const { return sec == o.sec && n8 == o.n8; }
  GpsTime time() const { return GpsTime::from_seconds(sec, static_cast<double>(n8) * 1e-8); }
};

Epoch8 round8(const GpsTime& t) {
  Epoch8 e{t.sec(), std::llround(t.frac() * 1e8)};
  if (e.n8 >= 100000000LL) {
    e.n8 -= 100000000LL;
    ++e.sec;
  }
  return e;
}

std::string calendar_text(const Epoch8& e) {  // "yyyy mm dd hh mm ss.ssssssss" as I4,4(1X,I2),1X,F11.8
  const CalendarTime c = calendar_from_gpst(GpsTime::from_seconds(e.sec));
  return strprintf("%4d %2d %2d %2d %2d %2d.%08lld", c.year, c.month, c.day, c.hour, c.minute,
             static_cast<int>(std::lround(c.second)), e.n8);
}

struct Out {
  const std::string& path;
  std::string s;
  std::string num(double v, const char* what) const {
    const std::string f = strprintf("%14.6f", v);
    if (f.size() != 14 || !std::isfinite(v)) throw Error("'" + path + "': " + what + " " + f + " does not fit F14.6");
    return f;
  }
  // Position component [km]: an exact 0.000000 means "missing" to readers; a real value rounding to it
  // is written as +-0.000001 (within the format's 1 mm).
  std::string km(double v_m) const {
    std::string f = num(v_m * 1e-3, "position");
    if (std::fabs(v_m) < 0.0005) f = strprintf("%14.6f", v_m < 0 ? -0.000001 : 0.000001);
    return f;
  }
};

}  // namespace

void write_sp3(const std::string& path, const Sp3Data& data) {
  // Satellite list: the header's order first, then the other satellites with samples.
  std::vector<SatId> sats;
  std::set<SatId> sat_set;
  for (const auto& sat : data.header.satellites)
    if (sat_set.insert(sat).second) sats.push_back(sat);
  std::set<Epoch8> epochs;
  bool velocity = false;
  for (const auto& [sat, v] : data.samples) {
    if (v.empty()) continue;
    if (sat_set.insert(sat).second) sats.push_back(sat);
    for (const auto& s : v) {
      epochs.insert(round8(s.t));
      velocity = velocity || s.has_velocity;
    }
  }
  const char version = sats.size() > 85 ? 'd' : 'c';
  double interval = data.header.interval_s;
  if (!(interval > 0) && epochs.size() > 1) {
    interval = 1e300;
    Epoch8 prev = *epochs.begin();
    for (auto it = std::next(epochs.begin()); it != epochs.end(); ++it) {
      interval = std::min(interval, it->time() - prev.time());
      prev = *it;
    }
  }
  if (!(interval > 0) || interval > 1e9) interval = 0.0;

  Out o{path, {}};
  std::string& s = o.s;
  const Epoch8 first = epochs.empty() ? round8(data.header.first_epoch) : *epochs.begin();
  const auto dflt = [](const std::string& v, const char* d) { return v.empty() ? std::string(d) : v; };
  s += strprintf("#%c%c", version, velocity ? 'V' : 'P') + calendar_text(first) +
       strprintf(" %7d ", static_cast<int>(epochs.size())) +
       "ORBIT " + col(dflt(data.header.coord_system, "IGS20"), 5) + " " + col(dflt(data.header.orbit_type, "FIT"), 3) +
       " " + col(dflt(data.header.agency, "GILN"), 4) + "\n";
  const GpsTime t0 = first.time();
  const double sod = static_cast<double>(((first.sec % kSecondsPerDay) + kSecondsPerDay) % kSecondsPerDay) +
                     static_cast<double>(first.n8) * 1e-8;
  const CalendarTime c0 = calendar_from_gpst(GpsTime::from_seconds(first.sec));
  const int mjd = static_cast<int>(std::lround(mjd_from_calendar(CalendarTime{c0.year, c0.month, c0.day, 0, 0, 0.0})));
  s += strprintf("## %4d %15.8f %14.8f %5d %15.13f\n", t0.week(), t0.tow(), interval, mjd, sod / kSecondsPerDay);

  const size_t lines = std::max<size_t>(version == 'c' ? 5 : 1, (sats.size() + 16) / 17);
  for (size_t l = 0; l < lines; ++l) {
    std::string t = l == 0 ? strprintf("+  %3d   ", static_cast<int>(sats.size())) : std::string("+        ");
    for (size_t k = 17 * l; k < 17 * (l + 1); ++k) t += k < sats.size() ? sats[k].str() : std::string("  0");
    s += t + "\n";
  }
  for (size_t l = 0; l < lines; ++l) {
    std::string t = "++       ";
    for (size_t k = 17 * l; k < 17 * (l + 1); ++k) t += "  0";
    s += t + "\n";
  }
  std::set<GnssSystem> systems;
  for (const auto& sat : sats) systems.insert(sat.system);
  const char file_type = systems.size() == 1 ? system_letter(*systems.begin()) : 'M';
  s += strprintf("%%c %c  cc GPS ccc cccc cccc cccc cccc ccccc ccccc ccccc ccccc\n", file_type);
  s += "%c cc cc ccc ccc cccc cccc cccc cccc ccccc ccccc ccccc ccccc\n";
  s += "%f  1.2500000  1.025000000  0.00000000000  0.000000000000000\n";
  s += "%f  0.0000000  0.000000000  0.00000000000  0.000000000000000\n";
  s += "%i    0    0    0    0      0      0      0      0         0\n";
  s += "%i    0    0    0    0      0      0      0      0         0\n";
  s += "/* written by gilnav\n";
  s += "/*\n";
  s += "/*\n";
  s += "/*\n";

  // Per satellite, a cursor over its (sorted) samples.
  std::vector<size_t> cursor(sats.size(), 0);
  std::vector<const std::vector<Sp3Sample>*> series(sats.size(), nullptr);
  for (size_t k = 0; k < sats.size(); ++k) {
    const auto it = data.samples.find(sats[k]);
    if (it != data.samples.end()) series[k] = &it->second;
  }
  for (const Epoch8& e : epochs) {
    s += "*  " + calendar_text(e) + "\n";
    for (size_t k = 0; k < sats.size(); ++k) {
      const Sp3Sample* smp = nullptr;
      if (series[k]) {
        const auto& v = *series[k];
        while (cursor[k] < v.size() && round8(v[cursor[k]].t) < e) ++cursor[k];
        // the last of several samples rounding to this epoch wins
        while (cursor[k] < v.size() && round8(v[cursor[k]].t) == e) smp = &v[cursor[k]++];
      }
      const std::string id = sats[k].str();
      if (!smp) {
        s += "P" + id + strprintf("%14.6f%14.6f%14.6f%14.6f", 0.0, 0.0, 0.0, kMissing) + "\n";
        if (velocity) s += "V" + id + strprintf("%14.6f%14.6f%14.6f%14.6f", 0.0, 0.0, 0.0, kMissing) + "\n";
        continue;
      }
      std::string p = "P" + id + o.km(smp->p_ecef_m.x()) + o.km(smp->p_ecef_m.y()) + o.km(smp->p_ecef_m.z()) +
                      (std::isfinite(smp->clock_s) ? o.num(smp->clock_s * 1e6, "clock") : strprintf("%14.6f", kMissing));
      if (smp->clock_event || smp->maneuver || smp->predicted) {
        p.resize(74, ' ');
        p += smp->clock_event ? 'E' : ' ';
        p += "   ";
        p += smp->maneuver ? 'M' : ' ';
        p += smp->predicted ? 'P' : ' ';
        while (p.back() == ' ') p.pop_back();
      }
      s += p + "\n";
      if (velocity) {
        const Eigen::Vector3d v = smp->has_velocity ? Eigen::Vector3d(smp->v_ecef_mps * 10.0) : Eigen::Vector3d::Zero();
        s += "V" + id + o.num(v.x(), "velocity") + o.num(v.y(), "velocity") + o.num(v.z(), "velocity") +
             (smp->has_velocity && std::isfinite(smp->clock_rate) ? o.num(smp->clock_rate * 1e10, "clock rate")
                                                                 : strprintf("%14.6f", kMissing)) +
             "\n";
      }
    }
  }
  s += "EOF\n";

  write_text_file(path, s);
}

}  // namespace gilnav
