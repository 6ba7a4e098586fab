// Observation quality statistics: a hand-written RINEX 3.03 file with figures computed by hand, the
// UrbanNav TST F9P rover file against its reference figures, and `gilnav obsstats` (--json, bad path).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gilnav/core/error.hpp"
#include "gilnav/eval/observation_statistics.hpp"
#include "gilnav/io/rinex_obs.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

std::string hdr(const std::string& content, const std::string& label) {
  std::string s = content;
  s.resize(60, ' ');
  return s + label + "\n";
}

// One observation field: F14.3, LLI, SSI (blank).
std::string ob(double v, int lli = 0) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%14.3f%c ", v, lli ? static_cast<char>('0' + lli) : ' ');
  return buf;
}
const std::string kBlank(16, ' ');

std::string epoch_line(int sec, int flag, int n) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "> 2021 05 17 00 00 %10.7f  %d%3d\n", static_cast<double>(sec), flag, n);
  return buf;
}

std::string sat_line(const std::string& sat, const std::vector<std::string>& fields) {
  std::string s = sat;
  for (const auto& f : fields) s += f;
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s + "\n";
}

// G: C1C L1C S1C C2L L2L S2L; E: C1C L1C S1C C7Q L7Q S7Q; C: C2I L2I S2I C7I L7I S7I.
// Epochs at 0, 1, 2 and 5 s (one gap of 3 s, 2 epochs missing), an event record (flag 2) at 3 s.
//   t=0: G01 C1C L1C(LLI 1) S1C 40 C2L L2L S2L 35; G02 C1C S1C 30 C2L S2L 28; E11 C1C L1C S1C 45 C7Q S7Q 42;
//        C06 C2I S2I 0 (0 = no value)
//   t=1: G01 C1C L1C(LLI 3) S1C 41; E11 C7Q L7Q(LLI 1) S7Q 38; C06 C2I L2I S2I 33 C7I S7I 31
//   t=2: G02 S1C 25 (no code: not tracked)
//   t=5: G01 C1C L1C S1C 39 C2L S2L 30; E11 C1C S1C 36
std::string hand_file() {
  std::string t;
  t += hdr("     3.03           OBSERVATION DATA    M", "RINEX VERSION / TYPE");
  t += hdr("gilnav test", "PGM / RUN BY / DATE");
  t += hdr("G    6 C1C L1C S1C C2L L2L S2L", "SYS / # / OBS TYPES");
  t += hdr("E    6 C1C L1C S1C C7Q L7Q S7Q", "SYS / # / OBS TYPES");
  t += hdr("C    6 C2I L2I S2I C7I L7I S7I", "SYS / # / OBS TYPES");
  t += hdr("DBHZ", "SIGNAL STRENGTH UNIT");
  t += hdr("  2021     5    17     0     0    0.0000000     GPS", "TIME OF FIRST OBS");
  t += hdr("", "END OF HEADER");
  const double c = 21000000.0, l = 110000000.0;
  t += epoch_line(0, 0, 4);
  t += sat_line("G01", {ob(c), ob(l, 1), ob(40), ob(c), ob(l), ob(35)});
  t += sat_line("G02", {ob(c), kBlank, ob(30), ob(c), kBlank, ob(28)});
  t += sat_line("E11", {ob(c), ob(l), ob(45), ob(c), kBlank, ob(42)});
  t += sat_line("C06", {ob(c), kBlank, ob(0)});
  t += epoch_line(1, 0, 3);
  t += sat_line("G01", {ob(c), ob(l, 3), ob(41)});
  t += sat_line("E11", {kBlank, kBlank, kBlank, ob(c), ob(l, 1), ob(38)});
  t += sat_line("C06", {ob(c), ob(l), ob(33), ob(c), kBlank, ob(31)});
  t += epoch_line(2, 0, 1);
  t += sat_line("G02", {kBlank, kBlank, ob(25)});
  t += epoch_line(3, 2, 0);
  t += epoch_line(5, 0, 2);
  t += sat_line("G01", {ob(c), ob(l), ob(39), ob(c), kBlank, ob(30)});
  t += sat_line("E11", {ob(c), kBlank, ob(36)});
  return t;
}

