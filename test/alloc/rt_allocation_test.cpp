// The real-time loop's estimator thread allocates nothing per measurement once warmed up: every heap
// allocation of this test binary is counted per thread (the global operator new is replaced here, which
// is why this test is its own executable), and the loop's hook reads the estimator thread's counter.
#include <gtest/gtest.h>

#include <execinfo.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <optional>

#include "gilnav/core/config.hpp"
#include "gilnav/pipeline/dataset_input.hpp"
#include "gilnav/pipeline/realtime.hpp"
#include "gilnav/pipeline/run_config.hpp"
#include "../test_util.hpp"

namespace {
thread_local long t_allocations = 0;
// GILNAV_ALLOC_TRAP=N: print the call stack of the first N counted allocations after the warm-up
// (finding the one that crept in).
thread_local bool t_trap = false;
int g_trap_left = 0;
void note_allocation() {
  ++t_allocations;
  if (t_trap && g_trap_left > 0) {
    --g_trap_left;
    t_trap = false;
    void* frames[32];
    const int n = backtrace(frames, 32);
    std::fprintf(stderr, "---- allocation after warm-up:\n");
    backtrace_symbols_fd(frames, n, 2);
    t_trap = true;
  }
}
}  // namespace

void* operator new(std::size_t n) {
  note_allocation();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  note_allocation();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++t_allocations;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  ++t_allocations;
  return std::malloc(n ? n : 1);
}
void* operator new(std::size_t n, std::align_val_t a) {
  ++t_allocations;
  const std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace gilnav {
namespace {

namespace fs = std::filesystem;

// 40 s of partly_blocked with a VLP-16 (seed 23).
const fs::path& drive_dir() {
  static const fs::path dir = [] {
    const fs::path d = test::temp_dir("rt_alloc_drive");
    const auto r = test::run("'" + std::string(GILNAV_CLI) + "' sim --scenario partly_blocked --seed 23 --set scenario.duration_s=40 --out '" +
                             d.string() + "'");
    EXPECT_EQ(r.status, 0) << r.out;
    return d;
  }();
  return dir;
}

struct Counts {
  std::optional<GpsTime> t0;
  long at_warm = -1, at_end = 0, steps_after = 0, last = 0;
  long per_sensor[kRtSensors] = {0, 0, 0, 0};
  double warm_s = 20.0;
};

Counts run_counting(const std::string& mode, const std::string& speed) {
  Config cfg;
  apply_dataset(cfg, read_dataset_manifest(drive_dir().string()));
  cfg.set("run.mode", mode, "test");
  cfg.set("rt.speed", speed, "test");
  cfg.set("rt.health_log", "health.jsonl", "test");
  const RunConfig rc = RunConfig::load(cfg);
  Counts c;
  RtHooks hooks;
  hooks.after_step = [&c](const GpsTime& t, RtSensor s) {
    if (!c.t0) c.t0 = t;
    if (t - *c.t0 < c.warm_s) {
      c.last = t_allocations;
      return;
    }
    c.per_sensor[static_cast<int>(s)] += t_allocations - c.last;
    c.last = t_allocations;
    if (c.at_warm < 0) {
      c.at_warm = t_allocations;
      if (const char* e = std::getenv("GILNAV_ALLOC_TRAP")) {
        g_trap_left = std::atoi(e);
        t_trap = true;
      }
    }
    c.at_end = t_allocations;
    ++c.steps_after;
  };
  const fs::path out = test::temp_dir("rt_alloc_" + mode + "_" + speed);
  run_realtime(rc, cfg.effective_yaml(), out.string(), nullptr, &hooks);
  g_trap_left = 0;
  return c;
}

void expect_no_allocation(const std::string& mode, const std::string& speed) {
  const Counts c = run_counting(mode, speed);
  std::printf("%s speed %s: %ld measurements after %.0f s of warm-up, %ld allocations on the estimator thread\n", mode.c_str(), speed.c_str(),
              c.steps_after, c.warm_s, c.at_end - c.at_warm);
  for (int i = 0; i < kRtSensors; ++i)
    if (c.per_sensor[i]) std::printf("  %s: %ld\n", rt_sensor_name(static_cast<RtSensor>(i)), c.per_sensor[i]);
  ASSERT_GT(c.steps_after, 2000);  // 20 s of 200 Hz IMU, GNSS, LiDAR
  EXPECT_EQ(c.at_end - c.at_warm, 0);
}

TEST(RtAllocation, PppInsUnpaced) { expect_no_allocation("ppp_ins", "0"); }
TEST(RtAllocation, GilUnpaced) { expect_no_allocation("gil", "0"); }
TEST(RtAllocation, GilPaced) { expect_no_allocation("gil", "20"); }

}  // namespace
}  // namespace gilnav
