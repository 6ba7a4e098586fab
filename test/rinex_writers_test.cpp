// Writers of RINEX 3.04 obs/nav, SP3 and RINEX clock files: round trips through the project's readers
// (hand-built data and the ESBC real data), and RTKLIB (rnx2rtkp) reading the rewritten files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "gilnav/core/error.hpp"
#include "gilnav/gnss/ephemeris.hpp"
#include "gilnav/io/product_writers.hpp"
#include "gilnav/io/rinex_nav_writer.hpp"
#include "gilnav/io/rinex_obs_writer.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

using test::gpst;
using test::sat;

namespace fs = std::filesystem;

struct Sig {
  const char* code;
  double value;
  int lli = 0;
  int ssi = 0;
};

void add_sat(ObsEpoch& ep, const char* id, const std::vector<Sig>& sigs) {
  SatObs so;
  so.sat = sat(id);
  so.first = static_cast<uint32_t>(ep.signals.size());
  so.count = static_cast<uint16_t>(sigs.size());
  for (const auto& s : sigs) {
    ObsSignal o;
    o.code = ObsCode(s.code);
    o.value = s.value;
    o.lli = static_cast<uint8_t>(s.lli);
    o.ssi = static_cast<uint8_t>(s.ssi);
    ep.signals.push_back(o);
  }
  ep.sats.push_back(so);
}

RinexObsHeader sim_header() {
  RinexObsHeader h;
  h.version = 3.04;
  h.system_char = 'M';
  h.program = "gilnav-sim";
  h.run_by = "test";
  h.date = "20260101 000000 UTC";
  h.comments = {"urban canyon simulation", "second comment line"};
  h.marker_name = "SIM1";
  h.marker_number = "0001";
  h.marker_type = "GEODETIC";
  h.observer = "observer";
  h.agency = "gilnav";
  h.receiver_number = "123";
  h.receiver_type = "SIMRX";
  h.receiver_version = "1.0";
  h.antenna_number = "456";
  h.antenna_type = "SIMANT          NONE";
  h.approx_position_ecef_m = Eigen::Vector3d(3582105.2910, 532589.7313, 5232754.8054);
  h.antenna_delta_hen_m = Eigen::Vector3d(0.2160, 0.0, 0.0);
  h.obs_types[static_cast<int>(GnssSystem::GPS)] = {"C1C", "L1C", "D1C", "S1C", "C1W", "C2W", "L2W", "D2W",
                                                    "S2W", "C5Q", "L5Q", "D5Q", "S5Q", "C2L", "L2L"};
  h.obs_types[static_cast<int>(GnssSystem::GLONASS)] = {"C1C", "L1C", "C2P", "L2P"};
  h.obs_types[static_cast<int>(GnssSystem::Galileo)] = {"C1C", "L1C", "C5Q", "L5Q", "S1C"};
  h.obs_types[static_cast<int>(GnssSystem::BeiDou)] = {"C2I", "L2I", "C7I", "L7I"};
  h.signal_strength_unit = "DBHZ";
  h.interval_s = 0.5;
  h.time_system = RinexTimeSystem::GPS;
  const int fcn[][2] = {{1, 1}, {2, -4}, {3, 5}, {7, 5}, {9, -2}, {10, -7}, {11, 0}, {12, -1}, {13, -2}};
  for (const auto& f : fcn) {
    h.glonass_frequency_channel[f[0]] = f[1];
    h.has_glonass_fcn[f[0]] = true;
  }
  h.glonass_code_phase_bias_m = {{"C1C", -71.940}, {"C1P", -71.940}, {"C2C", -71.940}, {"C2P", -71.940}};
  PhaseShift ps;
  ps.system = GnssSystem::GPS;
  ps.code = "L2L";
  ps.shift_cycles = -0.25;
  ps.sats = {sat("G01"), sat("G03"), sat("G05"), sat("G07"), sat("G09"), sat("G11"), sat("G13"), sat("G15"),
             sat("G17"), sat("G19"), sat("G21"), sat("G23")};
  h.phase_shifts.push_back(ps);
  ps = PhaseShift{};
  ps.system = GnssSystem::Galileo;
  ps.code = "L5Q";
  h.phase_shifts.push_back(ps);
  h.has_leap_seconds = true;
  h.leap_seconds = 18;
  return h;
}

std::vector<ObsEpoch> sim_epochs() {
  std::vector<ObsEpoch> v;
  const GpsTime t0 = GpsTime::from_seconds(gpst(2020, 6, 25, 1, 2, 3.0).sec(), 0.1234567);
  for (int k = 0; k < 3; ++k) {
    ObsEpoch ep;
    ep.time = t0 + 0.5 * k;
    ep.flag = k == 1 ? 1 : 0;
    ep.has_rx_clock = k == 0;
    ep.rx_clock_offset_s = 1.234567890123e-4;
    add_sat(ep, "G05", {{"C1C", 21234567.123 + k, 0, 7},
                        {"L1C", 111587123.456 + k, 1, 7},
                        {"D1C", -1234.567, 0, 7},
                        {"S1C", 45.25, 0, 0},
                        {"C1W", 21234567.9, 0, 0},
                        {"C2W", 21234569.001, 0, 5},
                        {"L2W", 86951234.567, 4, 5},
                        {"D2W", -961.989, 0, 0},
                        {"S2W", 31.0, 0, 0},
                        {"C5Q", 21234570.333, 0, 8},
                        {"L5Q", 83333333.333, 0, 8},
                        {"D5Q", -922.111, 0, 0},
                        {"S5Q", 50.5, 0, 0},
                        {"C2L", 21234571.0, 0, 6},
                        {"L2L", 86951299.0, 0, 6}});
    // missing values in the middle (D1C, S1C) and at the end (everything after C2W)
    add_sat(ep, "G12", {{"C1C", 23456789.012, 0, 6}, {"L1C", 123263456.789 - k, 0, 6}, {"C2W", 23456790.5, 0, 4}});
    add_sat(ep, "R07", {{"C1C", 19876543.21, 0, 7}, {"L1C", 106234567.891, 2, 7}, {"L2P", 82627000.125, 0, 0}});
    add_sat(ep, "E11", {{"C1C", 25123456.789, 0, 8}, {"L5Q", 100123456.5, 0, 0}, {"S1C", 48.75, 0, 0}});
    add_sat(ep, "C01", {{"C2I", 40715949.461, 0, 5}, {"L2I", 212018673.071, 0, 5}, {"C7I", 40715946.882, 0, 6}});
    add_sat(ep, "C30", {{"L7I", -12.5, 0, 1}});
    v.push_back(ep);
  }
  return v;
}

