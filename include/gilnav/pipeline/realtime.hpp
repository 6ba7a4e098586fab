// The embedded-style real-time loop (`gilnav rt`): the replay's inputs, estimator and outputs, but every
// sensor is a producer thread that releases its measurements at their stamps (rt.speed times real time)
// into a fixed-capacity buffer, and one estimator thread takes them in time order as they become due and
// publishes each solution as it is made.
//
// Policies (RtOptions): IMU samples and GNSS epochs are never dropped (their producer waits when the
// buffer is full, counted); LiDAR frames are dropped oldest first when their buffer is full; a
// measurement older than the filter time when taken is rejected as late and counted. A measurement is
// held at most rt.reorder_window_s for another sensor that may still deliver an older one (its next
// stamp is expected from its last one and 90 % of its smallest step). With rt.speed 0 nothing is paced: every
// producer waits for room and the merge uses each file's next stamp, so the run equals `replay` exactly.
// A health line per rt.health_period_s (JSON: buffer fill, received / dropped / late, latency p50 / p99 /
// max per sensor over the period, deadline misses, silent sensors, RSS). A stop request (SIGINT /
// SIGTERM in the tool) ends the loop cleanly: what was computed is written as complete files.
//
// Once running, the estimator thread allocates nothing per measurement (buffers move by swap; the latency
// statistics are fixed histograms); exceptions are caught around each feed (counted, the loop goes on).
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include "gilnav/core/time.hpp"
#include "gilnav/pipeline/rt_options.hpp"
#include "gilnav/pipeline/run_summary.hpp"

namespace gilnav {

struct RunConfig;

struct RtHooks {
  // Called on the estimator thread after each measurement it took, with its stamp and sensor (a test
  // reads a thread-local allocation counter here). Must not allocate or throw.
  std::function<void(const GpsTime&, RtSensor)> after_step;
};

// Throws Error for a run that cannot start (as run_replay); a failure later keeps what was computed.
// `stop` (optional) is polled: when it becomes true the loop ends and the outputs are completed.
RunSummary run_realtime(const RunConfig& cfg, const std::string& config_yaml, const std::string& out_dir,
                        const std::atomic<bool>* stop = nullptr, const RtHooks* hooks = nullptr);

}  // namespace gilnav
