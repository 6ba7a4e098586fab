// Speed of the core conversions and of the evaluation path (read a trajectory, score it).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/eval/evaluation.hpp"
#include "gilnav/io/trajectory.hpp"

using namespace gilnav;

static void BM_GeodeticFromEcef(benchmark::State& state) {
  Eigen::Vector3d p(3582104.7655, 532590.1789, 5232755.1393);
  for (auto _ : state) {
    p.x() += 1e-3;
    benchmark::DoNotOptimize(geodetic_from_ecef(p));
  }
}
BENCHMARK(BM_GeodeticFromEcef);

static void BM_So3ExpLog(benchmark::State& state) {
  Eigen::Vector3d phi(0.1, -0.2, 0.3);
  for (auto _ : state) {
    phi.x() += 1e-9;
    benchmark::DoNotOptimize(so3_log(so3_exp(phi)));
  }
}
BENCHMARK(BM_So3ExpLog);

// A day at 1 Hz (86400 epochs): CSV write + read + evaluation against itself shifted.
static void BM_EvalDayAt1Hz(benchmark::State& state) {
  Trajectory truth;
  const Eigen::Vector3d o(3582104.7655, 532590.1789, 5232755.1393);
  for (int i = 0; i < 86400; ++i) {
    TrajectoryEpoch e;
    e.t = GpsTime::from_week_tow(2111, 345600.0 + i);
    e.p_ecef = o + Eigen::Vector3d(0.01 * i, 0.0, 0.0);
    e.status = SolutionStatus::Fix;
    truth.epochs.push_back(e);
  }
  const std::string path = (std::filesystem::temp_directory_path() / "gilnav_bench_traj.csv").string();
  write_trajectory_csv(path, truth);
  Truth t;
  t.trajectory = truth;
  for (auto _ : state) {
    const Trajectory est = read_trajectory(path);
    benchmark::DoNotOptimize(evaluate(t, est, EvalOptions{}).rmse_enu);
  }
  state.SetItemsProcessed(state.iterations() * 86400);
  std::filesystem::remove(path);
}
BENCHMARK(BM_EvalDayAt1Hz)->Unit(benchmark::kMillisecond);