std::string write_hand_file(const std::string& name) {
  const auto d = test::temp_dir(name);
  return test::write_file(d / "hand.rnx", hand_file());
}

GpsTime at(int sec) {
  CalendarTime ct;
  ct.year = 2021, ct.month = 5, ct.day = 17, ct.second = sec;
  return gpst_from_calendar(ct);
}

TEST(ObservationStatistics, HandFilePrimaryBand) {
  const ObservationStatistics s = observation_statistics(write_hand_file("obsstats_primary"));
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
  EXPECT_EQ(s.epochs, 4);  // the event record is not an epoch
  ASSERT_EQ(s.systems.size(), 3u);
  EXPECT_EQ(s.systems[0], GnssSystem::GPS);
  EXPECT_EQ(s.systems[1], GnssSystem::Galileo);
  EXPECT_EQ(s.systems[2], GnssSystem::BeiDou);
  ASSERT_TRUE(s.interval_s);
  EXPECT_DOUBLE_EQ(*s.interval_s, 1.0);
  EXPECT_EQ(s.epoch_gaps, 1);
  EXPECT_EQ(s.missing_epochs, 2);
  EXPECT_DOUBLE_EQ(s.span_s, 5.0);
  EXPECT_EQ(*s.first_epoch, at(0));
  EXPECT_EQ(*s.last_epoch, at(5));
  // Tracked on the primary band: 4 + 2 (E11 has band 7 only) + 0 + 2 = 8 over 4 epochs.
  EXPECT_EQ(s.total.satellites, 4);
  EXPECT_DOUBLE_EQ(s.total.sats_tracked_mean, 2.0);
  EXPECT_DOUBLE_EQ(s.system(GnssSystem::GPS).sats_tracked_mean, 1.0);
  EXPECT_DOUBLE_EQ(s.system(GnssSystem::Galileo).sats_tracked_mean, 0.5);
  EXPECT_DOUBLE_EQ(s.system(GnssSystem::BeiDou).sats_tracked_mean, 0.5);
  // Primary codes: t0 G01 G02* E11 C06*, t1 G01 C06, t5 G01 E11* (* no phase on the band).
  EXPECT_EQ(s.total.code_obs, 8);
  EXPECT_EQ(s.total.code_without_phase, 3);
  EXPECT_DOUBLE_EQ(*s.total.code_without_phase_share, 3.0 / 8.0);
  // Primary phases: G01 L1C LLI 1, 3, 0; E11 L1C 0; C06 L2I 0.
  EXPECT_EQ(s.total.phase_obs, 5);
  EXPECT_EQ(s.total.phase_lli, 2);
  EXPECT_DOUBLE_EQ(*s.total.phase_lli_share, 0.4);
  // C/N0 25 30 33 36 39 40 41 45 (C06's 0 left out): median rank 3.5, p10 rank 0.7, p90 rank 6.3.
  EXPECT_EQ(s.total.cn0_obs, 8);
  EXPECT_NEAR(*s.total.cn0_median_dbhz, 37.5, 1e-9);
  EXPECT_NEAR(*s.total.cn0_p10_dbhz, 28.5, 1e-9);
  EXPECT_NEAR(*s.total.cn0_p90_dbhz, 42.2, 1e-9);
  EXPECT_NEAR(*s.system(GnssSystem::GPS).cn0_median_dbhz, 39.0, 1e-9);  // 25 30 39 40 41
  // Codes on two bands: t0 G01 G02 E11, t1 C06, t5 G01.
  EXPECT_DOUBLE_EQ(s.total.sats_dual_freq_code_mean, 5.0 / 4.0);
  EXPECT_EQ(s.system(GnssSystem::Galileo).code_obs, 2);
  EXPECT_DOUBLE_EQ(*s.system(GnssSystem::Galileo).phase_lli_share, 0.0);  // E11 L1C LLI 0
}

