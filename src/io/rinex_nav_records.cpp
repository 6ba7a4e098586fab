// Decoding of single RINEX navigation records (field layout of RINEX 2.11, 3.05 and 4.00).
#include <cmath>

#include "rinex_nav_fields.hpp"

namespace gilnav {
namespace rinex_nav_detail {

namespace {

void need_lines(const std::vector<Line>& lines, size_t n) {
  if (lines.size() < n) {
    throw RecordError{lines.back().number, "truncated record (" + std::to_string(lines.size()) + " of " +
                                               std::to_string(n) + " lines)"};
  }
}

// toc in GPST from the record's epoch, read in the system's own time scale.
GpsTime toc_gpst(GnssSystem sys, const CalendarTime& c) {
  switch (sys) {
    case GnssSystem::BeiDou: return gpst_from_calendar(c) - kBdtMinusGpst;  // BDT + 14 s
    case GnssSystem::GLONASS: return gpst_from_utc(c);
    default: return gpst_from_calendar(c);  // GPST, GST and QZSST share the GPST scale
  }
}

// Absolute toe from its seconds of week, taking the week that puts it within half a week of toc
// (robust to week-number fields that are mod-1024 or refer to toc's week at a week crossover).
GpsTime toe_near_toc(GnssSystem sys, const GpsTime& toc, double toe_sow) {
  GpsTime toe;
  if (sys == GnssSystem::BeiDou) {
    int bdt_week = 0;
    double bdt_sow = 0.0;
    bdt_from_gpst(toc, &bdt_week, &bdt_sow);
    toe = gpst_from_bdt(bdt_week, toe_sow);
  } else {
    toe = GpsTime::from_week_tow(toc.week(), toe_sow);
  }
  const double d = toe - toc;
  if (d > 302400.0) toe = toe - static_cast<double>(kSecondsPerWeek);
  if (d < -302400.0) toe = toe + static_cast<double>(kSecondsPerWeek);
  return toe;
}

void check_positive(const Line& l, double v, const char* what) {
  if (!(v > 0.0)) throw RecordError{l.number, std::string(what) + " is not positive"};
}

}  // namespace

KeplerEphemeris decode_kepler(const std::vector<Line>& lines, const SatId& sat, NavMessage message,
                              bool rinex2) {
  const bool cnav = message == NavMessage::CNAV || message == NavMessage::CNV2;
  need_lines(lines, message == NavMessage::CNV2 ? 10 : (message == NavMessage::CNAV ? 9 : 8));
  const RecordFields f(lines, rinex2);
  KeplerEphemeris e;
  e.sat = sat;
  e.message = message;
  e.line = lines[0].number;
  const CalendarTime c = rinex2 ? epoch2(lines[0]) : epoch3(lines[0], 4);
  e.toc = toc_gpst(sat.system, c);
  e.af0_s = f.first(0);
  e.af1_s_s = f.first(1);
  e.af2_s_s2 = f.first(2);

  if (cnav) {
    e.a_dot_m_s = f.orbit(1, 0);
  } else {
    e.iode = static_cast<int>(f.orbit(1, 0));
  }
  e.crs_m = f.orbit(1, 1);
  e.delta_n_rad_s = f.orbit(1, 2);
  e.m0_rad = f.orbit(1, 3);
  e.cuc_rad = f.orbit(2, 0);
  e.e = f.orbit(2, 1);
  e.cus_rad = f.orbit(2, 2);
  e.sqrt_a_sqrtm = f.orbit(2, 3);
  e.toe_sow = f.orbit(3, 0);  // CNAV: t_op, replaced below
  e.cic_rad = f.orbit(3, 1);
  e.omega0_rad = f.orbit(3, 2);
  e.cis_rad = f.orbit(3, 3);
  e.i0_rad = f.orbit(4, 0);
  e.crc_m = f.orbit(4, 1);
  e.omega_rad = f.orbit(4, 2);
  e.omega_dot_rad_s = f.orbit(4, 3);
  e.idot_rad_s = f.orbit(5, 0);
  check_positive(lines[2], e.sqrt_a_sqrtm, "sqrt(A)");
  if (e.e < 0.0 || e.e >= 1.0) throw RecordError{lines[2].number, "eccentricity outside [0, 1)"};

  if (cnav) {
    // CNAV/CNAV-2: toe = toc (the epoch line); orbit 5: delta_n0_dot, URA indices; orbit 6: URA_ED,
    // health, TGD; last line: transmission time.
    e.delta_n_dot_rad_s2 = f.orbit(5, 1);
    e.health = static_cast<int>(f.orbit(6, 1));
    e.tgd_s = f.orbit(6, 2);
    e.transmission_sow = f.orbit(static_cast<int>(lines.size()) - 1, 0);
    e.toe_sow = e.toc.tow();
    e.toe = e.toc;
    e.week = e.toc.week();
    return e;
  }

  e.week = static_cast<int>(f.orbit(5, 2));
  e.accuracy_m = f.orbit(6, 0);
  e.health = static_cast<int>(f.orbit(6, 1));
  e.transmission_sow = f.orbit(7, 0);
  switch (sat.system) {
    case GnssSystem::Galileo:
      e.data_sources = static_cast<int>(f.orbit(5, 1));
      e.bgd_e5a_e1_s = f.orbit(6, 2);
      e.bgd_e5b_e1_s = f.orbit(6, 3);
      if (e.message == NavMessage::Unknown) {
        if (e.data_sources & (galileo_source::kInavE1B | galileo_source::kInavE5b)) {
          e.message = NavMessage::INAV;
        } else if (e.data_sources & galileo_source::kFnavE5a) {
          e.message = NavMessage::FNAV;
        }
      }
      break;
    case GnssSystem::BeiDou:
      e.tgd1_b1_b3_s = f.orbit(6, 2);
      e.tgd2_b2_b3_s = f.orbit(6, 3);
      e.iodc = static_cast<int>(f.orbit(7, 1));  // AODC
      break;
    default:  // GPS, QZSS
      e.tgd_s = f.orbit(6, 2);
      e.iodc = static_cast<int>(f.orbit(6, 3));
      e.fit_interval_h = f.orbit(7, 1);
      break;
  }
  e.toe = toe_near_toc(sat.system, e.toc, e.toe_sow);
  return e;
}

GlonassEphemeris decode_glonass(const std::vector<Line>& lines, const SatId& sat, bool rinex2) {
  need_lines(lines, 4);
  const RecordFields f(lines, rinex2);
  GlonassEphemeris g;
  g.sat = sat;
  g.line = lines[0].number;
  g.toe = toc_gpst(GnssSystem::GLONASS, rinex2 ? epoch2(lines[0]) : epoch3(lines[0], 4));
  g.clock_bias_s = f.first(0);
  g.rel_freq_bias = f.first(1);
  g.frame_time_s = f.first(2);
  for (int k = 0; k < 3; ++k) {
    g.p_pz90_m[k] = f.orbit(k + 1, 0) * 1e3;
    g.v_pz90_m_s[k] = f.orbit(k + 1, 1) * 1e3;
    g.a_lunisolar_m_s2[k] = f.orbit(k + 1, 2) * 1e3;
  }
  g.health = static_cast<int>(f.orbit(1, 3));
  g.frequency_channel = static_cast<int>(f.orbit(2, 3));
  g.age_days = f.orbit(3, 3);
  if (g.p_pz90_m.norm() < 1e7) throw RecordError{lines[1].number, "position radius below 10000 km"};
  if (g.frequency_channel < -7 || g.frequency_channel > 13) {
    throw RecordError{lines[2].number, "frequency channel outside -7..13"};
  }
  if (lines.size() >= 5 && !rinex2) {
    g.status_flags = static_cast<int>(f.orbit(4, 0));
    const double d = f.orbit(4, 1);
    g.delay_l1_l2_s = std::fabs(d) >= 0.999e9 ? 0.0 : d;  // .999999999999E+09 means unknown
  }
  return g;
}

KlobucharCoefficients decode_ion_klobuchar(const std::vector<Line>& lines) {
  need_lines(lines, 3);
  const RecordFields f(lines, false);
  epoch3(lines[0], 4);  // transmission time: validated, not used
  KlobucharCoefficients k;
  k.alpha = {f.first(0), f.first(1), f.first(2), f.orbit(1, 0)};
  k.beta = {f.orbit(1, 1), f.orbit(1, 2), f.orbit(1, 3), f.orbit(2, 0)};
  k.valid = true;
  return k;
}

NequickCoefficients decode_ion_nequick(const std::vector<Line>& lines) {
  need_lines(lines, 1);
  const RecordFields f(lines, false);
  epoch3(lines[0], 4);
  NequickCoefficients n;
  n.ai = {f.first(0), f.first(1), f.first(2)};
  n.valid = true;
  return n;
}

}  // namespace rinex_nav_detail
}  // namespace gilnav