void expect_same_epochs(const std::vector<ObsEpoch>& a, const std::vector<ObsEpoch>& b, double value_tol) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("epoch " + std::to_string(i));
    EXPECT_LE(std::fabs(a[i].time - b[i].time), 1e-7);
    EXPECT_EQ(a[i].flag, b[i].flag);
    EXPECT_EQ(a[i].has_rx_clock, b[i].has_rx_clock);
    if (a[i].has_rx_clock) {
      EXPECT_NEAR(a[i].rx_clock_offset_s, b[i].rx_clock_offset_s, 5e-13);
    }
    ASSERT_EQ(a[i].sats.size(), b[i].sats.size());
    ASSERT_EQ(a[i].signals.size(), b[i].signals.size());
    for (size_t k = 0; k < a[i].sats.size(); ++k) {
      const SatObs& sa = a[i].sats[k];
      ASSERT_EQ(sa.sat, b[i].sats[k].sat);
      ASSERT_EQ(sa.count, b[i].sats[k].count);
      for (const ObsSignal* s = a[i].begin(sa); s != a[i].end(sa); ++s) {
        const ObsSignal* r = b[i].find(sa.sat, s->code);
        ASSERT_NE(r, nullptr) << sa.sat.str() << " " << s->code.str();
        EXPECT_LE(std::fabs(r->value - s->value), value_tol) << sa.sat.str() << " " << s->code.str();
        EXPECT_EQ(r->lli, s->lli) << sa.sat.str() << " " << s->code.str();
        EXPECT_EQ(r->ssi, s->ssi) << sa.sat.str() << " " << s->code.str();
      }
    }
  }
}

TEST(RinexWriterObs, RoundTripHandBuilt) {
  const auto dir = test::temp_dir("wr_obs");
  const std::string path = (dir / "sim.rnx").string();
  const RinexObsHeader h = sim_header();
  std::vector<ObsEpoch> epochs = sim_epochs();
  write_rinex_obs(path, h, epochs);
  const RinexObsData back = read_rinex_obs(path);
  EXPECT_TRUE(back.warnings.empty()) << (back.warnings.empty() ? "" : back.warnings[0]);
  const RinexObsHeader& b = back.header;
  EXPECT_DOUBLE_EQ(b.version, 3.04);
  EXPECT_EQ(b.system_char, 'M');
  EXPECT_EQ(b.program, h.program);
  EXPECT_EQ(b.run_by, h.run_by);
  EXPECT_EQ(b.date, h.date);
  EXPECT_EQ(b.comments, h.comments);
  EXPECT_EQ(b.marker_name, h.marker_name);
  EXPECT_EQ(b.marker_number, h.marker_number);
  EXPECT_EQ(b.marker_type, h.marker_type);
  EXPECT_EQ(b.observer, h.observer);
  EXPECT_EQ(b.agency, h.agency);
  EXPECT_EQ(b.receiver_number, h.receiver_number);
  EXPECT_EQ(b.receiver_type, h.receiver_type);
  EXPECT_EQ(b.receiver_version, h.receiver_version);
  EXPECT_EQ(b.antenna_number, h.antenna_number);
  EXPECT_EQ(b.antenna_type, h.antenna_type);
  EXPECT_NEAR((b.approx_position_ecef_m - h.approx_position_ecef_m).norm(), 0.0, 1e-4);
  EXPECT_NEAR((b.antenna_delta_hen_m - h.antenna_delta_hen_m).norm(), 0.0, 1e-4);
  for (int s = 0; s < kNumGnssSystems; ++s) EXPECT_EQ(b.obs_types[s], h.obs_types[s]) << s;
  EXPECT_EQ(b.signal_strength_unit, "DBHZ");
  EXPECT_DOUBLE_EQ(b.interval_s, 0.5);
  EXPECT_EQ(b.time_system, RinexTimeSystem::GPS);
  ASSERT_TRUE(b.has_time_of_first_obs);
  EXPECT_LE(std::fabs(gpst_from_calendar(b.time_of_first_obs) - epochs[0].time), 1e-7);
  for (int k = 1; k < 100; ++k) {
    EXPECT_EQ(b.has_glonass_fcn[k], h.has_glonass_fcn[k]) << k;
    if (h.has_glonass_fcn[k]) {
      EXPECT_EQ(b.glonass_frequency_channel[k], h.glonass_frequency_channel[k]) << k;
    }
  }
  ASSERT_EQ(b.glonass_code_phase_bias_m.size(), 4u);
  EXPECT_EQ(b.glonass_code_phase_bias_m[3].first, ObsCode("C2P"));
  EXPECT_DOUBLE_EQ(b.glonass_code_phase_bias_m[3].second, -71.940);
  ASSERT_EQ(b.phase_shifts.size(), 2u);
  EXPECT_EQ(b.phase_shifts[0].code, ObsCode("L2L"));
  EXPECT_DOUBLE_EQ(b.phase_shifts[0].shift_cycles, -0.25);
  EXPECT_EQ(b.phase_shifts[0].sats, h.phase_shifts[0].sats);
  EXPECT_EQ(b.phase_shifts[1].system, GnssSystem::Galileo);
  EXPECT_TRUE(b.phase_shifts[1].sats.empty());
  EXPECT_TRUE(b.has_leap_seconds);
  EXPECT_EQ(b.leap_seconds, 18);
  expect_same_epochs(epochs, back.epochs, 0.0005 + 1e-9);
  // exact fractional second 03.1234567
  EXPECT_EQ(back.epochs[0].time.sec(), epochs[0].time.sec());
  EXPECT_NEAR(back.epochs[2].time.frac(), 0.1234567, 1e-9);

  // the text: epoch line layout, blank fields and LLI/SSI digits
  const std::string text = test::read_file(path);
  EXPECT_NE(text.find("> 2020 06 25 01 02 03.1234567  0  6       0.000123456789\n"), std::string::npos);
  EXPECT_NE(text.find("> 2020 06 25 01 02 03.6234567  1  6\n"), std::string::npos);
  const std::string g12 = "\nG12  23456789.012 6 123263456.789 6" + std::string(48, ' ') + "  23456790.500 4\n";
  EXPECT_NE(text.find(g12), std::string::npos);
  EXPECT_NE(text.find("\nC30" + std::string(48, ' ') + "       -12.500 1\n"), std::string::npos);
  EXPECT_NE(text.find(" 106234567.89127"), std::string::npos);
}

