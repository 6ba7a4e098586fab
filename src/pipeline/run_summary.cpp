#include <nlohmann/json.hpp>

#include "gilnav/io/text_file.hpp"
#include "gilnav/pipeline/run_summary.hpp"

namespace gilnav {

void write_run_summary(const std::string& path, const RunSummary& s) {
  nlohmann::json j;
  j["mode"] = s.mode;
  j["epochs"] = s.epochs_read;
  j["epochs_solved"] = s.epochs_solved;
  j["epochs_skipped"] = s.epochs_skipped;
  j["satellites_used_per_system"] = s.mean_sats_per_system;
  j["timing_ms"] = s.timing_ms;
  j["rejections"] = s.rejections;
  j["epoch_failures"] = s.epoch_failures;
  j["warnings_total"] = s.warnings_total;
  j["warnings"] = s.warnings;
  j["wall_time_s"] = s.wall_time_s;
  j["read_time_s"] = s.read_time_s;
  j["solutions"] = s.solutions;
  j["imu_records"] = s.imu_records;
  j["position_fixes"] = s.position_fixes;
  nlohmann::json up = nlohmann::json::object();
  for (const auto& kv : s.updates) {
    const UpdaterStats& u = kv.second;
    nlohmann::json o;
    o["applied"] = u.applied;
    o["rejected"] = u.rejected;
    o["nis_mean_per_dof"] = u.dof_sum > 0 ? nlohmann::json(u.nis_sum / u.dof_sum) : nlohmann::json(nullptr);
    o["nis_inside_95_share"] = u.nis_count > 0 ? nlohmann::json(static_cast<double>(u.nis_inside_95) / u.nis_count) : nlohmann::json(nullptr);
    up[kv.first] = o;
  }
  j["updates"] = up;
  j["input_rejections"] = s.input_rejections;
  nlohmann::json win = nlohmann::json::array();
  for (const auto& w : s.outages) win.push_back({w.first, w.second});
  j["outages"] = win;
  j["outage_dropped"] = s.outage_dropped;
  j["data_duration_s"] = s.data_duration_s;
  j["realtime_factor"] = s.realtime_factor;
  if (s.realtime) {
    const RtReport& r = *s.realtime;
    nlohmann::json rt;
    rt["speed"] = r.speed;
    rt["stopped_by_signal"] = r.stopped_by_signal;
    rt["estimator_errors"] = r.estimator_errors;
    rt["health_lines"] = r.health_lines;
    rt["peak_rss_mb"] = r.peak_rss_mb;
    nlohmann::json sensors = nlohmann::json::object();
    for (const auto& kv : r.sensors) {
      const RtSensorReport& q = kv.second;
      sensors[kv.first] = {{"received", q.received},
                           {"fed", q.fed},
                           {"dropped", q.dropped},
                           {"late", q.late},
                           {"time_back", q.time_back},
                           {"gaps", q.gaps},
                           {"deadline_misses", q.deadline_misses},
                           {"producer_waits", q.producer_waits},
                           {"buffer_capacity", q.buffer_capacity},
                           {"buffer_max_fill", q.buffer_max_fill},
                           {"deadline_ms", q.deadline_ms},
                           {"latency_ms", {{"p50", q.latency_p50_ms}, {"p99", q.latency_p99_ms}, {"max", q.latency_max_ms}}},
                           {"silent_at_end", q.silent_at_end}};
    }
    rt["sensors"] = sensors;
    j["realtime"] = rt;
  }
  nlohmann::json outs = nlohmann::json::array();
  for (const auto& o : s.outputs) {
    nlohmann::json x;
    x["output"] = o.output;
    x["format"] = o.format;
    x["records"] = o.records;
    if (o.stream) {
      const ByteOutputStats& b = *o.stream;
      x["sentences_written"] = b.sentences_written;
      x["sentences_dropped"] = b.sentences_dropped;
      x["bytes_written"] = b.bytes_written;
      if (b.uri.rfind("tcp:", 0) == 0) {
        x["clients_connected"] = b.clients_connected;
        x["clients_refused"] = b.clients_refused;
        x["clients_closed_stalled"] = b.clients_closed_stalled;
        x["clients_closed_gone"] = b.clients_closed_gone;
      }
    }
    outs.push_back(x);
  }
  j["outputs"] = outs;
  j["error"] = s.error.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.error);
  // Any text may carry bytes of a damaged input file (warnings quote fields; paths, header fields):
  // replacing invalid UTF-8 here covers every string at once, where sanitising at each place that
  // quotes input would miss the next one added (strict mode throws type_error.316 and lost the summary).
  write_text_file(path, j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

}  // namespace gilnav
