// RINEX 3.04 observation writer (layout: RINEX 3.04 section 5, tables A1-A3).
#include "gilnav/io/rinex_obs_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <ctime>
#include <map>

#include "gilnav/core/error.hpp"
#include "gilnav/core/strings.hpp"

#include "rinex_text.hpp"

namespace gilnav {

namespace {

using rinex_text::col;
using rinex_text::header_line;
using rinex_text::current_date_utc;




std::string rtrim(std::string s) {
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// GPST rounded to 1e-7 s: whole seconds and the number of 1e-7 s units.
struct Rounded {
  GpsTime whole;
  long long n7 = 0;
};

Rounded round7(const GpsTime& t) {
  Rounded r;
  long long n = std::llround(t.frac() * 1e7);
  int64_t s = t.sec();
  if (n >= 10000000LL) {
    n -= 10000000LL;
    ++s;
  }
  r.whole = GpsTime::from_seconds(s);
  r.n7 = n;
  return r;
}

CalendarTime calendar_whole(const GpsTime& whole, RinexTimeSystem ts) {
  switch (ts) {
    case RinexTimeSystem::BDT: return calendar_from_gpst(whole + kBdtMinusGpst);
    case RinexTimeSystem::GLO:
    case RinexTimeSystem::UTC: return utc_from_gpst(whole);
    default: return calendar_from_gpst(whole);
  }
}


std::string time_line(const CalendarTime& c, RinexTimeSystem ts, const char* label) {
  return header_line(strprintf("%6d%6d%6d%6d%6d%13.7f     %s", c.year, c.month, c.day, c.hour, c.minute, c.second,
                         time_system_name(ts)),
                     label);
}

}  // namespace

CalendarTime rinex_obs_calendar(const GpsTime& t, RinexTimeSystem ts) {
  const Rounded r = round7(t);
  CalendarTime c = calendar_whole(r.whole, ts);
  c.second = std::floor(c.second + 0.5) + static_cast<double>(r.n7) * 1e-7;
  return c;
}

RinexObsWriter::RinexObsWriter(const std::string& path, const RinexObsHeader& header)
    : path_(path), header_(header) {
  out_.open(path, std::ios::out | std::ios::trunc);
  if (!out_) throw Error("cannot open '" + path + "' for writing");
}

RinexObsWriter::~RinexObsWriter() {
  try {
    close();
  } catch (...) {
  }
}

void RinexObsWriter::check(const char* what) {
  if (!out_) throw Error("write failure in '" + path_ + "' (" + what + ")");
}

void RinexObsWriter::write_header(const ObsEpoch* first) {
  const RinexObsHeader& h = header_;
  std::string s;
  s += header_line(strprintf("%9.2f", 3.04) + std::string(11, ' ') + col("OBSERVATION DATA", 20) +
                       col(std::string(1, h.system_char == ' ' ? 'G' : h.system_char), 20),
                   "RINEX VERSION / TYPE");
  s += header_line(col(h.program.empty() ? "gilnav" : h.program, 20) + col(h.run_by, 20) +
                       col(h.date.empty() ? current_date_utc() : h.date, 20),
                   "PGM / RUN BY / DATE");
  for (const auto& c : h.comments) {
    for (size_t i = 0; i == 0 || i < c.size(); i += 60) s += header_line(c.substr(i, 60), "COMMENT");
  }
  s += header_line(h.marker_name, "MARKER NAME");
  if (!h.marker_number.empty()) s += header_line(h.marker_number, "MARKER NUMBER");
  if (!h.marker_type.empty()) s += header_line(h.marker_type, "MARKER TYPE");
  s += header_line(col(h.observer, 20) + col(h.agency, 40), "OBSERVER / AGENCY");
  s += header_line(col(h.receiver_number, 20) + col(h.receiver_type, 20) + col(h.receiver_version, 20),
                   "REC # / TYPE / VERS");
  s += header_line(col(h.antenna_number, 20) + col(h.antenna_type, 20), "ANT # / TYPE");
  const auto& p = h.approx_position_ecef_m;
  s += header_line(strprintf("%14.4f%14.4f%14.4f", p.x(), p.y(), p.z()), "APPROX POSITION XYZ");
  const auto& d = h.antenna_delta_hen_m;
  s += header_line(strprintf("%14.4f%14.4f%14.4f", d.x(), d.y(), d.z()), "ANTENNA: DELTA H/E/N");
  for (int sys = 0; sys < kNumGnssSystems; ++sys) {
    const auto& types = h.obs_types[sys];
    if (types.empty()) continue;
    std::string l = strprintf("%c  %3d", system_letter(GnssSystem(sys)), static_cast<int>(types.size()));
    for (size_t k = 0; k < types.size(); ++k) {
      if (k > 0 && k % 13 == 0) {
        s += header_line(l, "SYS / # / OBS TYPES");
        l = std::string(6, ' ');
      }
      l += " " + col(types[k].str(), 3);
    }
    s += header_line(l, "SYS / # / OBS TYPES");
  }
  if (!h.signal_strength_unit.empty()) s += header_line(h.signal_strength_unit, "SIGNAL STRENGTH UNIT");
  if (h.interval_s > 0) s += header_line(strprintf("%10.3f", h.interval_s), "INTERVAL");
  if (h.has_time_of_first_obs) {
    s += time_line(h.time_of_first_obs, h.time_system, "TIME OF FIRST OBS");
  } else if (first) {
    s += time_line(rinex_obs_calendar(first->time, h.time_system), h.time_system, "TIME OF FIRST OBS");
  }
  if (h.has_time_of_last_obs) {
    s += time_line(rinex_obs_calendar(h.last_obs_gpst, h.time_system), h.time_system, "TIME OF LAST OBS");
  }
  for (int pass = 0; pass < 2; ++pass) {
    for (const auto& c : pass == 0 ? h.dcbs_applied : h.pcvs_applied) {
      const char letter = c.system == GnssSystem::Unknown ? ' ' : system_letter(c.system);
      s += header_line(strprintf("%c ", letter) + col(c.program, 17) + " " + col(c.source, 40),
                       pass == 0 ? "SYS / DCBS APPLIED" : "SYS / PCVS APPLIED");
    }
  }
  for (int sys = 0; sys < kNumGnssSystems; ++sys) {
    std::map<int, std::vector<ObsCode>> by_factor;
    const auto& sf = h.scale_factors[sys];
    for (size_t i = 0; i < sf.size() && i < h.obs_types[sys].size(); ++i) {
      const int f = static_cast<int>(std::lround(sf[i]));
      if (f != 1) by_factor[f].push_back(h.obs_types[sys][i]);
    }
    for (const auto& [f, codes] : by_factor) {
      std::string l = strprintf("%c %4d  %2d", system_letter(GnssSystem(sys)), f, static_cast<int>(codes.size()));
      for (size_t k = 0; k < codes.size(); ++k) {
        if (k > 0 && k % 12 == 0) {
          s += header_line(l, "SYS / SCALE FACTOR");
          l = std::string(10, ' ');
        }
        l += " " + col(codes[k].str(), 3);
      }
      s += header_line(l, "SYS / SCALE FACTOR");
    }
  }
  for (const auto& ps : h.phase_shifts) {
    std::string l = strprintf("%c ", system_letter(ps.system)) + col(ps.code.str(), 3) + strprintf(" %8.5f", ps.shift_cycles);
    if (!ps.sats.empty()) l += strprintf("  %02d", static_cast<int>(ps.sats.size()));
    for (size_t k = 0; k < ps.sats.size(); ++k) {
      if (k > 0 && k % 10 == 0) {
        s += header_line(l, "SYS / PHASE SHIFT");
        l = std::string(18, ' ');
      }
      l += " " + ps.sats[k].str();
    }
    s += header_line(l, "SYS / PHASE SHIFT");
  }
  std::vector<int> slots;
  for (int k = 1; k < 100; ++k)
    if (h.has_glonass_fcn[k]) slots.push_back(k);
  if (!slots.empty()) {
    std::string l = strprintf("%3d ", static_cast<int>(slots.size()));
    for (size_t k = 0; k < slots.size(); ++k) {
      if (k > 0 && k % 8 == 0) {
        s += header_line(l, "GLONASS SLOT / FRQ #");
        l = std::string(4, ' ');
      }
      l += strprintf("R%02d %2d ", slots[k], h.glonass_frequency_channel[slots[k]]);
    }
    s += header_line(l, "GLONASS SLOT / FRQ #");
  }
  if (!h.glonass_code_phase_bias_m.empty() || !h.types(GnssSystem::GLONASS).empty()) {
    std::string l;
    for (size_t k = 0; k < h.glonass_code_phase_bias_m.size(); ++k) {
      if (k > 0 && k % 4 == 0) {
        s += header_line(l, "GLONASS COD/PHS/BIS");
        l.clear();
      }
      const auto& [code, bias] = h.glonass_code_phase_bias_m[k];
      l += " " + col(code.str(), 3) + strprintf(" %8.3f", bias);
    }
    s += header_line(l, "GLONASS COD/PHS/BIS");
  }
  if (h.has_leap_seconds) s += header_line(strprintf("%6d", h.leap_seconds), "LEAP SECONDS");
  if (h.num_satellites > 0) s += header_line(strprintf("%6d", h.num_satellites), "# OF SATELLITES");
  s += header_line("", "END OF HEADER");
  out_ << s;
  check("header");
  header_written_ = true;
}

void RinexObsWriter::write(const ObsEpoch& ep) {
  if (closed_) throw Error("'" + path_ + "': write after close");
  if (!header_written_) write_header(&ep);
  const CalendarTime c = rinex_obs_calendar(ep.time, header_.time_system);
  const long long isec = static_cast<long long>(std::floor(c.second));
  const long long n7 = std::llround((c.second - static_cast<double>(isec)) * 1e7);
  std::string s = strprintf("> %4d %02d %02d %02d %02d %02lld.%07lld  %1d", c.year, c.month, c.day, c.hour, c.minute, isec,
                      n7, ep.flag);
  if (ep.flag >= 2 && ep.flag <= 5) {
    s += strprintf("%3d\n", static_cast<int>(ep.special_records.size()));
    for (const auto& r : ep.special_records) s += rtrim(r) + "\n";
    out_ << s;
    check("event record");
    ++epochs_;
    return;
  }
  int nsat = 0;
  for (const auto& so : ep.sats) nsat += so.count > 0 ? 1 : 0;
  s += strprintf("%3d", nsat);
  if (ep.has_rx_clock) {
    const std::string clk = strprintf("%15.12f", ep.rx_clock_offset_s);
    if (clk.size() != 15) throw Error("'" + path_ + "': receiver clock offset does not fit F15.12");
    s += "      " + clk;
  }
  s += "\n";
  for (const auto& so : ep.sats) {
    if (so.count == 0) continue;
    const int sys = static_cast<int>(so.sat.system);
    if (sys < 0 || sys >= kNumGnssSystems || header_.obs_types[sys].empty()) {
      throw Error("'" + path_ + "': satellite " + so.sat.str() + " has no observation types in the header");
    }
    const auto& types = header_.obs_types[sys];
    const auto& sf = header_.scale_factors[sys];
    std::vector<std::string> fields(types.size(), std::string(16, ' '));
    for (const ObsSignal* sig = ep.begin(so); sig != ep.end(so); ++sig) {
      const auto it = std::find(types.begin(), types.end(), sig->code);
      if (it == types.end()) {
        throw Error("'" + path_ + "': code " + sig->code.str() + " of " + so.sat.str() +
                    " is not in the header's observation types");
      }
      const size_t i = static_cast<size_t>(it - types.begin());
      const double v = sig->value * (i < sf.size() && sf[i] > 0 ? sf[i] : 1.0);
      std::string f = strprintf("%14.3f", v);
      if (f.size() != 14 || !std::isfinite(v)) {
        throw Error("'" + path_ + "': value " + f + " of " + so.sat.str() + " " + sig->code.str() +
                    " does not fit F14.3");
      }
      f += sig->lli > 0 && sig->lli <= 9 ? static_cast<char>('0' + sig->lli) : ' ';
      f += sig->ssi > 0 && sig->ssi <= 9 ? static_cast<char>('0' + sig->ssi) : ' ';
      fields[i] = f;
    }
    std::string l = so.sat.str();
    for (const auto& f : fields) l += f;
    s += rtrim(l) + "\n";
  }
  out_ << s;
  check("epoch");
  ++epochs_;
}

void RinexObsWriter::close() {
  if (closed_) return;
  closed_ = true;
  if (!header_written_) write_header(nullptr);
  out_.flush();
  check("flush");
  out_.close();
  if (out_.fail()) throw Error("write failure in '" + path_ + "' (close)");
}

void write_rinex_obs(const std::string& path, const RinexObsHeader& header, const std::vector<ObsEpoch>& epochs) {
  RinexObsWriter w(path, header);
  for (const auto& e : epochs) w.write(e);
  w.close();
}

}  // namespace gilnav