TEST(RinexWriterObs, StreamingWriterAndBdtGloTimeSystems) {
  const auto dir = test::temp_dir("wr_obs_stream");
  for (RinexTimeSystem ts : {RinexTimeSystem::BDT, RinexTimeSystem::GLO, RinexTimeSystem::GAL}) {
    SCOPED_TRACE(time_system_name(ts));
    RinexObsHeader h = sim_header();
    h.time_system = ts;
    const std::vector<ObsEpoch> epochs = sim_epochs();
    const std::string path = (dir / (std::string(time_system_name(ts)) + ".rnx")).string();
    {
      RinexObsWriter w(path, h);
      for (const auto& e : epochs) w.write(e);
      w.close();
      EXPECT_EQ(w.epochs_written(), 3);
    }
    RinexObsReader r(path);
    EXPECT_EQ(r.header().time_system, ts);
    std::vector<ObsEpoch> back;
    ObsEpoch ep;
    while (r.next(ep)) back.push_back(ep);
    EXPECT_TRUE(r.warnings().empty());
    expect_same_epochs(epochs, back, 0.0005 + 1e-9);
  }
}

TEST(RinexWriterObs, EventRecordAndErrors) {
  const auto dir = test::temp_dir("wr_obs_err");
  const RinexObsHeader h = sim_header();
  std::vector<ObsEpoch> epochs = sim_epochs();
  ObsEpoch ev;
  ev.time = epochs[1].time;
  ev.flag = 4;
  ev.special_records = {std::string("inserted comment").append(44, ' ') + "COMMENT"};
  epochs.insert(epochs.begin() + 2, ev);
  const std::string path = (dir / "ev.rnx").string();
  write_rinex_obs(path, h, epochs);
  const RinexObsData back = read_rinex_obs(path, true);
  ASSERT_EQ(back.epochs.size(), 4u);
  EXPECT_EQ(back.epochs[2].flag, 4);
  ASSERT_EQ(back.epochs[2].special_records.size(), 1u);
  EXPECT_EQ(back.epochs[2].special_records[0].substr(0, 16), "inserted comment");
  EXPECT_EQ(read_rinex_obs(path).epochs.size(), 3u);

  const std::string bad = "/nonexistent-dir-gilnav/x.rnx";
  try {
    write_rinex_obs(bad, h, sim_epochs());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos);
  }
  std::vector<ObsEpoch> unknown = sim_epochs();
  add_sat(unknown[0], "J02", {{"C1C", 1.0}});  // no QZSS types in the header
  EXPECT_THROW(write_rinex_obs((dir / "u.rnx").string(), h, unknown), Error);
  std::vector<ObsEpoch> big = sim_epochs();
  big[0].signals[0].value = 1e12;
  EXPECT_THROW(write_rinex_obs((dir / "b.rnx").string(), h, big), Error);
}

// ---- navigation ----

KeplerEphemeris kepler(const char* id, const GpsTime& toc) {
  KeplerEphemeris e;
  e.sat = sat(id);
  e.toc = toc;
  e.toe = toc;
  if (e.sat.system == GnssSystem::BeiDou) {
    int w = 0;
    bdt_from_gpst(toc, &w, &e.toe_sow);
    e.week = w;
  } else {
    e.toe_sow = toc.tow();
    e.week = toc.week();
  }
  e.af0_s = -5.154609680176e-04;
  e.af1_s_s = -6.708145150469e-11;
  e.af2_s_s2 = 1.0e-19;
  e.sqrt_a_sqrtm = e.sat.system == GnssSystem::BeiDou && e.sat.prn < 6 ? 6.493378950119e+03 : 5.153712345678e+03;
  e.e = 9.650341235101e-03;
  e.i0_rad = 9.828296477370e-01;
  e.omega0_rad = -1.832282909549e+00;
  e.omega_rad = -2.778709093141e+00;
  e.m0_rad = 2.697580724014e+00;
  e.delta_n_rad_s = 4.656539226950e-09;
  e.omega_dot_rad_s = -8.216288707934e-09;
  e.idot_rad_s = -6.996720012901e-10;
  e.cuc_rad = 8.568167686462e-07;
  e.cus_rad = 1.049041748047e-05;
  e.crc_m = 1.298750000000e+02;
  e.crs_m = 1.865625000000e+01;
  e.cic_rad = 1.862645149231e-09;
  e.cis_rad = -1.452863216400e-07;
  e.iode = 61;
  e.health = 0;
  e.accuracy_m = 2.0;
  e.transmission_sow = std::fmod(e.toe_sow - 30.0 + kSecondsPerWeek, kSecondsPerWeek);
  switch (e.sat.system) {
    case GnssSystem::Galileo:
      e.message = NavMessage::INAV;
      e.data_sources = galileo_source::kInavE1B | galileo_source::kInavE5b | galileo_source::kClockE5bE1;
      e.bgd_e5a_e1_s = -1.862645149231e-09;
      e.bgd_e5b_e1_s = -2.095475792885e-09;
      e.accuracy_m = 3.12;
      break;
    case GnssSystem::BeiDou:
      e.message = e.sat.prn < 6 ? NavMessage::D2 : NavMessage::D1;
      e.iodc = 1;
      e.tgd1_b1_b3_s = 1.0e-10;
      e.tgd2_b2_b3_s = -9.3e-09;
      break;
    default:
      e.message = NavMessage::LNAV;
      e.iodc = 317;
      e.tgd_s = -1.117587089539e-08;
      e.fit_interval_h = 4.0;
      break;
  }
  return e;
}

GlonassEphemeris glonass(const char* id, const GpsTime& toe, int k) {
  GlonassEphemeris g;
  g.sat = sat(id);
  g.toe = toe;
  g.clock_bias_s = 6.355904042721e-05;
  g.rel_freq_bias = 9.094947017729e-13;
  g.frame_time_s = 3.420000000000e+05;
  g.p_pz90_m = Eigen::Vector3d(1.090894238281e+04, -2.885726074219e+03, 2.288353955078e+04) * 1e3;
  g.v_pz90_m_s = Eigen::Vector3d(1.407806396484e+00, 2.795855522156e+00, -3.169984817505e-01) * 1e3;
  g.a_lunisolar_m_s2 = Eigen::Vector3d(-1.862645149231e-09, 0.0, -2.793967723846e-09) * 1e3;
  g.health = 0;
  g.frequency_channel = k;
  g.age_days = 1.0;
  return g;
}

