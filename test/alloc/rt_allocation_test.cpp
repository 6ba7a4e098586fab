// The real-time loop's estimator thread allocates nothing per measurement once warmed up: every heap
// allocation of this test binary is counted per thread (malloc and its family are interposed here, which
// is why this test is its own executable), and the loop's hook reads the estimator thread's counter.
#include <gtest/gtest.h>

#include <execinfo.h>

#include <atomic>
#include <cerrno>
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

// Every heap allocation goes through malloc and its family, which this executable interposes (glibc's
// own entry points stay reachable as __libc_*): operator new and Eigen's aligned_malloc are counted alike.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  note_allocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note_allocation();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note_allocation();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t a, std::size_t n) {
  note_allocation();
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  note_allocation();
  return __libc_memalign(a, n);
}
int posix_memalign(void** p, std::size_t a, std::size_t n) {
  note_allocation();
  *p = __libc_memalign(a, n);
  return *p ? 0 : ENOMEM;
}
}  // extern "C"

namespace gilnav {
namespace {

namespace fs = std::filesystem;

// 40 s of partly_blocked with a VLP-16 (seed 23).
const fs::path& drive_dir() {
  static const fs::path dir = test::simulated_dataset("rt_alloc_drive", "partly_blocked", 23, 40);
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