TEST(ObservationStatistics, HandFileAllBands) {
  ObsStatsOptions opt;
  opt.bands = ObsStatsBands::All;
  const ObservationStatistics s = observation_statistics(write_hand_file("obsstats_all"), opt);
  EXPECT_EQ(s.epochs, 4);
  EXPECT_DOUBLE_EQ(s.total.sats_tracked_mean, 9.0 / 4.0);  // E11 at t1 on band 7 now counts
  EXPECT_EQ(s.total.code_obs, 14);
  EXPECT_EQ(s.total.code_without_phase, 7);
  EXPECT_EQ(s.total.phase_obs, 7);
  EXPECT_EQ(s.total.phase_lli, 3);
  EXPECT_DOUBLE_EQ(*s.total.phase_lli_share, 3.0 / 7.0);
  // 25 28 30 30 31 33 35 36 38 39 40 41 42 45
  EXPECT_EQ(s.total.cn0_obs, 14);
  EXPECT_NEAR(*s.total.cn0_median_dbhz, 35.5, 1e-9);
  EXPECT_NEAR(*s.total.cn0_p10_dbhz, 28.6, 1e-9);
  EXPECT_NEAR(*s.total.cn0_p90_dbhz, 41.7, 1e-9);
  EXPECT_DOUBLE_EQ(s.total.sats_dual_freq_code_mean, 5.0 / 4.0);  // independent of the band option
}

TEST(ObservationStatistics, SystemsAndWindow) {
  const std::string f = write_hand_file("obsstats_sel");
  ObsStatsOptions opt;
  opt.systems = parse_system_letters("GC");
  ObservationStatistics s = observation_statistics(f, opt);
  ASSERT_EQ(s.systems.size(), 2u);
  EXPECT_EQ(s.epochs, 4);
  EXPECT_DOUBLE_EQ(s.total.sats_tracked_mean, 6.0 / 4.0);
  EXPECT_EQ(s.total.code_obs, 6);
  EXPECT_EQ(s.total.code_without_phase, 2);
  EXPECT_EQ(s.system(GnssSystem::Galileo).code_obs, 0);

  ObsStatsOptions w;
  w.from = at(1);
  w.to = at(2);
  s = observation_statistics(f, w);
  EXPECT_EQ(s.epochs, 2);
  EXPECT_DOUBLE_EQ(s.total.sats_tracked_mean, 1.0);  // G01, C06 at t1; none at t2
  EXPECT_EQ(s.epoch_gaps, 0);
  EXPECT_DOUBLE_EQ(*s.interval_s, 1.0);
}

TEST(ObservationStatistics, EpochsInMemoryMatchTheFile) {
  const std::string f = write_hand_file("obsstats_mem");
  const RinexObsData d = read_rinex_obs(f, true);
  const ObservationStatistics a = observation_statistics(f);
  const ObservationStatistics b = observation_statistics(d.epochs);
  EXPECT_EQ(b.epochs, a.epochs);
  EXPECT_EQ(b.total.code_obs, a.total.code_obs);
  EXPECT_EQ(b.total.tracked_sat_epochs, a.total.tracked_sat_epochs);
  EXPECT_EQ(*b.total.cn0_median_dbhz, *a.total.cn0_median_dbhz);
  EXPECT_TRUE(b.file.empty());

  const ObservationStatistics none = observation_statistics(std::vector<ObsEpoch>{});
  EXPECT_EQ(none.epochs, 0);
  EXPECT_FALSE(none.interval_s);
  EXPECT_FALSE(none.total.code_without_phase_share);
  EXPECT_FALSE(none.total.cn0_median_dbhz);
  const auto j = nlohmann::json::parse(format_observation_statistics_json(none));
  EXPECT_TRUE(j["cn0_median_dbhz"].is_null());
  EXPECT_TRUE(j["first_epoch_gpst"].is_null());
}

TEST(ObservationStatistics, SignalStrengthUnitOtherThanDbhzGivesNoCn0) {
  std::string t = hand_file();
  const std::string from = "DBHZ" + std::string(56, ' ');
  t.replace(t.find(from), 4, "RAW ");
  const auto d = test::temp_dir("obsstats_unit");
  const ObservationStatistics s = observation_statistics(test::write_file(d / "raw.rnx", t));
  EXPECT_FALSE(s.cn0_unit_ok);
  EXPECT_EQ(s.total.cn0_obs, 0);
  EXPECT_FALSE(s.total.cn0_median_dbhz);
  EXPECT_EQ(s.total.code_obs, 8);
}

