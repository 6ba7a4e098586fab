// Helpers shared by the tests: temporary folders, writing small files, running the command line.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>
#include <sys/wait.h>
#include <unistd.h>

#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"

namespace gilnav::test {

// The folders a test process made, removed when it exits (each test runs in its own process under ctest,
// and a simulated LiDAR drive is hundreds of MB: left behind, a few runs fill the disk). GILNAV_KEEP_TEMP=1
// keeps them for a look.
struct TempDirs {
  std::vector<std::filesystem::path> dirs;
  ~TempDirs() {
    if (std::getenv("GILNAV_KEEP_TEMP")) return;
    std::error_code ec;
    for (const auto& d : dirs) std::filesystem::remove_all(d, ec);
  }
};
inline TempDirs& temp_dirs() {
  static TempDirs t;
  return t;
}

inline std::filesystem::path temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("gilnav_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  temp_dirs().dirs.push_back(d);
  return d;
}

inline std::string write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p.string();
}

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream f(p);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

struct RunResult {
  int status = -1;
  std::string out;  // stdout and stderr together
};

inline RunResult run(const std::string& cmd) {
  RunResult r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// GPST of a calendar date and time (GPST calendar), and a satellite from its RINEX name ("G05").
inline GpsTime gpst(int y, int mo, int d, int h, int mi, double s) {
  return gpst_from_calendar(CalendarTime{y, mo, d, h, mi, s});
}
inline SatId sat(const char* s) { return *SatId::parse(s); }

// True when some warning contains a (and b, when given); all warnings one per line, for messages.
inline bool any_contains(const std::vector<std::string>& w, const std::string& a, const std::string& b = "") {
  for (const auto& s : w)
    if (s.find(a) != std::string::npos && (b.empty() || s.find(b) != std::string::npos)) return true;
  return false;
}
inline std::string join_lines(const std::vector<std::string>& w) {
  std::string s;
  for (const auto& x : w) s += x + "\n";
  return s;
}

inline std::string shared_data(const std::string& rel) { return std::string(GILNAV_SHARED_DATA) + "/" + rel; }

// True when GILNAV_TEST_QUICK is set to anything but "" or "0" (scripts/sanitize.sh sets it): the few long
// simulator tests then run a smaller variant (shorter simulated span) with bounds measured for that variant.
inline bool quick() {
  const char* q = std::getenv("GILNAV_TEST_QUICK");
  return q && *q && std::string(q) != "0";
}

#ifdef GILNAV_CLI
// A simulated dataset (`gilnav sim --scenario S --seed N --set scenario.duration_s=D [sets]`) written
// into a temporary folder named for the test; a failing simulator is a test failure with its output.
inline std::filesystem::path simulated_dataset(const std::string& name, const std::string& scenario, int seed, int duration_s,
                                               const std::string& sets = "") {
  const std::filesystem::path d = temp_dir(name);
  const RunResult r = run("'" + std::string(GILNAV_CLI) + "' sim --scenario " + scenario + " --seed " + std::to_string(seed) +
                          " --set scenario.duration_s=" + std::to_string(duration_s) + " " + sets + " --out '" + d.string() + "'");
  EXPECT_EQ(r.status, 0) << r.out;
  return d;
}
#endif

}  // namespace gilnav::test
