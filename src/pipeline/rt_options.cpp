#include "gilnav/pipeline/rt_options.hpp"

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"

namespace gilnav {

const char* rt_sensor_name(RtSensor s) {
  switch (s) {
    case RtSensor::Imu: return "imu";
    case RtSensor::Fix: return "fix";
    case RtSensor::Gnss: return "gnss";
    case RtSensor::Lidar: return "lidar";
  }
  return "?";
}

void RtOptions::load(Config& cfg) {
  cfg.get("rt.speed", speed, 0.0, 1.0e6);
  for (int i = 0; i < kRtSensors; ++i) {
    const std::string n = rt_sensor_name(static_cast<RtSensor>(i));
    cfg.get("rt.buffer." + n, sensor[i].buffer, 1, 1000000);
    cfg.get("rt.deadline_ms." + n, sensor[i].deadline_ms, 0.0);
    cfg.get("rt.delay_s." + n, sensor[i].delay_s, 0.0, 3600.0);
  }
  cfg.get("rt.reorder_window_s", reorder_window_s, 0.0, 60.0);
  cfg.get_positive("rt.silent_after_s", silent_after_s);
  cfg.get_positive("rt.gap_report_s", gap_report_s);
  cfg.get("rt.health_log", health_log);
  cfg.get_positive("rt.health_period_s", health_period_s);
  cfg.get("rt.estimator_nice", estimator_nice, 0, 19);
  const std::vector<std::string> sensors{"", "imu", "fix", "gnss", "lidar"};
  cfg.get("rt.faults.stop_sensor", faults.stop_sensor, sensors);
  cfg.get("rt.faults.stop_after_s", faults.stop_after_s, 0.0);
  cfg.get("rt.faults.late_sensor", faults.late_sensor, sensors);
  cfg.get("rt.faults.late_from_s", faults.late_from_s, 0.0);
  cfg.get("rt.faults.late_to_s", faults.late_to_s, 0.0);
  cfg.get("rt.faults.late_delay_s", faults.late_delay_s, 0.0, 3600.0);
  cfg.get("rt.faults.jump_sensor", faults.jump_sensor, sensors);
  cfg.get("rt.faults.jump_at_s", faults.jump_at_s, 0.0);
  cfg.get("rt.faults.jump_s", faults.jump_s, -3600.0, 3600.0);
  if (faults.late_to_s < faults.late_from_s)
    throw ConfigError(cfg.origin(), "rt.faults.late_to_s", "ends before rt.faults.late_from_s");
}

}  // namespace gilnav
