// Damaged and hostile input (issue 8), each case with its minimised offending input derived from the
// hand-made fixtures: over-long lines (plain and gzip) are cut and reported, parsed times out of range
// are warnings or errors naming file:line, non-UTF-8 bytes reach JSON as U+FFFD instead of throwing,
// an internal failure of a replay still writes summary.json, and a full disk (/dev/full) is an error.
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/eval/observation_statistics.hpp"
#include "gilnav/io/antex.hpp"
#include "gilnav/io/code_bias.hpp"
#include "gilnav/io/rinex_clock.hpp"
#include "gilnav/io/rinex_obs.hpp"
#include "gilnav/io/sp3.hpp"
#include "gilnav/io/text_file.hpp"
#include "gilnav/pipeline/replay.hpp"
#include "gilnav/pipeline/run_config.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

using test::any_contains;
using test::read_file;
using test::temp_dir;
using test::write_file;

const std::string kCli = GILNAV_CLI;
const std::string kReplacement = "\xEF\xBF\xBD";  // U+FFFD in UTF-8

std::string source(const std::string& rel) { return std::string(GILNAV_SOURCE_DIR) + "/" + rel; }

// The fixture's text with its 1-based line `n` replaced by `text` (the line terminator kept).
std::string with_line(const std::string& fixture, int n, const std::string& text) {
  const std::string all = read_file(source(fixture));
  size_t b = 0;
  for (int i = 1; i < n; ++i) b = all.find('\n', b) + 1;
  const size_t e = all.find('\n', b);
  return all.substr(0, b) + text + all.substr(e);
}

void write_gzip(const std::string& path, const std::string& text) {
  gzFile gz = gzopen(path.c_str(), "wb9");
  ASSERT_NE(gz, nullptr);
  for (size_t off = 0; off < text.size(); off += 1 << 20) {
    const size_t n = std::min<size_t>(1 << 20, text.size() - off);
    ASSERT_EQ(gzwrite(gz, text.data() + off, static_cast<unsigned>(n)), static_cast<int>(n));
  }
  ASSERT_EQ(gzclose(gz), Z_OK);
}

// ---- over-long lines ----

TEST(InputRobustness, OverlongLineIsCutAndReportedWithFileAndLine) {
  const auto d = temp_dir("long_line");
  const size_t kMax = TextFile::kMaxLineLength;
  const std::string p = write_file(d / "long.txt", "first\n" + std::string(100000, 'x') + "\r\n" +
                                                      std::string(kMax, 'y') + "\r\nlast");
  std::vector<std::string> warnings;
  TextFile f(p, &warnings);
  std::string line;
  ASSERT_TRUE(f.getline(line));
  EXPECT_EQ(line, "first");
  ASSERT_TRUE(f.getline(line));
  EXPECT_EQ(line, std::string(kMax, 'x'));
  EXPECT_EQ(f.last_line_length(), 100000u);
  EXPECT_TRUE(f.last_line_cut());
  ASSERT_TRUE(f.getline(line));  // exactly at the bound, CRLF: kept whole
  EXPECT_EQ(line, std::string(kMax, 'y'));
  EXPECT_FALSE(f.last_line_cut());
  ASSERT_TRUE(f.getline(line));
  EXPECT_EQ(line, "last");
  EXPECT_EQ(f.line_number(), 4);
  EXPECT_FALSE(f.getline(line));
  EXPECT_EQ(f.lines_cut(), 1);
  ASSERT_EQ(warnings.size(), 1u) << test::join_lines(warnings);
  EXPECT_NE(warnings[0].find("long.txt:2: line of 100000 bytes cut"), std::string::npos) << warnings[0];
}