void expect_rel(double a, double b, const char* what) {
  EXPECT_LE(std::fabs(a - b), 6e-13 * std::fabs(a) + 1e-300) << what << " " << a << " " << b;
}

void expect_same_kepler(const KeplerEphemeris& a, const KeplerEphemeris& b) {
  SCOPED_TRACE(a.sat.str());
  EXPECT_EQ(a.sat, b.sat);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.toc, b.toc);
  EXPECT_EQ(a.toe, b.toe);
  EXPECT_EQ(a.week, b.week);
  expect_rel(a.toe_sow, b.toe_sow, "toe_sow");
  expect_rel(a.af0_s, b.af0_s, "af0");
  expect_rel(a.af1_s_s, b.af1_s_s, "af1");
  expect_rel(a.af2_s_s2, b.af2_s_s2, "af2");
  expect_rel(a.sqrt_a_sqrtm, b.sqrt_a_sqrtm, "sqrtA");
  expect_rel(a.e, b.e, "e");
  expect_rel(a.i0_rad, b.i0_rad, "i0");
  expect_rel(a.omega0_rad, b.omega0_rad, "OMEGA0");
  expect_rel(a.omega_rad, b.omega_rad, "omega");
  expect_rel(a.m0_rad, b.m0_rad, "M0");
  expect_rel(a.delta_n_rad_s, b.delta_n_rad_s, "dn");
  expect_rel(a.omega_dot_rad_s, b.omega_dot_rad_s, "OMEGADOT");
  expect_rel(a.idot_rad_s, b.idot_rad_s, "IDOT");
  expect_rel(a.cuc_rad, b.cuc_rad, "cuc");
  expect_rel(a.cus_rad, b.cus_rad, "cus");
  expect_rel(a.crc_m, b.crc_m, "crc");
  expect_rel(a.crs_m, b.crs_m, "crs");
  expect_rel(a.cic_rad, b.cic_rad, "cic");
  expect_rel(a.cis_rad, b.cis_rad, "cis");
  expect_rel(a.tgd_s, b.tgd_s, "tgd");
  expect_rel(a.bgd_e5a_e1_s, b.bgd_e5a_e1_s, "bgd_a");
  expect_rel(a.bgd_e5b_e1_s, b.bgd_e5b_e1_s, "bgd_b");
  expect_rel(a.tgd1_b1_b3_s, b.tgd1_b1_b3_s, "tgd1");
  expect_rel(a.tgd2_b2_b3_s, b.tgd2_b2_b3_s, "tgd2");
  EXPECT_EQ(a.iode, b.iode);
  EXPECT_EQ(a.iodc, b.iodc);
  EXPECT_EQ(a.health, b.health);
  EXPECT_EQ(a.data_sources, b.data_sources);
  expect_rel(a.accuracy_m, b.accuracy_m, "accuracy");
  expect_rel(a.transmission_sow, b.transmission_sow, "tot");
  expect_rel(a.fit_interval_h, b.fit_interval_h, "fit");
  for (double dt : {-3600.0, 0.0, 1800.0, 7200.0}) {
    const GpsTime t = a.toe + dt;
    const BroadcastState sa = kepler_state(a, t), sb = kepler_state(b, t);
    EXPECT_LE((sa.p_ecef_m - sb.p_ecef_m).norm(), 1e-3) << dt;
    EXPECT_LE(std::fabs(sa.dt_sat_s - sb.dt_sat_s), 1e-12) << dt;
  }
}

void expect_same_glonass(const GlonassEphemeris& a, const GlonassEphemeris& b) {
  SCOPED_TRACE(a.sat.str());
  EXPECT_EQ(a.sat, b.sat);
  EXPECT_EQ(a.toe, b.toe);
  expect_rel(a.clock_bias_s, b.clock_bias_s, "tau");
  expect_rel(a.rel_freq_bias, b.rel_freq_bias, "gamma");
  expect_rel(a.frame_time_s, b.frame_time_s, "tk");
  for (int k = 0; k < 3; ++k) {
    expect_rel(a.p_pz90_m[k], b.p_pz90_m[k], "p");
    expect_rel(a.v_pz90_m_s[k], b.v_pz90_m_s[k], "v");
    expect_rel(a.a_lunisolar_m_s2[k], b.a_lunisolar_m_s2[k], "a");
  }
  EXPECT_EQ(a.health, b.health);
  EXPECT_EQ(a.frequency_channel, b.frequency_channel);
  expect_rel(a.age_days, b.age_days, "age");
  const BroadcastState sa = glonass_state(a, a.toe + 900.0), sb = glonass_state(b, b.toe + 900.0);
  EXPECT_LE((sa.p_ecef_m - sb.p_ecef_m).norm(), 1e-3);
}

