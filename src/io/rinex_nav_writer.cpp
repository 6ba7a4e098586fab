// RINEX 3.04 mixed navigation writer (layout: RINEX 3.04 section 6, tables A5-A13).
#include "gilnav/io/rinex_nav_writer.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>

#include "gilnav/core/error.hpp"
#include "gilnav/io/text_file.hpp"

#include "rinex_text.hpp"

namespace gilnav {

namespace {

using rinex_text::col;
using rinex_text::header_line;
using rinex_text::current_date_utc;



// D19.12 (written with 'E'): 19 characters, 13 significant digits.
std::string d19(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%19.12E", v == 0.0 ? 0.0 : v);
  return buf;
}

std::string d12(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%12.4E", v == 0.0 ? 0.0 : v);
  return buf;
}

const std::string kSpare(19, ' ');

struct Writer {
  const std::string& path;
  std::string s;

  [[noreturn]] void fail(const std::string& what) const { throw Error("'" + path + "': " + what); }

  std::string field(double v) const {
    if (!std::isfinite(v)) fail("non-finite value in a navigation record");
    std::string f = d19(v);
    if (f.size() != 19) fail("value " + f + " does not fit D19.12");
    return f;
  }

  void epoch_line(const SatId& sat, const CalendarTime& c, double a, double b, double d) {
    char buf[64];
    const int sec = static_cast<int>(std::lround(c.second));
    std::snprintf(buf, sizeof buf, "%s %4d %02d %02d %02d %02d %02d", sat.str().c_str(), c.year, c.month, c.day, c.hour,
                  c.minute, sec);
    s += buf + field(a) + field(b) + field(d) + "\n";
  }