// The input: a small gzip file that inflates to one huge line. The reader keeps one bounded
// buffer (asserted on the string's capacity, not on resident memory) and reports the line's true length.
TEST(InputRobustness, GzipOfOneHugeLineKeepsTheBufferBounded) {
  const auto d = temp_dir("gz_line");
  const std::string p = (d / "huge.txt.gz").string();
  const size_t kLong = 50u << 20;  // 50 MiB of 'A' (about 50 kB compressed)
  write_gzip(p, std::string(kLong, 'A') + "\nnext\n");
  EXPECT_LT(std::filesystem::file_size(p), 200000u);
  TextFile f(p);
  std::string line;
  ASSERT_TRUE(f.getline(line));
  EXPECT_EQ(line.size(), TextFile::kMaxLineLength);
  EXPECT_LE(line.capacity(), 2 * TextFile::kMaxLineLength + 64);
  EXPECT_EQ(f.last_line_length(), kLong);
  ASSERT_TRUE(f.getline(line));
  EXPECT_EQ(line, "next");
  ASSERT_EQ(f.cut_notes().size(), 1u);
  EXPECT_NE(f.cut_notes()[0].find("huge.txt.gz:1: line of 52428800 bytes cut"), std::string::npos) << f.cut_notes()[0];
}

TEST(InputRobustness, ObsReaderReportsAnOverlongLineAndKeepsTheEpochs) {
  const auto d = temp_dir("obs_long");
  // Line 22 of small_304.rnx (the G13 record of the first epoch) replaced by 5 MB of digits, gzip'd.
  const std::string p = (d / "long.rnx.gz").string();
  write_gzip(p, with_line("test/data/rinex/small_304.rnx", 22, "G13" + std::string(5000000, '7')));
  const RinexObsData data = read_rinex_obs(p);
  const RinexObsData clean = read_rinex_obs(source("test/data/rinex/small_304.rnx"));
  EXPECT_EQ(data.epochs.size(), clean.epochs.size());
  EXPECT_TRUE(any_contains(data.warnings, "long.rnx.gz:22: line of 5000003 bytes cut")) << test::join_lines(data.warnings);
  ASSERT_FALSE(data.epochs.empty());
  EXPECT_FALSE(data.epochs[0].value(test::sat("G13"), "C1C").has_value());  // its fields are damaged
  EXPECT_TRUE(any_contains(data.warnings, "long.rnx.gz:22:", "malformed observation field")) << test::join_lines(data.warnings);
  EXPECT_EQ(data.epochs[1].value(test::sat("G13"), "C1C"), clean.epochs[1].value(test::sat("G13"), "C1C"));
}

TEST(InputRobustness, ClockReaderReportsACutLine) {
  const auto d = temp_dir("clk_long");
  const std::string p = write_file(d / "long.clk", with_line("test/data/products/mini.clk", 13, std::string(70000, ' ') + "1"));
  const RinexClockData c = read_rinex_clock(p);
  EXPECT_TRUE(any_contains(c.warnings, "long.clk:13: line of 70001 bytes cut")) << test::join_lines(c.warnings);
}

// ---- parsed times out of range ----

TEST(InputRobustness, ClockRecordWithAHugeYearIsAWarning) {
  const auto d = temp_dir("clk_year");
  const std::string p = write_file(d / "year.clk", with_line("test/data/products/mini.clk", 11,
                                                             "AS G01  999999999  6 25  0  0  0.000000  2    "
                                                             "1.000000000000E-04  2.000000000000E-11"));
  const RinexClockData c = read_rinex_clock(p);
  EXPECT_TRUE(any_contains(c.warnings, "year.clk:11:", "year 999999999 out of range")) << test::join_lines(c.warnings);
  const RinexClockData clean = read_rinex_clock(source("test/data/products/mini.clk"));
  EXPECT_EQ(c.satellites.at(test::sat("G01")).size() + 1, clean.satellites.at(test::sat("G01")).size());
}

TEST(InputRobustness, Sp3EpochYearOutOfRange) {
  const auto d = temp_dir("sp3_year");
  // Line 21: the 00:15 epoch line; a 4-digit year 9999 is beyond the time range of GpsTime's checks.
  const std::string p = write_file(d / "year.sp3", with_line("test/data/products/mini.sp3", 21, "*  9999  6 25  0 15  0.00000000"));
  const Sp3Data s = read_sp3(p);
  EXPECT_TRUE(any_contains(s.warnings, "year.sp3:21:", "year 9999 out of range")) << test::join_lines(s.warnings);
  EXPECT_EQ(s.samples.at(test::sat("G01")).size(), 2u);  // 00:00 and 00:30 kept
  const std::string h = write_file(d / "start.sp3", with_line("test/data/products/mini.sp3", 1,
                                                              "#cV9999  6 25  0  0  0.00000000       3 ORBIT IGb14 FIT TEST"));
  try {
    read_sp3(h);
    FAIL() << "no exception";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_NE(std::string(e.what()).find("year 9999"), std::string::npos) << e.what();
  }
}