TEST(RinexWriterNav, RoundTripHandBuilt) {
  const auto dir = test::temp_dir("wr_nav");
  RinexNavData d;
  d.header.gps_klobuchar.valid = true;
  d.header.gps_klobuchar.alpha = {4.6566e-09, 1.4901e-08, -5.9605e-08, -1.1921e-07};
  d.header.gps_klobuchar.beta = {8.1920e+04, 9.8304e+04, -6.5536e+04, -5.2429e+05};
  d.header.galileo_nequick.valid = true;
  d.header.galileo_nequick.ai = {2.8250e+01, 7.8125e-03, 1.0071e-02};
  d.header.time_corrections.push_back({"GPUT", 9.3132257462e-10, 2.664535259e-15, 589824, 2111});
  d.header.leap_seconds = 18;
  const GpsTime toc = gpst(2020, 6, 25, 2, 0, 0.0);
  for (const char* id : {"G05", "J02", "E11", "C01", "C30"}) d.kepler.push_back(kepler(id, toc));
  d.kepler.push_back(kepler("G07", gpst(2020, 6, 27, 23, 59, 44.0)));  // toe at the end of the week
  // BeiDou at a BDT week end: toc in BDT 23:59:44 Saturday
  d.kepler.push_back(kepler("C20", gpst(2020, 6, 27, 23, 59, 58.0)));
  d.glonass.push_back(glonass("R07", gpst(2020, 6, 25, 0, 15, 18.0), 5));
  d.glonass.push_back(glonass("R10", gpst(2020, 6, 25, 0, 45, 18.0), -7));
  const std::string path = (dir / "sim.nav").string();
  write_rinex_nav(path, d);
  const RinexNavData b = read_rinex_nav(path);
  EXPECT_TRUE(b.warnings.empty()) << (b.warnings.empty() ? "" : b.warnings[0]);
  EXPECT_DOUBLE_EQ(b.header.version, 3.04);
  EXPECT_EQ(b.header.file_system, 'M');
  EXPECT_EQ(b.header.leap_seconds, 18);
  ASSERT_TRUE(b.header.gps_klobuchar.valid);
  ASSERT_TRUE(b.header.galileo_nequick.valid);
  for (int j = 0; j < 4; ++j) {
    EXPECT_DOUBLE_EQ(b.header.gps_klobuchar.alpha[j], d.header.gps_klobuchar.alpha[j]);
    EXPECT_DOUBLE_EQ(b.header.gps_klobuchar.beta[j], d.header.gps_klobuchar.beta[j]);
  }
  for (int j = 0; j < 3; ++j) EXPECT_DOUBLE_EQ(b.header.galileo_nequick.ai[j], d.header.galileo_nequick.ai[j]);
  ASSERT_EQ(b.header.time_corrections.size(), 1u);
  EXPECT_EQ(b.header.time_corrections[0].type, "GPUT");
  EXPECT_NEAR(b.header.time_corrections[0].a0_s, 9.3132257462e-10, 1e-20);
  EXPECT_EQ(b.header.time_corrections[0].ref_sow, 589824);
  EXPECT_EQ(b.header.time_corrections[0].ref_week, 2111);
  ASSERT_EQ(b.kepler.size(), d.kepler.size());
  for (size_t i = 0; i < d.kepler.size(); ++i) expect_same_kepler(d.kepler[i], b.kepler[i]);
  ASSERT_EQ(b.glonass.size(), d.glonass.size());
  for (size_t i = 0; i < d.glonass.size(); ++i) expect_same_glonass(d.glonass[i], b.glonass[i]);

  const std::string text = test::read_file(path);
  EXPECT_NE(text.find("\nG05 2020 06 25 02 00 00-5.154609680176E-04-6.708145150469E-11 1.000000000000E-19\n"),
            std::string::npos);
  EXPECT_NE(text.find("\nC01 2020 06 25 01 59 46"), std::string::npos);  // BDT
  EXPECT_NE(text.find("\nR07 2020 06 25 00 15 00"), std::string::npos);  // UTC

  KeplerEphemeris cnav = kepler("G05", toc);
  cnav.message = NavMessage::CNAV;
  RinexNavData bad;
  bad.kepler.push_back(cnav);
  EXPECT_THROW(write_rinex_nav((dir / "cnav.nav").string(), bad), Error);
  try {
    write_rinex_nav("/nonexistent-dir-gilnav/x.nav", d);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir-gilnav/x.nav"), std::string::npos);
  }
}

// ---- SP3 and clock ----

TEST(ProductWriterSp3, RoundTrip) {
  const auto dir = test::temp_dir("wr_sp3");
  for (bool with_velocity : {false, true}) {
    SCOPED_TRACE(with_velocity ? "V" : "P");
    Sp3Data d;
    d.header.coord_system = "IGb14";
    d.header.orbit_type = "FIT";
    d.header.agency = "GRGS";
    d.header.interval_s = 900.0;
    const GpsTime t0 = gpst(2020, 6, 25, 0, 0, 0.0);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    int n = 0;
    for (const char* id : {"G01", "E05", "R03", "C30", "J02"}) {
      for (int k = 0; k < 4; ++k) {
        if (std::string(id) == "R03" && k == 2) continue;  // missing at one epoch
        Sp3Sample s;
        s.t = t0 + 900.0 * k;
        s.p_ecef_m = Eigen::Vector3d(-14878347.2641 + 1000.0 * k + n, 20915213.4169, 7163286.9186 - 77.7 * k);
        s.clock_s = (id[0] == 'E' && k == 1) ? nan : -9.419566e-6 + 1e-9 * k + 1e-10 * n;
        if (with_velocity && id[0] != 'J') {
          s.has_velocity = true;
          s.v_ecef_mps = Eigen::Vector3d(123.4567891, -2345.6789012, 3210.9876543);
          s.clock_rate = id[0] == 'C' ? nan : 1.234e-12;
        }
        s.clock_event = id[0] == 'G' && k == 3;
        s.predicted = id[0] == 'C' && k == 3;
        s.maneuver = id[0] == 'J' && k == 0;
        d.samples[sat(id)].push_back(s);
      }
      ++n;
    }
    const std::string path = (dir / (with_velocity ? "v.sp3" : "p.sp3")).string();
    write_sp3(path, d);
    const Sp3Data b = read_sp3(path);
    EXPECT_TRUE(b.warnings.empty()) << (b.warnings.empty() ? "" : b.warnings[0]);
    EXPECT_EQ(b.header.version, 'c');
    EXPECT_EQ(b.header.has_velocity, with_velocity);
    EXPECT_EQ(b.header.num_epochs, 4);
    EXPECT_DOUBLE_EQ(b.header.interval_s, 900.0);
    EXPECT_EQ(b.header.first_epoch, t0);
    EXPECT_EQ(b.header.coord_system, "IGb14");
    EXPECT_EQ(b.header.orbit_type, "FIT");
    EXPECT_EQ(b.header.agency, "GRGS");
    EXPECT_EQ(b.header.time_system, "GPS");
    EXPECT_EQ(b.header.satellites.size(), 5u);
    ASSERT_EQ(b.samples.size(), d.samples.size());
    for (const auto& [id, v] : d.samples) {
      SCOPED_TRACE(id.str());
      ASSERT_TRUE(b.has(id));
      const auto& w = b.samples.at(id);
      ASSERT_EQ(w.size(), v.size());
      for (size_t k = 0; k < v.size(); ++k) {
        EXPECT_EQ(w[k].t, v[k].t);
        EXPECT_LE((w[k].p_ecef_m - v[k].p_ecef_m).cwiseAbs().maxCoeff(), 0.0005 + 1e-9);
        if (std::isnan(v[k].clock_s)) {
          EXPECT_TRUE(std::isnan(w[k].clock_s));
        } else {
          EXPECT_NEAR(w[k].clock_s, v[k].clock_s, 0.5e-12 + 1e-18);
        }
        EXPECT_EQ(w[k].has_velocity, v[k].has_velocity);
        if (v[k].has_velocity) {
          EXPECT_LE((w[k].v_ecef_mps - v[k].v_ecef_mps).cwiseAbs().maxCoeff(), 0.5e-7 + 1e-12);
          if (std::isnan(v[k].clock_rate)) {
            EXPECT_TRUE(std::isnan(w[k].clock_rate));
          } else {
            EXPECT_NEAR(w[k].clock_rate, v[k].clock_rate, 0.5e-16);
          }
        }
        EXPECT_EQ(w[k].clock_event, v[k].clock_event);
        EXPECT_EQ(w[k].predicted, v[k].predicted);
        EXPECT_EQ(w[k].maneuver, v[k].maneuver);
      }
    }
  }
  EXPECT_THROW(write_sp3("/nonexistent-dir-gilnav/x.sp3", Sp3Data{}), Error);
}