  // Broadcast orbit line; NaN marks a spare (blank) field; trailing blanks removed.
  void orbit(double a, double b = NAN, double c = NAN, double d = NAN) {
    std::string l = "    ";
    for (double v : {a, b, c, d}) l += std::isnan(v) ? kSpare : field(v);
    while (!l.empty() && l.back() == ' ') l.pop_back();
    s += l + "\n";
  }
};

// Calendar of an instant, rounded to the whole second, in a system's time scale.
CalendarTime epoch_in_system(GnssSystem sys, const GpsTime& t) {
  GpsTime w = GpsTime::from_seconds(t.sec() + (t.frac() >= 0.5 ? 1 : 0));
  switch (sys) {
    case GnssSystem::BeiDou: return calendar_from_gpst(w + kBdtMinusGpst);
    case GnssSystem::GLONASS: return utc_from_gpst(w);
    default: return calendar_from_gpst(w);
  }
}


void klobuchar_lines(std::string& s, const KlobucharCoefficients& k, const char* a_name, const char* b_name) {
  if (!k.valid) return;
  std::string la = col(a_name, 5), lb = col(b_name, 5);
  for (int j = 0; j < 4; ++j) {
    la += d12(k.alpha[j]);
    lb += d12(k.beta[j]);
  }
  s += header_line(la, "IONOSPHERIC CORR");
  s += header_line(lb, "IONOSPHERIC CORR");
}

}  // namespace

void write_rinex_nav(const std::string& path, const RinexNavData& data, const std::string& creation_date) {
  Writer w{path, {}};
  std::string& s = w.s;
  const RinexNavHeader& h = data.header;
  s += header_line("     3.04           N: GNSS NAV DATA    M: MIXED", "RINEX VERSION / TYPE");
  s += header_line(col("gilnav", 20) + col("", 20) + col(creation_date.empty() ? current_date_utc() : creation_date, 20),
                   "PGM / RUN BY / DATE");
  if (h.galileo_nequick.valid) {
    std::string l = "GAL  ";
    for (int j = 0; j < 3; ++j) l += d12(h.galileo_nequick.ai[j]);
    l += d12(0.0);
    s += header_line(l, "IONOSPHERIC CORR");
  }
  klobuchar_lines(s, h.gps_klobuchar, "GPSA", "GPSB");
  klobuchar_lines(s, h.qzss_klobuchar, "QZSA", "QZSB");
  klobuchar_lines(s, h.bds_klobuchar, "BDSA", "BDSB");
  for (const auto& t : h.time_corrections) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "%-4.4s %17.10E%16.9E %6d %4d", t.type.c_str(), t.a0_s, t.a1_s_s, t.ref_sow,
                  t.ref_week);
    s += header_line(buf, "TIME SYSTEM CORR");
  }
  if (h.leap_seconds >= 0) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%6d", h.leap_seconds);
    s += header_line(buf, "LEAP SECONDS");
  }
  s += header_line("", "END OF HEADER");

  for (const KeplerEphemeris& e : data.kepler) {
    const GnssSystem sys = e.sat.system;
    if (e.message == NavMessage::CNAV || e.message == NavMessage::CNV2) {
      w.fail("record " + e.sat.str() + " is " + nav_message_name(e.message) + ", which RINEX 3.04 cannot hold");
    }
    if (sys != GnssSystem::GPS && sys != GnssSystem::QZSS && sys != GnssSystem::Galileo && sys != GnssSystem::BeiDou) {
      w.fail("Keplerian record of unsupported system " + e.sat.str());
    }
    int week = e.week;
    if (week == 0) {
      if (sys == GnssSystem::BeiDou) {
        double sow = 0;
        bdt_from_gpst(e.toe, &week, &sow);
      } else {
        week = e.toe.week();
      }
    }
    w.epoch_line(e.sat, epoch_in_system(sys, e.toc), e.af0_s, e.af1_s_s, e.af2_s_s2);
    w.orbit(e.iode, e.crs_m, e.delta_n_rad_s, e.m0_rad);
    w.orbit(e.cuc_rad, e.e, e.cus_rad, e.sqrt_a_sqrtm);
    w.orbit(e.toe_sow, e.cic_rad, e.omega0_rad, e.cis_rad);
    w.orbit(e.i0_rad, e.crc_m, e.omega_rad, e.omega_dot_rad_s);
    switch (sys) {
      case GnssSystem::Galileo:
        w.orbit(e.idot_rad_s, e.data_sources, week);
        w.orbit(e.accuracy_m, e.health, e.bgd_e5a_e1_s, e.bgd_e5b_e1_s);
        w.orbit(e.transmission_sow);
        break;
      case GnssSystem::BeiDou:
        w.orbit(e.idot_rad_s, 0.0, week);
        w.orbit(e.accuracy_m, e.health, e.tgd1_b1_b3_s, e.tgd2_b2_b3_s);
        w.orbit(e.transmission_sow, e.iodc);
        break;
      default:  // GPS, QZSS: codes on L2 and L2 P flag are not kept: 0
        w.orbit(e.idot_rad_s, 0.0, week, 0.0);
        w.orbit(e.accuracy_m, e.health, e.tgd_s, e.iodc);
        w.orbit(e.transmission_sow, e.fit_interval_h);
        break;
    }
  }
  for (const GlonassEphemeris& g : data.glonass) {
    w.epoch_line(g.sat, epoch_in_system(GnssSystem::GLONASS, g.toe), g.clock_bias_s, g.rel_freq_bias, g.frame_time_s);
    w.orbit(g.p_pz90_m.x() * 1e-3, g.v_pz90_m_s.x() * 1e-3, g.a_lunisolar_m_s2.x() * 1e-3, g.health);
    w.orbit(g.p_pz90_m.y() * 1e-3, g.v_pz90_m_s.y() * 1e-3, g.a_lunisolar_m_s2.y() * 1e-3, g.frequency_channel);
    w.orbit(g.p_pz90_m.z() * 1e-3, g.v_pz90_m_s.z() * 1e-3, g.a_lunisolar_m_s2.z() * 1e-3, g.age_days);
  }

  write_text_file(path, s);
}

}  // namespace gilnav
