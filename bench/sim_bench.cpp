// Speed of the simulator parts (issue 4): one LiDAR sweep ray cast in the shipped partly_blocked city
// (bare, and with its street life; an HDL-32E sweep in hk_canyon's street life),
// one second of GNSS observations (rover, scene visibility), one second of IMU samples. The whole
// 5-minute partly_blocked dataset is timed by `gilnav sim` itself (its "time:" line).
#include <benchmark/benchmark.h>

#include "gilnav/core/config.hpp"
#include "gilnav/sim/dataset.hpp"
#include "gilnav/sim/gnss_visibility.hpp"
#include "gilnav/sim/lidar_sim.hpp"
#include "gilnav/sim/scenario.hpp"

using namespace gilnav;

namespace {

struct World {
  Scenario sc;
  TrajectoryGenerator traj;
  Scene scene;
  explicit World(Scenario s)
      : sc(std::move(s)), traj(sc.trajectory), scene(generate_scene(sc.trajectory.waypoints_en_m, sc.scene)) {}
};

const World& world() {
  static const World w([] {
    Config cfg = Config::from_file(std::string(GILNAV_SOURCE_DIR) + "/config/scenarios/partly_blocked.yaml");
    cfg.set("scenario.duration_s", "300", "bench");
    return Scenario::load(cfg);
  }());
  return w;
}

}  // namespace

static void BM_LidarSweepVlp16PartlyBlocked(benchmark::State& state) {
  const World& w = world();
  const LidarSimulator sim(w.scene, w.traj, w.sc.lidar);
  int k = 0;
  size_t points = 0;
  for (auto _ : state) {
    const LidarScan s = sim.scan(100 + (k++ % 1000));
    points += s.points.size();
    benchmark::DoNotOptimize(s.points.data());
  }
  state.counters["points_per_sweep"] = static_cast<double>(points) / static_cast<double>(k);
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(k) * sim.columns() * 16.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LidarSweepVlp16PartlyBlocked)->Unit(benchmark::kMillisecond);

// The same city with its street life (issue 10: frontage, parked and moving vehicles, pedestrians,
// furniture), as `gilnav sim` casts it; and an HDL-32E sweep in hk_canyon's dense street life.
static void lidar_sweeps(benchmark::State& state, const World& w, const Scene& seen) {
  const LidarSimulator sim(seen, w.traj, w.sc.lidar);
  int k = 0;
  size_t points = 0;
  for (auto _ : state) {
    const LidarScan s = sim.scan(100 + (k++ % 1000));
    points += s.points.size();
    benchmark::DoNotOptimize(s.points.data());
  }
  state.counters["points_per_sweep"] = static_cast<double>(points) / static_cast<double>(k);
}

static void BM_LidarSweepVlp16PartlyBlockedStreetLife(benchmark::State& state) {
  const World& w = world();
  static const Scene seen = lidar_scene(w.sc, w.traj, w.scene);
  lidar_sweeps(state, w, seen);
}
BENCHMARK(BM_LidarSweepVlp16PartlyBlockedStreetLife)->Unit(benchmark::kMillisecond);

static void BM_LidarSweepHdl32eHkCanyonStreetLife(benchmark::State& state) {
  static const World w([] {
    Config cfg = Config::from_file(std::string(GILNAV_SOURCE_DIR) + "/config/scenarios/hk_canyon.yaml");
    cfg.set("scenario.duration_s", "120", "bench");
    return Scenario::load(cfg);
  }());
  static const Scene seen = lidar_scene(w.sc, w.traj, w.scene);
  lidar_sweeps(state, w, seen);
}
BENCHMARK(BM_LidarSweepHdl32eHkCanyonStreetLife)->Unit(benchmark::kMillisecond);

static void BM_GnssRoverMinuteWithSceneVisibility(benchmark::State& state) {
  const World& w = world();
  const SimConstellation cons(w.sc.constellation);
  const SceneGnssVisibility vis(w.scene, w.traj.origin_ecef(), w.traj.R_ecef_enu0(), w.sc.visibility);
  GnssObsSimOptions o = w.sc.gnss;
  o.duration_s = 59.0;
  const GpsTime t0 = o.start;
  const TrajectoryFn antenna = [&](const GpsTime& t) { return w.traj.sample(t - t0).p_ecef; };
  for (auto _ : state) benchmark::DoNotOptimize(simulate_gnss_obs(cons, o, antenna, vis.fn()).size());
  state.counters["epochs"] = 60;
}
BENCHMARK(BM_GnssRoverMinuteWithSceneVisibility)->Unit(benchmark::kMillisecond);

static void BM_ImuMinuteAt200Hz(benchmark::State& state) {
  const World& w = world();
  for (auto _ : state) {
    ImuSynthesizer imu(w.sc.imu, 200.0);
    benchmark::DoNotOptimize(imu.generate(w.traj, 0.0, 60.0).size());
  }
}
BENCHMARK(BM_ImuMinuteAt200Hz)->Unit(benchmark::kMillisecond);