TEST(ProductWriterClock, RoundTrip) {
  const auto dir = test::temp_dir("wr_clk");
  RinexClockData d;
  d.header.analysis_center = "GRG  CNES/CLS TOULOUSE";
  d.header.pcvs_applied = {"G ANTEX  igs14.atx"};
  const GpsTime t0 = gpst(2020, 6, 25, 0, 0, 0.0);
  int n = 0;
  for (const char* id : {"G01", "G12", "E05", "R03", "C30"}) {
    for (int k = 0; k < 5; ++k) {
      ClockSample s;
      s.t = t0 + 30.0 * k + (k == 4 ? 0.5 : 0.0);
      s.bias_s = -8.815374128340e-04 * (n + 1) + 1.0e-11 * k;
      s.sigma_s = k % 2 ? 3.3e-11 : 0.0;
      d.satellites[sat(id)].push_back(s);
    }
    ++n;
  }
  for (int k = 0; k < 3; ++k) d.receivers["ESBC"].push_back(ClockSample{t0 + 30.0 * k, 1.23456789e-7 * (k + 1), 0.0});
  const std::string path = (dir / "sim.clk").string();
  write_rinex_clock(path, d);
  RinexClockReadOptions opt;
  opt.keep_receivers = true;
  const RinexClockData b = read_rinex_clock(path, opt);
  EXPECT_TRUE(b.warnings.empty()) << (b.warnings.empty() ? "" : b.warnings[0]);
  EXPECT_DOUBLE_EQ(b.header.version, 3.00);
  EXPECT_EQ(b.header.time_system, "GPS");
  EXPECT_EQ(b.header.analysis_center, d.header.analysis_center);
  EXPECT_EQ(b.header.pcvs_applied, d.header.pcvs_applied);
  EXPECT_EQ(b.header.data_types, (std::vector<std::string>{"AR", "AS"}));
  ASSERT_EQ(b.satellites.size(), d.satellites.size());
  for (const auto& [id, v] : d.satellites) {
    SCOPED_TRACE(id.str());
    ASSERT_TRUE(b.has(id));
    const auto& w = b.satellites.at(id);
    ASSERT_EQ(w.size(), v.size());
    for (size_t k = 0; k < v.size(); ++k) {
      EXPECT_LE(std::fabs(w[k].t - v[k].t), 1e-9);
      expect_rel(v[k].bias_s, w[k].bias_s, "bias");
      expect_rel(v[k].sigma_s, w[k].sigma_s, "sigma");
    }
  }
  ASSERT_EQ(b.receivers.count("ESBC"), 1u);
  ASSERT_EQ(b.receivers.at("ESBC").size(), 3u);
  expect_rel(b.receivers.at("ESBC")[2].bias_s, 3 * 1.23456789e-7, "receiver");
  const std::string text = test::read_file(path);
  EXPECT_NE(text.find("\nAS G01  2020  6 25  0  0  0.000000  1   -8.815374128340E-04\n"), std::string::npos);
  EXPECT_THROW(write_rinex_clock("/nonexistent-dir-gilnav/x.clk", d), Error);
}

TEST(ProductWriterErrors, WriteFailureNamesThePath) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::string full = "/dev/full";
  const auto expect_error = [&](const std::function<void()>& f, const char* what) {
    try {
      f();
      ADD_FAILURE() << what << ": no error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(full), std::string::npos) << what << ": " << e.what();
    }
  };
  expect_error([&] { write_rinex_obs(full, sim_header(), sim_epochs()); }, "obs");
  RinexNavData nav;
  nav.kepler.push_back(kepler("G05", gpst(2020, 6, 25, 2, 0, 0.0)));
  expect_error([&] { write_rinex_nav(full, nav); }, "nav");
  Sp3Data sp3;
  Sp3Sample smp;
  smp.t = gpst(2020, 6, 25, 0, 0, 0.0);
  smp.p_ecef_m = Eigen::Vector3d(1e7, 2e7, 3e6);
  sp3.samples[sat("G01")].push_back(smp);
  expect_error([&] { write_sp3(full, sp3); }, "sp3");
  RinexClockData clk;
  clk.satellites[sat("G01")].push_back(ClockSample{smp.t, 1e-4, 0.0});
  expect_error([&] { write_rinex_clock(full, clk); }, "clk");
}

// ---- real data (ESBC, 2020-06-25) ----

const char* kEsbc = "esbc-2020-177";

bool have_esbc() { return fs::exists(test::shared_data(kEsbc)); }

struct PosLine {
  std::string time;
  double x, y, z;
  int q, ns;
};

std::vector<PosLine> read_pos(const std::string& path) {
  std::vector<PosLine> v;
  std::istringstream in(test::read_file(path));
  std::string l;
  while (std::getline(in, l)) {
    if (l.empty() || l[0] == '%') continue;
    std::istringstream ls(l);
    std::string d, t;
    PosLine p{};
    ls >> d >> t >> p.x >> p.y >> p.z >> p.q >> p.ns;
    if (!ls) continue;
    p.time = d + " " + t;
    v.push_back(p);
  }
  return v;
}