TEST(ObservationStatistics, ParseSystemLetters) {
  const auto v = parse_system_letters("gEcE");
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0], GnssSystem::GPS);
  EXPECT_EQ(v[2], GnssSystem::BeiDou);
  EXPECT_TRUE(parse_system_letters("").empty());
  try {
    parse_system_letters("GX");
    FAIL() << "no error for X";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'X'"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(is_primary_band(GnssSystem::BeiDou, '2'));
  EXPECT_FALSE(is_primary_band(GnssSystem::BeiDou, '7'));
  EXPECT_TRUE(is_primary_band(GnssSystem::IRNSS, '5'));
  EXPECT_FALSE(is_primary_band(GnssSystem::GPS, '2'));
}

// The reference figures of the UrbanNav TST rover file (u-blox F9P, Hong Kong, 657 epochs): 23.6
// satellites tracked per epoch (G 5.8, R 3.5, E 4.8, C 6.0, J 2.5), two thirds of the code without
// carrier phase, 11 % of the phase with LLI, C/N0 median 31 dB-Hz (p10 20, p90 38). They are figures of
// the primary band (L1 / E1 / B1I); over all bands the same file gives 26.4 tracked and 71 % code
// without phase.
TEST(ObservationStatistics, UrbanNavTstReferenceFigures) {
  const std::string f = std::string(GILNAV_SHARED_DATA) + "/urbannav-tst-2021-05-17/gnss/20210517.light-urban.tste.ublox.f9p.obs";
  if (!std::filesystem::exists(f)) GTEST_SKIP() << "UrbanNav TST data not found: " << f;
  auto r1 = [](double v) { return std::round(v * 10.0) / 10.0; };
  const ObservationStatistics s = observation_statistics(f);
  EXPECT_EQ(s.epochs, 657);
  EXPECT_DOUBLE_EQ(*s.interval_s, 1.0);
  EXPECT_DOUBLE_EQ(s.span_s, 786.0);
  EXPECT_EQ(s.missing_epochs, 787 - 657);
  EXPECT_DOUBLE_EQ(r1(s.total.sats_tracked_mean), 23.6);
  EXPECT_DOUBLE_EQ(r1(s.system(GnssSystem::GPS).sats_tracked_mean), 5.8);
  EXPECT_DOUBLE_EQ(r1(s.system(GnssSystem::GLONASS).sats_tracked_mean), 3.5);
  EXPECT_DOUBLE_EQ(r1(s.system(GnssSystem::Galileo).sats_tracked_mean), 4.8);
  EXPECT_DOUBLE_EQ(r1(s.system(GnssSystem::BeiDou).sats_tracked_mean), 6.0);
  EXPECT_DOUBLE_EQ(r1(s.system(GnssSystem::QZSS).sats_tracked_mean), 2.5);
  EXPECT_NEAR(*s.total.code_without_phase_share, 2.0 / 3.0, 0.005);
  EXPECT_DOUBLE_EQ(std::round(100.0 * *s.total.phase_lli_share), 11.0);
  EXPECT_DOUBLE_EQ(std::round(*s.total.cn0_median_dbhz), 31.0);
  EXPECT_DOUBLE_EQ(std::round(*s.total.cn0_p10_dbhz), 20.0);
  EXPECT_DOUBLE_EQ(std::round(*s.total.cn0_p90_dbhz), 38.0);

  // G+E+C, what the simulator is compared with.
  ObsStatsOptions gec;
  gec.systems = parse_system_letters("GEC");
  const ObservationStatistics g = observation_statistics(f, gec);
  EXPECT_EQ(g.epochs, 657);
  EXPECT_DOUBLE_EQ(r1(g.total.sats_tracked_mean), 16.5);
  EXPECT_NEAR(*g.total.code_without_phase_share, 0.627, 0.0005);
  EXPECT_NEAR(*g.total.phase_lli_share, 0.105, 0.0005);
  EXPECT_DOUBLE_EQ(std::round(*g.total.cn0_median_dbhz), 31.0);
  EXPECT_DOUBLE_EQ(std::round(*g.total.cn0_p10_dbhz), 20.0);
  EXPECT_DOUBLE_EQ(std::round(*g.total.cn0_p90_dbhz), 38.0);
  EXPECT_DOUBLE_EQ(r1(g.total.sats_dual_freq_code_mean), 10.6);

  ObsStatsOptions all;
  all.bands = ObsStatsBands::All;
  const ObservationStatistics a = observation_statistics(f, all);
  EXPECT_DOUBLE_EQ(r1(a.total.sats_tracked_mean), 26.4);
  EXPECT_NEAR(*a.total.code_without_phase_share, 0.713, 0.0005);
}