TEST(InputRobustness, AntexValidityOutOfRangeSkipsTheAntenna) {
  const auto d = temp_dir("atx_year");
  // Year and hour of 999999 (6-digit fields): the hour alone overflowed int in the seconds-of-day sum.
  const std::string p = write_file(d / "year.atx", with_line("test/data/products/mini.atx", 11,
                                                             "999999     7    16999999     0    0.0000000                 VALID FROM"));
  const AntennaSet a = read_antex(p);
  const AntennaSet clean = read_antex(source("test/data/products/mini.atx"));
  EXPECT_EQ(a.antennas.size() + 1, clean.antennas.size());
  EXPECT_TRUE(any_contains(a.warnings, "year.atx:11:", "out of range")) << test::join_lines(a.warnings);
}

TEST(InputRobustness, BiasSinexEpochYearOutOfRange) {
  const auto d = temp_dir("bsx_year");
  const std::string p = write_file(d / "year.bsx", with_line("test/data/products/mini.bsx", 8,
                                                             " OSB  G063 G01           C1C       99999:177:0000 2020:178:00000 ns"
                                                             "                 10.2472      0.0043"));
  const BiasSet b = read_bias_sinex(p);
  EXPECT_TRUE(any_contains(b.warnings, "year.bsx:8:", "year 99999 out of range")) << test::join_lines(b.warnings);
  EXPECT_FALSE(b.satellite_osb_s(test::sat("G01"), "C1C").has_value());
  EXPECT_TRUE(b.satellite_osb_s(test::sat("G01"), "C1W").has_value());
}

TEST(InputRobustness, DcbTitleYearOutOfRange) {
  const auto d = temp_dir("dcb_year");
  const std::string p = write_file(d / "year.dcb", with_line("test/data/products/mini.dcb", 1,
                                                             "CODE'S MONTHLY GPS P1-P2 DCB SOLUTION, YEAR 9999, MONTH 06       04-JUL-20 06:46"));
  const BiasSet b = read_code_dcb(p);
  EXPECT_TRUE(any_contains(b.warnings, "year.dcb:1:", "year 9999 out of range")) << test::join_lines(b.warnings);
  ASSERT_TRUE(b.satellite_dsb_s(test::sat("G01"), "C1W", "C2W").has_value());  // used, without validity period
  EXPECT_NEAR(*b.satellite_dsb_s(test::sat("G01"), "C1W", "C2W"), 10.496e-9, 1e-15);
}

TEST(InputRobustness, ObsEpochYearOutOfRange) {
  const auto d = temp_dir("obs_year");
  const std::string p = write_file(d / "year.rnx", with_line("test/data/rinex/small_304.rnx", 23,
                                                             "> 9999 06 25 00 00 01.5000000  0  3       0.000123458290"));
  const RinexObsData o = read_rinex_obs(p);
  EXPECT_EQ(o.epochs.size() + 1, read_rinex_obs(source("test/data/rinex/small_304.rnx")).epochs.size());
  EXPECT_TRUE(any_contains(o.warnings, "year.rnx:23:", "invalid date")) << test::join_lines(o.warnings);
}