TEST(RinexWriterRealData, EsbcObsNavRoundTripAndRtklib) {
  if (!have_esbc()) GTEST_SKIP() << "shared data " << test::shared_data(kEsbc) << " absent";
  const auto dir = test::temp_dir("wr_esbc");
  const std::string obs_gz = test::shared_data(std::string(kEsbc) + "/obs/ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz");
  const std::string nav_gz = test::shared_data(std::string(kEsbc) + "/nav/ESBC00DNK_R_20201770000_01D_MN.rnx.gz");

  RinexObsReader r(obs_gz);
  RinexObsHeader header = r.header();
  std::vector<ObsEpoch> epochs;
  ObsEpoch ep;
  while (epochs.size() < 120 && r.next(ep)) epochs.push_back(ep);
  ASSERT_EQ(epochs.size(), 120u);
  header.last_obs_gpst = epochs.back().time;  // the excerpt ends after 120 epochs
  const std::string obs_out = (dir / "ESBC_rewritten.rnx").string();
  write_rinex_obs(obs_out, header, epochs);
  const RinexObsData back = read_rinex_obs(obs_out);
  EXPECT_TRUE(back.warnings.empty()) << (back.warnings.empty() ? "" : back.warnings[0]);
  for (int s = 0; s < kNumGnssSystems; ++s) EXPECT_EQ(back.header.obs_types[s], header.obs_types[s]);
  EXPECT_EQ(back.header.marker_name, header.marker_name);
  EXPECT_EQ(back.header.antenna_type, header.antenna_type);
  EXPECT_EQ(back.header.has_glonass_fcn, header.has_glonass_fcn);
  EXPECT_EQ(back.header.glonass_frequency_channel, header.glonass_frequency_channel);
  EXPECT_EQ(back.header.phase_shifts.size(), header.phase_shifts.size());
  expect_same_epochs(epochs, back.epochs, 0.0);  // the same decimal text: identical doubles
  for (size_t i = 0; i < epochs.size(); ++i) ASSERT_EQ(back.epochs[i].time, epochs[i].time);

  const RinexNavData nav = read_rinex_nav(nav_gz);
  const std::string nav_out = (dir / "ESBC_rewritten.nav").string();
  write_rinex_nav(nav_out, nav);
  const RinexNavData nav_back = read_rinex_nav(nav_out);
  EXPECT_TRUE(nav_back.warnings.empty()) << (nav_back.warnings.empty() ? "" : nav_back.warnings[0]);
  ASSERT_EQ(nav_back.kepler.size(), nav.kepler.size());
  ASSERT_EQ(nav_back.glonass.size(), nav.glonass.size());
  EXPECT_GT(nav.kepler.size(), 1000u);
  for (size_t i = 0; i < nav.kepler.size(); ++i) {
    const KeplerEphemeris& a = nav.kepler[i];
    const KeplerEphemeris& b = nav_back.kepler[i];
    ASSERT_EQ(a.sat, b.sat) << i;
    ASSERT_EQ(a.toe, b.toe) << a.sat.str() << " " << i;
    EXPECT_EQ(a.message, b.message) << i;
    for (double dt : {-1800.0, 0.0, 3600.0}) {
      const BroadcastState sa = kepler_state(a, a.toe + dt), sb = kepler_state(b, b.toe + dt);
      EXPECT_LE((sa.p_ecef_m - sb.p_ecef_m).norm(), 1e-3) << a.sat.str() << " " << i;
      EXPECT_LE(std::fabs(sa.dt_sat_s - sb.dt_sat_s), 1e-12) << a.sat.str() << " " << i;
    }
  }
  for (size_t i = 0; i < nav.glonass.size(); ++i) {
    ASSERT_EQ(nav.glonass[i].sat, nav_back.glonass[i].sat);
    ASSERT_EQ(nav.glonass[i].toe, nav_back.glonass[i].toe);
    const BroadcastState sa = glonass_state(nav.glonass[i], nav.glonass[i].toe + 600.0);
    const BroadcastState sb = glonass_state(nav_back.glonass[i], nav_back.glonass[i].toe + 600.0);
    EXPECT_LE((sa.p_ecef_m - sb.p_ecef_m).norm(), 1e-3) << nav.glonass[i].sat.str();
  }

  // RTKLIB: SPP on the rewritten files and on the originals over the same span agree.
  if (test::run("command -v rnx2rtkp").status != 0) GTEST_SKIP() << "rnx2rtkp not installed";
  const std::string obs_orig = (dir / "ESBC_orig.rnx").string();
  const std::string nav_orig = (dir / "ESBC_orig.nav").string();
  ASSERT_EQ(test::run("gzip -dc '" + obs_gz + "' > '" + obs_orig + "'").status, 0);
  ASSERT_EQ(test::run("gzip -dc '" + nav_gz + "' > '" + nav_orig + "'").status, 0);
  const auto span = [](const GpsTime& t) {
    const CalendarTime c = calendar_from_gpst(t);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%04d/%02d/%02d %02d:%02d:%02d", c.year, c.month, c.day, c.hour, c.minute,
                  static_cast<int>(c.second));
    return std::string(buf);
  };
  const std::string ts = span(epochs.front().time), te = span(epochs.back().time);
  // navsys 9: GPS + Galileo (the minimal configuration); 45: GPS + GLONASS + Galileo + BeiDou.
  for (int navsys : {9, 45}) {
    SCOPED_TRACE("navsys " + std::to_string(navsys));
    const std::string conf = test::write_file(dir / ("spp" + std::to_string(navsys) + ".conf"),
                                              "pos1-posmode       =single\n"
                                              "pos1-navsys        =" + std::to_string(navsys) + "\n"
                                              "out-solformat      =xyz\n");
    const auto spp = [&](const std::string& obs_file, const std::string& nav_file, const std::string& out) {
      const auto res = test::run("(rnx2rtkp -k '" + conf + "' -ts " + ts + " -te " + te + " -o '" + out + "' '" +
                                 obs_file + "' '" + nav_file + "' 2>/dev/null)");
      EXPECT_EQ(res.status, 0) << res.out;
      return read_pos(out);
    };
    const std::string tag = std::to_string(navsys);
    const auto ours = spp(obs_out, nav_out, (dir / ("rewritten" + tag + ".pos")).string());
    const auto orig = spp(obs_orig, nav_orig, (dir / ("orig" + tag + ".pos")).string());
    ASSERT_GT(orig.size(), 100u);
    ASSERT_EQ(ours.size(), orig.size());
    for (size_t i = 0; i < orig.size(); ++i) {
      EXPECT_EQ(ours[i].time, orig[i].time);
      EXPECT_LE(std::fabs(ours[i].x - orig[i].x), 1e-3) << orig[i].time;
      EXPECT_LE(std::fabs(ours[i].y - orig[i].y), 1e-3) << orig[i].time;
      EXPECT_LE(std::fabs(ours[i].z - orig[i].z), 1e-3) << orig[i].time;
      EXPECT_EQ(ours[i].q, orig[i].q);
      EXPECT_EQ(ours[i].ns, orig[i].ns);
    }
  }
  if (!HasFailure() && !std::getenv("GILNAV_KEEP_TEST_FILES")) fs::remove_all(dir);
}

