// RINEX clock 3.00 writer (layout: "RINEX Extensions to Handle Clock Information", version 3.00).
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <ctime>
#include <set>
#include <tuple>

#include "gilnav/core/error.hpp"
#include "gilnav/core/strings.hpp"
#include "gilnav/io/text_file.hpp"
#include "gilnav/io/product_writers.hpp"

#include "rinex_text.hpp"

namespace gilnav {

namespace {

using rinex_text::col;
using rinex_text::header_line;
using rinex_text::current_date_utc;





struct Rec {
  int64_t sec;
  long long n6;  // microseconds
  int kind;      // 0 AR, 1 AS
  std::string name;
  const ClockSample* s;
  bool operator<(const Rec& o) const {
    return std::tie(sec, n6, kind, name) < std::tie(o.sec, o.n6, o.kind, o.name);
  }
};

}  // namespace

void write_rinex_clock(const std::string& path, const RinexClockData& data, const std::string& creation_date) {
  const auto fail = [&](const std::string& what) { throw Error("'" + path + "': " + what); };
  std::vector<SatId> sats;
  std::set<GnssSystem> systems;
  std::vector<Rec> recs;
  const auto add = [&](int kind, const std::string& name, const std::vector<ClockSample>& v) {
    for (const auto& s : v) {
      Rec r{s.t.sec(), std::llround(s.t.frac() * 1e6), kind, name, &s};
      if (r.n6 >= 1000000) {
        r.n6 -= 1000000;
        ++r.sec;
      }
      recs.push_back(r);
    }
  };
  for (const auto& [sat, v] : data.satellites) {
    if (v.empty()) continue;
    sats.push_back(sat);
    systems.insert(sat.system);
    add(1, sat.str(), v);
  }
  std::vector<std::string> stations;
  for (const auto& [name, v] : data.receivers) {
    if (v.empty()) continue;
    if (name.size() > 4) fail("receiver name '" + name + "' longer than the 4 characters of RINEX clock 3.00");
    stations.push_back(name);
    add(0, name, v);
  }
  std::stable_sort(recs.begin(), recs.end());

  std::string s;
  const char sys = systems.size() == 1 ? system_letter(*systems.begin()) : 'M';
  s += header_line(strprintf("%9.2f", 3.00) + std::string(11, ' ') + col("C", 20) + std::string(1, sys),
                   "RINEX VERSION / TYPE");
  s += header_line(col("gilnav", 20) + col("", 20) + col(creation_date.empty() ? current_date_utc() : creation_date, 20),
                   "PGM / RUN BY / DATE");
  for (const auto& l : data.header.pcvs_applied) s += header_line(l, "SYS / PCVS APPLIED");
  for (const auto& l : data.header.dcbs_applied) s += header_line(l, "SYS / DCBS APPLIED");
  s += header_line("   GPS", "TIME SYSTEM ID");
  const int ntypes = (stations.empty() ? 0 : 1) + (sats.empty() ? 0 : 1);
  std::string types = strprintf("%6d", ntypes);
  if (!stations.empty()) types += "    AR";
  if (!sats.empty()) types += "    AS";
  s += header_line(types, "# / TYPES OF DATA");
  const std::string ac = data.header.analysis_center.empty() ? "GIL gilnav" : data.header.analysis_center;
  s += header_line(ac, "ANALYSIS CENTER");
  if (!stations.empty()) {
    s += header_line(strprintf("%6d    ", static_cast<int>(stations.size())), "# OF SOLN STA / TRF");
    for (const auto& n : stations) {
      s += header_line(col(n, 4) + " " + col("", 20) + strprintf("%11d %11d %11d", 0, 0, 0), "SOLN STA NAME / NUM");
    }
  }
  if (!sats.empty()) {
    s += header_line(strprintf("%6d", static_cast<int>(sats.size())), "# OF SOLN SATS");
    for (size_t k = 0; k < sats.size(); k += 15) {
      std::string l;
      for (size_t j = k; j < std::min(sats.size(), k + 15); ++j) l += sats[j].str() + " ";
      s += header_line(l, "PRN LIST");
    }
  }
  s += header_line("", "END OF HEADER");

  for (const Rec& r : recs) {
    const CalendarTime c = calendar_from_gpst(GpsTime::from_seconds(r.sec));
    const double sec = std::floor(c.second + 0.5) + static_cast<double>(r.n6) * 1e-6;
    const ClockSample& cs = *r.s;
    if (!std::isfinite(cs.bias_s) || !std::isfinite(cs.sigma_s)) fail("non-finite clock value of " + r.name);
    const bool sigma = cs.sigma_s != 0.0;
    s += (r.kind == 0 ? "AR " : "AS ") + col(r.name, 4) +
         strprintf(" %4d%3d%3d%3d%3d%10.6f%3d  %20.12E", c.year, c.month, c.day, c.hour, c.minute, sec, sigma ? 2 : 1,
             cs.bias_s);
    if (sigma) s += strprintf("%20.12E", cs.sigma_s);
    s += "\n";
  }

  write_text_file(path, s);
}

}  // namespace gilnav