// CRINEX differences whose sums leave int64 (the third difference of 1e18 for five epochs): the field
// is undecodable with a warning, instead of signed overflow.
TEST(InputRobustness, CrinexDifferenceOverflowIsAnUndecodableField) {
  const auto d = temp_dir("crx_overflow");
  const std::string all = read_file(source("test/data/rinex/small_304.crx"));
  std::string text = all.substr(0, all.find("END OF HEADER") + std::string("END OF HEADER").size() + 1);
  const std::string big = "999999999999999999";
  for (int k = 0; k < 5; ++k) {
    text += "> 2020 06 25 00 00 0" + std::to_string(k) + ".0000000  0  1      G05\n\n";
    text += k == 0 ? "3&" + big + " 3&1 3&2 3&3\n" : big + " 0 0 0\n";
  }
  const std::string p = write_file(d / "overflow.crx", text);
  const RinexObsData o = read_rinex_obs(p);
  ASSERT_EQ(o.epochs.size(), 5u) << test::join_lines(o.warnings);
  EXPECT_TRUE(o.epochs[3].value(test::sat("G05"), "C1C").has_value());   // 8e18 still fits
  EXPECT_FALSE(o.epochs[4].value(test::sat("G05"), "C1C").has_value());  // 15e18 does not
  EXPECT_DOUBLE_EQ(*o.epochs[4].value(test::sat("G05"), "L1C"), 0.001);
  const int last_line = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  EXPECT_TRUE(any_contains(o.warnings, "overflow.crx:" + std::to_string(last_line) + ":", "undecodable")) << test::join_lines(o.warnings);
}

// ---- non-UTF-8 bytes into JSON ----

// small_304.rnx with a 0xFF byte in SIGNAL STRENGTH UNIT and in a satellite field that a warning quotes.
std::string non_utf8_obs(const std::filesystem::path& dir, const std::string& name) {
  std::string unit = "DB\xffHZ";
  unit.resize(60, ' ');
  std::string text = with_line("test/data/rinex/small_304.rnx", 14, unit + "SIGNAL STRENGTH UNIT");
  const size_t g13 = text.find("\nG13 ");
  text[g13 + 1] = '\xff';
  return write_file(dir / name, text);
}

TEST(InputRobustness, ObsStatsJsonWithNonUtf8BytesIsValidJson) {
  const auto d = temp_dir("utf8_stats");
  const std::string p = non_utf8_obs(d, "bad\xfe.rnx");  // the path itself is not UTF-8 either
  const ObservationStatistics s = observation_statistics(p, ObsStatsOptions{});
  ASSERT_TRUE(any_contains(s.warnings, "invalid satellite '\xff" "13'")) << test::join_lines(s.warnings);
  const std::string text = format_observation_statistics_json(s);
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(text));
  EXPECT_EQ(j["signal_strength_unit"], "DB" + kReplacement + "HZ");
  EXPECT_NE(j["file"].get<std::string>().find("bad" + kReplacement + ".rnx"), std::string::npos);
  EXPECT_EQ(j["epochs"], read_rinex_obs(source("test/data/rinex/small_304.rnx")).epochs.size());
}

TEST(InputRobustness, RunSummaryWithNonUtf8WarningIsValidJson) {
  const auto d = temp_dir("utf8_summary");
  RunSummary s;
  s.mode = "spp";
  s.warnings = {"obs.rnx:23: invalid satellite '\xff" "13'; record skipped"};
  s.error = "bad \xc3 byte";
  write_run_summary((d / "summary.json").string(), s);
  const auto j = nlohmann::json::parse(read_file(d / "summary.json"));
  EXPECT_EQ(j["warnings"][0], "obs.rnx:23: invalid satellite '" + kReplacement + "13'; record skipped");
  EXPECT_EQ(j["error"], "bad " + kReplacement + " byte");
}