const std::string kCli = GILNAV_CLI;

TEST(ObsStatsCli, JsonHasTheDocumentedKeys) {
  const std::string f = write_hand_file("obsstats_cli");
  const test::RunResult r = test::run(kCli + " obsstats --obs " + f + " --systems GEC --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"file", "systems", "bands", "epochs", "first_epoch_gpst", "last_epoch_gpst", "span_s", "interval_s",
                        "epoch_gaps", "missing_epochs", "satellites", "sats_tracked_mean", "sats_tracked_mean_by_system",
                        "sats_dual_freq_code_mean", "code_obs", "code_without_phase", "code_without_phase_share", "phase_obs",
                        "phase_lli", "phase_lli_share", "cn0_obs", "cn0_median_dbhz", "cn0_p10_dbhz", "cn0_p90_dbhz",
                        "cn0_unit_ok", "signal_strength_unit", "warnings", "by_system"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["epochs"], 4);
  EXPECT_EQ(j["systems"], "GEC");
  EXPECT_EQ(j["bands"], "primary");
  EXPECT_DOUBLE_EQ(j["sats_tracked_mean"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["sats_tracked_mean_by_system"]["E"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j["code_without_phase_share"].get<double>(), 0.375);
  EXPECT_DOUBLE_EQ(j["phase_lli_share"].get<double>(), 0.4);
  EXPECT_NEAR(j["cn0_median_dbhz"].get<double>(), 37.5, 1e-9);
  EXPECT_EQ(j["by_system"]["G"]["code_obs"], 4);
  EXPECT_EQ(j["first_epoch_gpst"], "2021-05-17 00:00:00.000");

  const test::RunResult w = test::run(kCli + " obsstats --obs " + f + " --from 2158:86401 --to 86402 --all-bands --json");
  ASSERT_EQ(w.status, 0) << w.out;
  EXPECT_EQ(nlohmann::json::parse(w.out)["epochs"], 2);

  const test::RunResult t = test::run(kCli + " obsstats --obs " + f);
  ASSERT_EQ(t.status, 0) << t.out;
  EXPECT_NE(t.out.find("all"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("2.00"), std::string::npos) << t.out;
}

TEST(ObsStatsCli, BadInputFailsNamingTheFile) {
  const auto d = test::temp_dir("obsstats_bad");
  const std::string missing = (d / "no_such_file.obs").string();
  const test::RunResult r = test::run(kCli + " obsstats --obs " + missing);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find(missing), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("error"), std::string::npos) << r.out;

  const std::string junk = test::write_file(d / "junk.obs", "this is not RINEX\n");
  const test::RunResult j = test::run(kCli + " obsstats --obs " + junk);
  EXPECT_EQ(j.status, 1) << j.out;
  EXPECT_NE(j.out.find("junk.obs"), std::string::npos) << j.out;

  const test::RunResult s = test::run(kCli + " obsstats --obs " + write_hand_file("obsstats_bad_sys") + " --systems GQ");
  EXPECT_EQ(s.status, 1) << s.out;
  EXPECT_NE(s.out.find("'Q'"), std::string::npos) << s.out;
  const test::RunResult none = test::run(kCli + " obsstats");  // --obs required (CLI11's own exit status)
  EXPECT_NE(none.status, 0) << none.out;
  EXPECT_NE(none.out.find("--obs is required"), std::string::npos) << none.out;
}

}  // namespace
}  // namespace gilnav