void expect_same_sp3(const Sp3Data& a, const Sp3Data& b) {
  EXPECT_EQ(a.header.first_epoch, b.header.first_epoch);
  EXPECT_EQ(a.header.num_epochs, b.header.num_epochs);
  EXPECT_DOUBLE_EQ(a.header.interval_s, b.header.interval_s);
  EXPECT_EQ(a.header.satellites, b.header.satellites);
  EXPECT_EQ(a.header.coord_system, b.header.coord_system);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (const auto& [id, v] : a.samples) {
    ASSERT_TRUE(b.has(id)) << id.str();
    const auto& w = b.samples.at(id);
    ASSERT_EQ(v.size(), w.size()) << id.str();
    for (size_t k = 0; k < v.size(); ++k) {
      ASSERT_EQ(v[k].t, w[k].t);
      EXPECT_LE((v[k].p_ecef_m - w[k].p_ecef_m).cwiseAbs().maxCoeff(), 1e-6) << id.str();
      EXPECT_TRUE(std::isnan(v[k].clock_s) ? std::isnan(w[k].clock_s) : std::fabs(v[k].clock_s - w[k].clock_s) < 1e-15)
          << id.str();
      EXPECT_EQ(v[k].clock_event, w[k].clock_event);
      EXPECT_EQ(v[k].predicted, w[k].predicted);
    }
  }
}

TEST(ProductWriterRealData, EsbcSp3ClkRoundTripAndRtklib) {
  if (!have_esbc()) GTEST_SKIP() << "shared data " << test::shared_data(kEsbc) << " absent";
  const auto dir = test::temp_dir("wr_esbc_prod");
  const std::string prod = test::shared_data(std::string(kEsbc) + "/products/");
  const std::vector<std::string> sp3_names = {"GRG0MGXFIN_20201760000_01D_15M_ORB.SP3.gz",
                                              "GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz"};
  std::vector<std::string> sp3_out;
  for (const auto& n : sp3_names) {
    SCOPED_TRACE(n);
    const Sp3Data a = read_sp3(prod + n);
    const std::string out = (dir / (n.substr(0, 22) + ".sp3")).string();
    write_sp3(out, a);
    const Sp3Data b = read_sp3(out);
    EXPECT_TRUE(b.warnings.empty()) << (b.warnings.empty() ? "" : b.warnings[0]);
    expect_same_sp3(a, b);
    sp3_out.push_back(out);
  }
  const std::string clk_gz = prod + "GRG0MGXFIN_20201770000_01D_30S_CLK.CLK.gz";
  const RinexClockData ca = read_rinex_clock(clk_gz);
  const std::string clk_out = (dir / "GRG_rewritten.clk").string();
  write_rinex_clock(clk_out, ca);
  const RinexClockData cb = read_rinex_clock(clk_out);
  EXPECT_TRUE(cb.warnings.empty()) << (cb.warnings.empty() ? "" : cb.warnings[0]);
  ASSERT_EQ(ca.satellites.size(), cb.satellites.size());
  for (const auto& [id, v] : ca.satellites) {
    ASSERT_TRUE(cb.has(id)) << id.str();
    const auto& w = cb.satellites.at(id);
    ASSERT_EQ(v.size(), w.size()) << id.str();
    for (size_t k = 0; k < v.size(); ++k) {
      ASSERT_EQ(v[k].t, w[k].t);
      EXPECT_LE(std::fabs(v[k].bias_s - w[k].bias_s), 6e-13 * std::fabs(v[k].bias_s)) << id.str();
      EXPECT_LE(std::fabs(v[k].sigma_s - w[k].sigma_s), 6e-13 * std::fabs(v[k].sigma_s)) << id.str();
    }
  }

  // RTKLIB: single-point positioning with precise orbits/clocks (first hour) from the original and the
  // rewritten products agree.
  if (test::run("command -v rnx2rtkp").status != 0) GTEST_SKIP() << "rnx2rtkp not installed";
  const std::string obs_gz = test::shared_data(std::string(kEsbc) + "/obs/ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz");
  const std::string nav_gz = test::shared_data(std::string(kEsbc) + "/nav/ESBC00DNK_R_20201770000_01D_MN.rnx.gz");
  const std::string obs = (dir / "ESBC.rnx").string(), nav = (dir / "ESBC.nav").string();
  ASSERT_EQ(test::run("gzip -dc '" + obs_gz + "' > '" + obs + "'").status, 0);
  ASSERT_EQ(test::run("gzip -dc '" + nav_gz + "' > '" + nav + "'").status, 0);
  std::vector<std::string> sp3_orig;
  for (const auto& n : sp3_names) {
    sp3_orig.push_back((dir / ("orig_" + n.substr(0, 22) + ".sp3")).string());
    ASSERT_EQ(test::run("gzip -dc '" + prod + n + "' > '" + sp3_orig.back() + "'").status, 0);
  }
  const std::string clk_orig = (dir / "orig.clk").string();
  ASSERT_EQ(test::run("gzip -dc '" + clk_gz + "' > '" + clk_orig + "'").status, 0);
  const std::string conf = test::write_file(dir / "spp_precise.conf",
                                            "pos1-posmode       =single\n"
                                            "pos1-navsys        =9\n"
                                            "pos1-sateph        =precise\n"
                                            "out-solformat      =xyz\n");
  const auto spp = [&](const std::vector<std::string>& sp3, const std::string& clk, const std::string& out) {
    const auto res = test::run("(rnx2rtkp -k '" + conf + "' -ts 2020/06/25 00:00:00 -te 2020/06/25 00:59:30 -o '" +
                               out + "' '" + obs + "' '" + nav + "' '" + sp3[0] + "' '" + sp3[1] + "' '" + clk +
                               "' 2>/dev/null)");
    EXPECT_EQ(res.status, 0) << res.out;
    return read_pos(out);
  };
  const auto ours = spp(sp3_out, clk_out, (dir / "rewritten.pos").string());
  const auto orig = spp(sp3_orig, clk_orig, (dir / "orig.pos").string());
  ASSERT_GT(orig.size(), 100u);
  ASSERT_EQ(ours.size(), orig.size());
  for (size_t i = 0; i < orig.size(); ++i) {
    EXPECT_EQ(ours[i].time, orig[i].time);
    EXPECT_LE(std::fabs(ours[i].x - orig[i].x), 1e-3) << orig[i].time;
    EXPECT_LE(std::fabs(ours[i].y - orig[i].y), 1e-3) << orig[i].time;
    EXPECT_LE(std::fabs(ours[i].z - orig[i].z), 1e-3) << orig[i].time;
    EXPECT_EQ(ours[i].ns, orig[i].ns);
  }
  if (!HasFailure() && !std::getenv("GILNAV_KEEP_TEST_FILES")) fs::remove_all(dir);
}

}  // namespace
}  // namespace gilnav
