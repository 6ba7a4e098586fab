// Options of the real-time loop (`gilnav rt`, keys rt.*): pacing, the fixed-capacity buffer of each
// sensor, the reorder window, deadlines, the health log, and faults injected for tests.
#pragma once

#include <string>

namespace gilnav {

class Config;

// The sensors of the loop, in the replay's tie order (IMU first, so that a measurement at an IMU stamp
// finds the state propagated to it).
enum class RtSensor : int { Imu = 0, Fix = 1, Gnss = 2, Lidar = 3 };
constexpr int kRtSensors = 4;
const char* rt_sensor_name(RtSensor s);  // "imu", "fix", "gnss", "lidar"

// Per sensor.
struct RtSensorOptions {
  int buffer = 0;            // ring capacity [measurements], fixed when the loop starts
  double deadline_ms = 0.0;  // arrival -> processed (solution published); beyond it: a deadline miss
  double delay_s = 0.0;      // transport delay: a measurement arrives this long after its stamp [data s]
};

// Faults injected into a paced run (tests of the loop's policies; all off by default). Times are
// data seconds after the first measurement of the run.
struct RtFaults {
  std::string stop_sensor;  // this sensor stops delivering at stop_after_s (a cable pulled)
  double stop_after_s = 0.0;
  std::string late_sensor;  // arrivals in [late_from_s, late_to_s] delayed by late_delay_s
  double late_from_s = 0.0, late_to_s = 0.0, late_delay_s = 0.0;
  std::string jump_sensor;  // stamps from jump_at_s on shifted by jump_s (a clock jump; negative: back)
  double jump_at_s = 0.0, jump_s = 0.0;
};

struct RtOptions {
  // Pacing: measurements are released at their stamp, `speed` times real time; 0 = as fast as the
  // estimator allows (every buffer waits for room instead of dropping: the run equals `replay`).
  double speed = 1.0;
  RtSensorOptions sensor[kRtSensors] = {
      {4000, 50.0, 0.0},  // imu: never dropped (the producer waits when full); waits behind a LiDAR frame and the hold
      {50, 100.0, 0.0},   // fix
      {50, 100.0, 0.0},   // gnss: kept (the producer waits when full)
      {2, 100.0, 0.0},    // lidar: oldest dropped when full
  };
  // How long [wall s] the loop holds a measurement while another sensor may still deliver an older one
  // (its next stamp unknown); one that comes later than that behind the filter time is rejected as late.
  double reorder_window_s = 0.01;
  // A sensor with no data for this long [data s] while the others go on is reported silent.
  double silent_after_s = 2.0;
  // A step in a sensor's stamps beyond this [s] (and beyond 10 of its intervals) is reported as a gap.
  double gap_report_s = 1.0;
  // Health: one JSON line per health_period_s [wall s] into DIR/<health_log> ("-": standard error, "": off).
  std::string health_log = "health.jsonl";
  double health_period_s = 1.0;
  // The estimator thread's nice value above the sensor threads' (0: the same): a sensor due while the
  // estimator computes gets the core first, as a unit's drivers preempt its navigation task.
  int estimator_nice = 5;
  RtFaults faults;

  const RtSensorOptions& of(RtSensor s) const { return sensor[static_cast<int>(s)]; }
  // Keys: rt.speed, rt.buffer.{imu,fix,gnss,lidar}, rt.deadline_ms.*, rt.delay_s.*, rt.reorder_window_s,
  // rt.silent_after_s, rt.gap_report_s, rt.health_log, rt.health_period_s, rt.estimator_nice, rt.faults.*.
  void load(Config& cfg);
};

}  // namespace gilnav
