#include "gilnav/pipeline/replay.hpp"

#include "gilnav/pipeline/run_config.hpp"
#include "run_session.hpp"

namespace gilnav {

RunSummary run_replay(const RunConfig& cfg, const std::string& config_yaml, const std::string& out_dir) {
  return run_session(cfg, config_yaml, out_dir, [](RunSession& r) {
    // Merge the streams by time (ties: IMU, fixes, GNSS, LiDAR).
    for (;;) {
      MeasurementSource* next = nullptr;
      GpsTime t_next;
      for (auto& s : r.sources) {
        const auto t = s->peek();
        if (!t) continue;
        if (!next || *t < t_next || (*t == t_next && s->priority() < next->priority())) {
          next = s.get();
          t_next = *t;
        }
      }
      if (!next) break;
      if (next->priority() == 0) ++r.sum.imu_records;
      next->feed_next(*r.est);
    }
    r.est->finish();
  });
}

}  // namespace gilnav