TEST(InputRobustness, CliObsStatsAndReplayWithNonUtf8Input) {
  const auto d = temp_dir("utf8_cli");
  const std::string obs = non_utf8_obs(d, "obs.rnx");
  const test::RunResult st = test::run(kCli + " obsstats --json --obs " + obs + " 2>/dev/null");
  ASSERT_EQ(st.status, 0) << st.out;
  EXPECT_EQ(nlohmann::json::parse(st.out)["signal_strength_unit"], "DB" + kReplacement + "HZ");
  // Replay (SPP with a nav file that has no ephemeris for these satellites: no solution, status 1, not 3).
  const std::string out = (d / "out").string();
  const test::RunResult r = test::run(kCli + " replay --set input.obs=" + obs + " --set input.nav=[" +
                                      source("test/data/nav/rinex3_mixed.rnx") + "] --mode spp --out " + out +
                                      " --config " + source("config/default.yaml"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_EQ(r.out.find("internal error"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(read_file(out + "/summary.json"));
  EXPECT_TRUE(j["error"].is_null());
  bool quoted = false;
  for (const auto& w : j["warnings"]) quoted = quoted || w.get<std::string>().find("'" + kReplacement + "13'") != std::string::npos;
  EXPECT_TRUE(quoted) << j.dump(2);
}

// ---- failures keep the summary ----

RunConfig small_spp_config() {
  Config cfg;
  cfg.set_override("input.obs=" + source("test/data/rinex/small_304.rnx"));
  cfg.set_override("input.nav=[" + source("test/data/nav/rinex3_mixed.rnx") + "]");
  cfg.set_override("run.mode=spp");
  return RunConfig::load(cfg);
}

TEST(InputRobustness, ReplayFailureStillWritesTheSummary) {
  const auto d = temp_dir("replay_fail");
  const std::filesystem::path out = d / "out";
  std::filesystem::create_directories(out / "trajectory.csv");  // a folder: the trajectory cannot be written
  write_file(out / "summary.json", "{\"stale\": true}\n");
  EXPECT_THROW(run_replay(small_spp_config(), "run:\n  mode: spp\n", out.string()), Error);
  const auto j = nlohmann::json::parse(read_file(out / "summary.json"));
  EXPECT_FALSE(j.contains("stale"));
  ASSERT_TRUE(j["error"].is_string()) << j.dump(2);
  EXPECT_NE(j["error"].get<std::string>().find("trajectory.csv"), std::string::npos) << j.dump(2);
  // The trajectory is written as it is made, so its file is opened before the first epoch: the run
  // stops there, and the summary says so (with nothing read yet).
  EXPECT_EQ(j["epochs"], 0);
  EXPECT_EQ(j["solutions"], 0);
  EXPECT_TRUE(std::filesystem::exists(out / "config_used.yaml"));
}

TEST(InputRobustness, TrajectoryOnAFullDiskMidRunKeepsTheSummary) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "/dev/full absent";
  const auto d = temp_dir("replay_full");
  const std::filesystem::path out = d / "out";
  std::filesystem::create_directories(out);
  std::filesystem::create_symlink("/dev/full", out / "trajectory.csv");  // opens fine, every write fails
  EXPECT_THROW(run_replay(small_spp_config(), "run:\n  mode: spp\n", out.string()), Error);
  const auto j = nlohmann::json::parse(read_file(out / "summary.json"));
  ASSERT_TRUE(j["error"].is_string()) << j.dump(2);
  EXPECT_NE(j["error"].get<std::string>().find("No space left on device"), std::string::npos) << j.dump(2);
  // The epochs read before the failure are in the summary.
  EXPECT_GT(j["epochs"].get<int>(), 0) << j.dump(2);
}

// ---- full disk ----

TEST(InputRobustness, WritesToAFullDiskAreErrors) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "/dev/full absent";
  try {
    write_text_file("/dev/full", "some text\n");
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
  RunSummary s;
  EXPECT_THROW(write_run_summary("/dev/full", s), Error);
  const std::string obs = source("test/data/rinex/small_304.rnx");
  for (const std::string flags : {"", " --json"}) {
    // run() sends stderr to stdout after the command: the braces keep stderr off /dev/full.
    const test::RunResult r = test::run("{ " + kCli + " obsstats --obs " + obs + flags + " > /dev/full; }");
    EXPECT_EQ(r.status, 1) << flags << ": " << r.out;
    EXPECT_NE(r.out.find("standard output (No space left on device)"), std::string::npos) << r.out;
  }
  const test::RunResult c = test::run("{ " + kCli + " config > /dev/full; }");
  EXPECT_EQ(c.status, 1) << c.out;
  EXPECT_NE(c.out.find("No space left on device"), std::string::npos) << c.out;
}

}  // namespace
}  // namespace gilnav
