#include "run_session.hpp"

#include <filesystem>

#include "gilnav/core/error.hpp"
#include "gilnav/fgo/fgo_static_estimator.hpp"
#include "gilnav/filter/gnss_estimator.hpp"
#include "gilnav/filter/ins_estimator.hpp"
#include "gilnav/gnss/ephemeris.hpp"
#include "gilnav/gnss/satellite_source.hpp"
#include "gilnav/io/base_obs_buffer.hpp"
#include "gilnav/io/output_file.hpp"
#include "gilnav/io/text_file.hpp"
#include "gilnav/pipeline/run_config.hpp"

namespace gilnav {

// updates.csv: one line per update (output.update_log).
class UpdateLog final : public UpdateListener {
 public:
  explicit UpdateLog(const std::string& path) : f_(path) { f_.write("week,tow,updater,outcome,nis,dof\n"); }
  void on_update(const GpsTime& t, const std::string& updater, const std::string& outcome, double nis, int dof) override {
    f_.printf("%d,%.6f,%s,%s,%.4f,%d\n", t.week(), t.tow(), updater.c_str(), outcome.c_str(), nis, dof);
  }
  void close() { f_.close(); }

 private:
  OutputFile f_;
};

RunSession::RunSession(const RunConfig& c, const std::string& dir) : cfg(c), out_dir(dir) { outages.tow = c.run.outages; }
RunSession::~RunSession() = default;

void RunSession::open_inputs() {
  const bool ins = cfg.run.ins_mode();
  // GNSS only for the alignment:
  const bool free_ins = cfg.run.mode == "ins_only" || cfg.run.mode == "lio" || cfg.fgo_gnss("none");
  const bool lc = cfg.run.mode == "lc_ins" || cfg.fgo_gnss("position");
  const bool use_obs = !lc && !(free_ins && cfg.input.obs.empty());
  const bool use_fixes = lc || (free_ins && cfg.input.obs.empty());
  if (use_obs && cfg.input.obs.empty()) throw Error("input.obs: no observation file given (mode " + cfg.run.mode + ")");
  if (use_fixes && cfg.input.position_fixes.empty())
    throw Error("input.position_fixes: no position file given (mode " + cfg.run.mode +
                " needs positions of another solution, e.g. an RTKLIB .pos)");
  // fgo.motion: static is the GNSS-only static graph: no IMU, no LiDAR.
  const bool fgo_static = cfg.run.fgo_mode() && cfg.fgo.motion == "static";
  if (fgo_static && !cfg.fgo_gnss("ppp"))
    throw Error("fgo.motion=static: the static graph needs fgo.factors.gnss: ppp (not " + cfg.fgo.gnss_factors + ")");
  if (fgo_static && !cfg.imu.file.empty())
    loop_warnings.push_back("imu.file: not read (fgo.motion=static is GNSS only)");
  if (ins && !fgo_static && cfg.imu.file.empty()) throw Error("imu.file: no IMU file given (mode " + cfg.run.mode + ")");
  if (use_obs) {
    const bool ppp = cfg.run.mode != "spp" && !free_ins && !cfg.fgo_gnss("dd");
    products = GnssProducts::load(cfg.input, ppp, cfg.ephemeris);
    reader = std::make_unique<RinexObsReader>(cfg.input.obs);
    auto s = std::make_unique<GnssObsSource>(*reader, cfg.run, outages);
    obs_source = s.get();
    sources.push_back(std::move(s));
  }
  if (cfg.fgo_gnss("dd")) {
    if (cfg.input.base_obs.empty())
      throw Error("input.base_obs: no base station observations given (fgo.factors.gnss dd; `replay --dataset` sets it from the manifest)");
    base_obs = std::make_unique<BaseObsBuffer>(cfg.input.base_obs);
  }
  if (use_fixes)
    sources.push_back(std::make_unique<PositionFixSource>(cfg.input.position_fixes, outages, cfg.lc.default_sigma_m,
                                                          cfg.lc.default_velocity_sigma_m_s));
  // The factor graph uses the LiDAR where the input has it and fgo.factors.lidar is on.
  if (cfg.run.lidar_mode() || (cfg.run.fgo_mode() && !fgo_static && cfg.fgo.lidar_factors && !cfg.input.lidar_index.empty())) {
    if (cfg.input.lidar_index.empty())
      throw Error("input.lidar_index: no LiDAR sweep index given (mode " + cfg.run.mode + "; `replay --dataset` sets it from the manifest)");
    sources.push_back(std::make_unique<LidarSweepSource>(cfg.input.lidar_index, cfg.run, cfg.lidar.geometry.rotation_hz));
  }
  if (ins && !fgo_static) {
    auto s = std::make_unique<ImuSource>(cfg.imu);
    imu_source = s.get();
    sources.push_back(std::move(s));
  }
  sum.read_time_s = std::chrono::duration<double>(Clock::now() - t_start).count();
}

void RunSession::make_estimator() {
  if (!cfg.run.ins_mode()) {
    GnssEstimatorOptions go;
    go.mode = cfg.run.mode;
    go.signals = cfg.signals;
    go.spp = cfg.spp;
    go.ppp = cfg.ppp;
    go.p_b_antenna_m = cfg.extrinsics.p_b_antenna_m;
    est = std::make_unique<GnssEstimator>(go, *products->broadcast_source, products->klobuchar, products->precise_source.get(),
                                          products->antennas.get(), products->biases.get(), reader->header());
    return;
  }
  const RinexObsHeader* header = reader ? &reader->header() : nullptr;
  InsGnssInputs g;
  if (products) g = products->ins_inputs(header);
  else g.header = header;
  if (cfg.run.fgo_mode() && cfg.fgo.motion == "static") {
    GnssEstimatorOptions go;
    go.mode = "ppp_static";
    go.signals = cfg.signals;
    go.spp = cfg.spp;
    go.ppp = cfg.ppp;
    go.p_b_antenna_m = cfg.extrinsics.p_b_antenna_m;
    est = std::make_unique<FgoStaticEstimator>(cfg.fgo, go, g);
    return;
  }
  if (cfg.run.fgo_mode()) {
    FgoOptions fo = cfg.fgo;
    if (cfg.input.lidar_index.empty()) fo.lidar_factors = false;
    est = std::make_unique<FgoEstimator>(fo, ins_estimator_options(cfg), g, base_obs.get());
    return;
  }
  est = std::make_unique<InsEstimator>(ins_estimator_options(cfg), g);
}

void RunSession::open_writers() {
  TrajectoryColumns cols;
  cols.velocity = cols.sd_velocity = est->publishes_velocity();
  cols.attitude = cols.sd_attitude = est->publishes_attitude();
  sink = std::make_unique<SolutionOutputs>(cfg, out_dir, cols);
  est->set_sink(sink.get());
  if (cfg.output.update_log) {
    update_log = std::make_unique<UpdateLog>(out_dir + "/updates.csv");
    est->set_update_listener(update_log.get());
  }
}

void RunSession::close_outputs() {
  if (sink) sink->close();
  if (update_log) update_log->close();
}

void RunSession::finish_summary() {
  if (imu_source) imu_source->collect();
  const bool ins = cfg.run.ins_mode();
  std::vector<std::string> all;
  if (products) all = products->warnings;
  if (reader) all.insert(all.end(), reader->warnings().begin(), reader->warnings().end());
  if (base_obs) {
    const std::vector<std::string> w = base_obs->warnings();
    all.insert(all.end(), w.begin(), w.end());
  }
  for (const auto& s : sources) {
    all.insert(all.end(), s->warnings().begin(), s->warnings().end());
    for (const auto& kv : s->counts()) {
      if (kv.first.find("outage") != std::string::npos) sum.outage_dropped[kv.first] += kv.second;
      else if (kv.first == "position fixes fed") sum.position_fixes += kv.second;
      else sum.input_rejections[kv.first] += kv.second;
    }
  }
  if (obs_source) {
    sum.epochs_read = obs_source->epochs_read();
    sum.epochs_skipped = obs_source->epochs_skipped();
  }
  if (est) {
    const EstimatorStats st = est->stats();
    sum.updates = st.updaters;
    sum.rejections = st.rejections;
    sum.epoch_failures = st.epoch_failures;
    for (const auto& kv : st.input_rejections) sum.input_rejections[kv.first] += kv.second;
    sum.mean_sats_per_system = st.mean_sats_per_system;
    sum.timing_ms = st.timing_ms;
    sum.epochs_solved = ins ? 0 : st.solutions;
    if (ins)
      for (const auto& kv : st.updaters)
        if (kv.first == "ppp" || kv.first == "position" || kv.first == "fgo_ppp" || kv.first == "fgo_position" || kv.first == "fgo_dd") sum.epochs_solved += kv.second.applied;
    all.insert(all.end(), st.warnings.begin(), st.warnings.end());
  }
  all.insert(all.end(), loop_warnings.begin(), loop_warnings.end());  // the loop's own (real-time events)
  if (sink) {
    sum.solutions = sink->rows();
    sum.outputs = sink->report();
    if (sink->first()) sum.data_duration_s = *sink->last() - *sink->first();
  }
  sum.warnings_total = static_cast<int>(all.size());
  if (all.size() > 200) all.resize(200);
  sum.warnings = all;
  sum.wall_time_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  sum.realtime_factor = sum.wall_time_s > 0.0 ? sum.data_duration_s / sum.wall_time_s : 0.0;
}

RunSummary run_session(const RunConfig& cfg, const std::string& config_yaml, const std::string& out_dir,
                       const std::function<void(RunSession&)>& body) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw Error("cannot create the output folder '" + out_dir + "' (" + ec.message() + ")");
  // A summary.json left by an earlier run must not pass for this one's if this one cannot write its own.
  std::filesystem::remove(out_dir + "/summary.json", ec);
  RunSession r(cfg, out_dir);
  r.sum.mode = cfg.run.mode;
  r.sum.outages = cfg.run.outages;
  try {
    write_text_file(out_dir + "/config_used.yaml", config_yaml);
    r.open_inputs();
    r.make_estimator();
    r.open_writers();
    body(r);
    r.close_outputs();
    r.finish_summary();
    write_run_summary(out_dir + "/summary.json", r.sum);
  } catch (const std::exception& e) {
    // Nothing computed is lost: the rows written stay, the summary says what stopped the run.
    r.sum.error = e.what();
    try {
      r.close_outputs();
    } catch (const std::exception& e2) {
      r.loop_warnings.push_back(std::string("trajectory not complete: ") + e2.what());
    }
    try {
      r.finish_summary();
      write_run_summary(out_dir + "/summary.json", r.sum);
    } catch (const std::exception&) {  // e.g. a full disk: the caller sees that summary.json is absent
    }
    throw;
  }
  return r.sum;
}

}  // namespace gilnav
