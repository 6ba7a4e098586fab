// FgoEstimator: intake, the initialising filter, keyframes at measurement times, the window solve and
// the published solution (header: include/gilnav/fgo/fgo_estimator.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "fgo_impl.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/ins/mechanization.hpp"
#include "gilnav/io/base_obs_buffer.hpp"

namespace gilnav {

using fgo::FactorKind;
using fgo::Keyframe;

// Before the graph starts, the initialising filter's solutions are the estimator's.
class FgoEstimator::Impl::Forward final : public SolutionSink {
 public:
  Forward(FgoEstimator& o, FgoEstimator::Impl& m) : o_(o), m_(m) {}
  void publish(const TrajectoryEpoch& e) override {
    m_.last_published = e.t;
    o_.publish(e);
  }

 private:
  FgoEstimator& o_;
  FgoEstimator::Impl& m_;
};

FgoEstimator::Impl::Impl(FgoEstimator& o, const FgoOptions& fo, const InsEstimatorOptions& io, const InsGnssInputs& g, BaseObsBuffer* b)
    : owner(o), opt(fo), ins(io), gnss(g), noise(PreintegrationNoise::from(io.ins.noise)), base(b) {
  if (opt.mode != "fgo_ss" && opt.mode != "fgo_ds") throw Error("fgo: unknown mode '" + opt.mode + "' (fgo_ss | fgo_ds)");
  InsEstimatorOptions init_opt = ins;
  init_opt.mode = init_mode();
  if (opt.gnss_factors == "dd") {
    if (!base || !gnss.header || !gnss.broadcast) throw Error("fgo.factors.gnss=dd: needs rover and base observations (input.base_obs) and a navigation file");
    p_base = opt.dd_base_position_ecef_m.empty() ? base->header_position_ecef_m()
                                                 : Eigen::Vector3d(opt.dd_base_position_ecef_m[0], opt.dd_base_position_ecef_m[1], opt.dd_base_position_ecef_m[2]);
    if (!p_base.allFinite() || p_base.norm() < 6.0e6)
      throw Error("fgo.factors.gnss=dd: the base position (fgo.dd.base_position_ecef_m or the APPROX POSITION XYZ of " + base->path() +
                  ") is not a position on the Earth");
  }
  if (opt.gnss_factors == "ppp") {
    if (!gnss.header || !gnss.precise) throw Error("fgo.factors.gnss=ppp: needs observations and precise orbits and clocks");
    builder = std::make_unique<PppObservationBuilder>(ins.ppp, ins.signals, *gnss.precise, gnss.biases, *gnss.header);
    model = std::make_unique<PppModel>(ins.ppp.model, gnss.antennas, gnss.header->antenna_type, gnss.header->antenna_delta_hen_m);
    collected.reserve(64);
  }
  init = std::make_unique<InsEstimator>(init_opt, gnss);
  forward = std::make_unique<Forward>(owner, *this);
  init->set_sink(forward.get());
  arcs.resize(static_cast<size_t>(kMaxSatIndex));
  graph = std::make_unique<fgo::WindowGraph>(opt.mode == "fgo_ds");
}

void FgoEstimator::Impl::warn(const std::string& w) {
  if (warnings.size() < 200) warnings.push_back(w);
}

std::unique_ptr<ImuPreintegration> FgoEstimator::Impl::new_preintegration(const GpsTime& t, const NavState& s) const {
  auto p = std::make_unique<ImuPreintegration>(noise, pre_capacity);
  p->reset(t, s.b_a, s.b_g);
  return p;
}

NavState FgoEstimator::Impl::predicted() const {
  const Keyframe& kf = *graph->keyframes().back();
  if (pre->size() == 0) return kf.nav();
  NavState s = preintegration_predict(*pre, kf.nav());
  s.t = now;
  return s;
}

void FgoEstimator::Impl::start_graph() {
  const NavState nav = init->nav();
  const EkfState& st = init->state();
  Eigen::Matrix<double, 15, 15> P = st.P().topLeftCorner<15, 15>();
  P = 0.5 * (P + P.transpose());
  // A floor keeps the prior invertible (a bias the filter has not moved has its initial sigma anyway).
  for (int i = 0; i < 15; ++i) P(i, i) = std::max(P(i, i), 1e-12);
  graph->clear();
  Keyframe& kf = graph->add_keyframe(nav.t, nav, nullptr);
  graph->add_factor(FactorKind::NavPrior, std::make_unique<fgo::NavPriorFactor>(nav, P), nullptr, {kf.pose, kf.sb}, kf.id);
  now = nav.t;
  pre = new_preintegration(now, nav);
  started = true;
  latest_zwd = nullptr;
  latest_drift = nullptr;
  for (Arc& a : arcs) a = Arc{};
  init_stats = init->stats();
  init.reset();  // from here on the graph estimates alone
  ++keyframes;
}

void FgoEstimator::Impl::feed_imu(const ImuRecord& raw) {
  if (!raw.dtheta_b.allFinite() || !raw.dv_b.allFinite() || !std::isfinite(raw.dt) || !(raw.dt > 0.0)) {
    count(input_rejections, "imu record with a non-finite value or a non-positive interval");
    return;
  }
  if (!started) {
    init->feed(raw);
    if (init->aligned() && init->heading_known()) {
      if (!aligned_since) aligned_since = init->nav().t;
      if (init->nav().t - *aligned_since >= opt.init_after_s) {
        imu_dt = raw.dt;
        pre_capacity = static_cast<std::size_t>(std::ceil(2.0 * opt.max_keyframe_interval_s / std::max(imu_dt, 1e-4))) + 16;
        start_graph();
      }
    } else {
      aligned_since.reset();
    }
    return;
  }
  if (raw.t - raw.dt < now - 1e-6) {
    count(input_rejections, "imu record older than the graph time");
    return;
  }
  last_raw = raw;
  have_raw = true;
  // A gap: the preintegration bridges it as the filter does (constant rates of this record).
  ImuRecord rec = raw;
  if (raw.t - raw.dt > now + 1e-6) {
    count(input_rejections, "imu gap bridged");
    rec.dt = raw.t - now;
  }
  // Measurements inside (now, rec.t]: split the record there, a keyframe at each.
  while (!queue.empty() && queue.front().t <= rec.t + 1e-9) {
    const GpsTime tm = std::max(queue.front().t, now);
    if (tm > now + 1e-9) {
      ImuRecord first, second;
      split_increment(rec, tm, &first, &second);
      pre->integrate(first);
      now = tm;
      rec = second;
    }
    process_measurement(queue.front().kind);
    queue.pop_front();
  }
  if (rec.dt > 1e-9) {
    pre->integrate(rec);
    now = rec.t;
  }
  // A keyframe at least every opt.max_keyframe_interval_s (an IMU-only keyframe bounds the preintegration).
  if (pre->dt() >= opt.max_keyframe_interval_s) after_keyframe(keyframe_now());
  publish_now();
}

Keyframe& FgoEstimator::Impl::keyframe_now() {
  Keyframe& newest = *graph->keyframes().back();
  if (std::abs(newest.t - now) < 1e-6 || pre->dt() < 1e-6) return newest;
  const NavState init_state = predicted();
  const Keyframe* prev = &newest;
  std::unique_ptr<ImuPreintegration> p = std::move(pre);
  const ImuPreintegration* pp = p.get();
  Keyframe& kf = graph->add_keyframe(now, init_state, std::move(p));
  graph->add_factor(FactorKind::Imu, std::make_unique<fgo::ImuFactor>(pp), nullptr,
                    {const_cast<double*>(prev->pose), const_cast<double*>(prev->sb), kf.pose, kf.sb}, kf.id);
  pre = new_preintegration(now, init_state);
  ++keyframes;
  vehicle_factors(kf, *pp);
  return kf;
}

// ZUPT at rest / NHC while moving at the new keyframe (vehicle.*, zupt.*, nhc.*), the EKF's models. The
// EKF applies them every zupt.interval_s / nhc.interval_s; a keyframe interval dt carries the information
// of dt / interval of them: the sigma is divided by sqrt of that.
void FgoEstimator::Impl::vehicle_factors(Keyframe& kf, const ImuPreintegration& p) {
  const VehicleConstraintOptions& v = ins.vehicle;
  const NavState s = kf.nav();
  const double speed = s.v_ecef.norm();
  // Rest: slow, and the interval's specific force steady and rates small (the alignment's thresholds).
  bool rest = false;
  if ((v.zupt || v.zaru) && speed < v.zupt_max_speed_m_s && p.size() >= 2) {
    double sf = 0.0, sf2 = 0.0, w = 0.0;
    for (const ImuRecord& r : p.records()) {
      const double f = ((r.dv_b - s.b_a * r.dt) / r.dt).norm();
      sf += f;
      sf2 += f * f;
      w += ((r.dtheta_b - s.b_g * r.dt) / r.dt).norm();
    }
    const double n = static_cast<double>(p.size());
    const double sd = std::sqrt(std::max(0.0, sf2 / n - (sf / n) * (sf / n)));
    rest = sd <= ins.ins.align.stationary_max_accel_std && w / n <= ins.ins.align.stationary_max_gyro;
    if (rest) {
      // The EKF's deceleration test: the mean specific force of the interval's last zupt.accel_window_s,
      // turned into ECEF with the keyframe's attitude, is gravity in the horizontal (a smooth stop, quiet
      // for the IMU, still decelerates).
      Eigen::Vector3d dv = Eigen::Vector3d::Zero();
      double span = 0.0;
      for (auto it = p.records().rbegin(); it != p.records().rend() && span < v.zupt_accel_window_s; ++it) {
        dv += it->dv_b;
        span += it->dt;
      }
      if (span > 0.0) rest = horizontal_acceleration(s.R_e_b, dv / span - s.b_a, s.p_ecef) < v.zupt_max_accel_m_s2;
    }
  }
  if (rest && v.zupt) {
    const double share = std::max(1.0, p.dt() / std::max(v.zupt_interval_s, 1e-3));
    graph->add_factor(FactorKind::Vehicle, std::make_unique<fgo::ZeroVelocityFactor>(v.zupt_sigma_m_s / std::sqrt(share)), nullptr, {kf.sb},
                      kf.id);
    ++updaters["zupt"].applied;
  } else if (v.nhc && speed >= v.nhc_min_speed_m_s) {
    const double share = std::max(1.0, p.dt() / std::max(v.nhc_interval_s, 1e-3));
    graph->add_factor(FactorKind::Vehicle,
                      std::make_unique<fgo::NhcFactor>(v.nhc_lateral_sigma_m_s / std::sqrt(share), v.nhc_vertical_sigma_m_s / std::sqrt(share)),
                      nullptr, {kf.pose, kf.sb}, kf.id);
    ++updaters["nhc"].applied;
  }
}

void FgoEstimator::Impl::process_measurement(int kind) {
  const Pending& m = queue.front();
  if (kind == 0 && opt.gnss_factors == "dd") dd_keyframe(m.epoch);
  else if (kind == 0) gnss_keyframe(m.epoch);
  else if (kind == 1) position_keyframe(m.fix);
  else lidar_keyframe(m.sweep);
}

void FgoEstimator::Impl::after_keyframe(Keyframe& /*kf: the window is solved as a whole*/) {
  const auto t0 = std::chrono::steady_clock::now();
  // Keep the values: a solve that ends with a non-finite state goes back to them.
  auto& kfs = graph->keyframes();
  ceres::Solver::Summary s = graph->solve(opt.max_iterations, opt.max_solver_time_s);
  static const bool debug = std::getenv("GILNAV_FGO_DEBUG") != nullptr;  // a census of the window every 200 keyframes
  if (debug && keyframes % 200 == 0)
    std::fprintf(stderr, "kf %d: blocks %d params %d residuals %d iterations %d time %.1f ms factors %zu\n", keyframes,
                 s.num_parameter_blocks, s.num_parameters, s.num_residuals, static_cast<int>(s.iterations.size()),
                 s.total_time_in_seconds * 1e3, graph->factors().size());
  if (debug && keyframes % 200 == 0) std::fprintf(stderr, "  %s\n", graph->census().c_str());
  if (s.termination_type == ceres::FAILURE) count(epoch_failures, "window solve failed (window kept)");
  else if (s.termination_type == ceres::NO_CONVERGENCE) count(epoch_failures, "window solve not converged in the iteration / time budget");
  for (int round = 0; round < opt.gnss_outlier_rounds; ++round) {
    if (gnss_outliers(*kfs.back()) == 0) break;
    s = graph->solve(opt.max_iterations, opt.max_solver_time_s);
  }
  // Re-integration where a keyframe's bias moved far from the preintegration's linearisation point.
  for (size_t i = 1; i < kfs.size(); ++i) {
    Keyframe& k = *kfs[i];
    if (!k.pre) continue;
    const NavState prev = kfs[i - 1]->nav();
    if ((prev.b_a - k.pre->b_a0()).norm() > opt.reintegrate_accel_bias_m_s2 || (prev.b_g - k.pre->b_g0()).norm() > opt.reintegrate_gyro_bias_rad_s) {
      k.pre->reintegrate(prev.b_a, prev.b_g);
      for (auto& f : graph->factors())
        if (f->kind == FactorKind::Imu && f->keyframe == k.id) static_cast<fgo::ImuFactor*>(f->cost.get())->refresh();
      ++reintegrations;
    }
  }
  // The running preintegration from the newest keyframe: its biases too.
  {
    const NavState nb = kfs.back()->nav();
    if ((nb.b_a - pre->b_a0()).norm() > opt.reintegrate_accel_bias_m_s2 || (nb.b_g - pre->b_g0()).norm() > opt.reintegrate_gyro_bias_rad_s)
      pre->reintegrate(nb.b_a, nb.b_g);
  }
  bool finite = true;
  for (const auto& k : kfs) {
    for (double v : k->pose) finite = finite && std::isfinite(v);
    for (double v : k->sb) finite = finite && std::isfinite(v);
  }
  if (!finite) {
    count(epoch_failures, "window solution not finite (graph restarted from the newest finite state)");
    warn(to_string(kfs.back()->t) + ": window solution not finite; graph restarted");
    // Restart: the last published state with a wide prior (nothing non-finite is ever published).
    started = false;
    aligned_since.reset();
    InsEstimatorOptions init_opt = ins;
    init_opt.mode = init_mode();
    init = std::make_unique<InsEstimator>(init_opt, gnss);
    init->set_sink(forward.get());
    graph->clear();
    have_cov = false;  // the restarted window's own, from its first solve
    return;
  }
  while (static_cast<int>(kfs.size()) > opt.window_size) {
    std::string why;
    if (!graph->marginalize_oldest(&why)) {
      count(epoch_failures, "marginalisation failed (information of the oldest keyframe dropped)");
      warn(to_string(kfs.front()->t) + ": marginalisation failed: " + why);
    }
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  solve_time.add(ms);
  const GpsTime kf_t = kfs.back()->t;
  if (opt.output_covariance && opt.mode == "fgo_ss" &&
      (!have_cov || !cov_t || kf_t - *cov_t >= opt.covariance_interval_s - 1e-6 || kf_t < *cov_t)) {
    const auto tc = std::chrono::steady_clock::now();
    have_cov = graph->newest_covariance(&cov_pose, &cov_vel);
    cov_t = kf_t;
    if (!have_cov) count(epoch_failures, "newest keyframe's covariance not computed (its sd not published)");
    covariance_time.add(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - tc).count());
  }
}

void FgoEstimator::Impl::publish_now() {
  if (!started || opt.mode == "fgo_ds") return;  // fgo_ds publishes its batch solution at the end
  const NavState s = predicted();
  const bool aided = have_gnss && (s.t - last_gnss_t) <= ins.filter.status_hold_s;
  emit(s, aided ? graph->keyframes().back()->num_sats : 0, aided);
}

// The one way a graph state reaches the sink: finite only, on the output grid, stamps increasing.
void FgoEstimator::Impl::emit(const NavState& s, int num_sats, bool aided) {
  if (!s.p_ecef.allFinite() || !s.v_ecef.allFinite() || !s.R_e_b.allFinite()) return;
  TrajectoryEpoch e;
  e.t = s.t;
  e.p_ecef = s.p_ecef;
  e.v_ecef = s.v_ecef;
  const Geodetic g = geodetic_from_ecef(s.p_ecef);
  e.attitude = euler_from_R_n_b(R_ned_ecef(g.lat, g.lon) * s.R_e_b);
  e.status = aided ? aided_status : SolutionStatus::DeadReckoning;
  e.num_sats = num_sats;
  if (have_cov && opt.mode == "fgo_ss") {
    const Eigen::Matrix3d Pp = cov_pose.bottomRightCorner<3, 3>(), Pa = cov_pose.topLeftCorner<3, 3>();
    set_sd_from_ecef(e, R_ned_ecef(g.lat, g.lon), &Pp, &cov_vel, &Pa);
  }
  if (ins.filter.output_interval_s > 0.0) {
    const double k = std::round(e.t.to_double() / ins.filter.output_interval_s);
    if (std::abs(e.t.to_double() - k * ins.filter.output_interval_s) > 0.5 * imu_dt) return;
  }
  if (last_published && !(e.t > *last_published)) return;
  last_published = e.t;
  ++solutions;
  owner.publish(e);
}

// ------------------------------------------------------------------------------------------ public
FgoEstimator::FgoEstimator(const FgoOptions& opt, const InsEstimatorOptions& ins, const InsGnssInputs& gnss, BaseObsBuffer* base)
    : impl_(std::make_unique<Impl>(*this, opt, ins, gnss, base)) {}

FgoEstimator::~FgoEstimator() = default;

void FgoEstimator::feed(const ImuRecord& imu) { impl_->feed_imu(imu); }

namespace {
template <class Fill>
void enqueue(FgoEstimator::Impl& m, int kind, const GpsTime& t, Fill fill) {
  if (t < m.now - 1e-6) {
    m.count(m.input_rejections, "measurement older than the graph time");
    return;
  }
  if (m.queue.size() >= 16) {
    m.queue.pop_front();
    m.count(m.input_rejections, "measurement queue full (oldest dropped)");
  }
  FgoEstimator::Impl::Pending p;
  p.kind = kind;
  p.t = t;
  fill(p);
  auto it = m.queue.end();
  while (it != m.queue.begin() && (it - 1)->t > t) --it;
  m.queue.insert(it, std::move(p));
}
}  // namespace

void FgoEstimator::feed(const ObsEpoch& epoch) {
  Impl& m = *impl_;
  if (!m.started) {
    m.init->feed(epoch);
    return;
  }
  if (m.opt.gnss_factors != "ppp" && m.opt.gnss_factors != "dd") {
    ++ignored_["gnss epoch not used (fgo.factors.gnss is position or none)"];
    return;
  }
  enqueue(m, 0, epoch.time, [&](Impl::Pending& p) { p.epoch = epoch; });
}

void FgoEstimator::feed(const PositionFix& fix) {
  Impl& m = *impl_;
  if (!m.started) {
    m.init->feed(fix);
    return;
  }
  if (m.opt.gnss_factors != "position") {
    ++ignored_["position fix not used (fgo.factors.gnss is not position)"];
    return;
  }
  enqueue(m, 1, fix.t, [&](Impl::Pending& p) { p.fix = fix; });
}

void FgoEstimator::feed(const LidarSweep& sweep) {
  Impl& m = *impl_;
  if (!m.opt.lidar_factors) {
    ++ignored_["lidar sweep not used (fgo.factors.lidar off)"];
    return;
  }
  if (sweep.points.empty()) {
    m.count(m.input_rejections, "lidar sweep empty");
    return;
  }
  if (!std::isfinite(sweep.duration_s) || !(sweep.duration_s > 0.0) || sweep.duration_s > 1.0) {
    m.count(m.input_rejections, "lidar sweep with a bad duration");
    return;
  }
  if (!m.started) {
    m.count(m.input_rejections, "lidar sweep before the graph started");
    return;
  }
  const GpsTime t = sweep.t_end();
  if (m.have_lidar_t && (!(t > m.last_lidar_t) || t - m.last_lidar_t < m.opt.lidar_keyframe_min_interval_s)) {
    m.count(m.input_rejections, "lidar sweep too close to the previous keyframe sweep (skipped)");
    return;
  }
  enqueue(m, 2, t, [&](Impl::Pending& p) { p.sweep = sweep; });
}

void FgoEstimator::finish() {
  Impl& m = *impl_;
  if (!m.started) {
    if (m.init) m.init->finish();
    return;
  }
  if (m.queue.size()) m.count(m.input_rejections, "measurement after the last IMU sample (not used)", static_cast<int>(m.queue.size()));
  m.queue.clear();
  if (m.opt.mode == "fgo_ds") m.batch_stage();
}

EstimatorStats FgoEstimator::stats() const {
  const Impl& m = *impl_;
  EstimatorStats s;
  s = m.init ? m.init->stats() : m.init_stats;  // the initialising filter's, then the graph's
  for (const auto& kv : m.updaters) s.updaters["fgo_" + kv.first] = kv.second;
  for (const auto& kv : m.rejections) s.rejections[kv.first] += kv.second;
  for (const auto& kv : m.input_rejections) s.input_rejections[kv.first] += kv.second;
  for (const auto& kv : ignored_) s.input_rejections[kv.first] += kv.second;
  for (const auto& kv : m.epoch_failures) s.epoch_failures[kv.first] += kv.second;
  s.solutions += m.solutions;
  s.warnings.insert(s.warnings.end(), m.warnings.begin(), m.warnings.end());
  if (m.builder)
    for (const auto& kv : m.builder->rejections()) s.rejections[kv.first] += kv.second;
  if (m.solve_time.count > 0) {
    s.timing_ms["keyframe_mean_ms"] = m.solve_time.mean();
    s.timing_ms["keyframe_p99_ms"] = m.solve_time.p99();
    s.timing_ms["keyframes"] = m.keyframes;
    s.timing_ms["reintegrations"] = m.reintegrations;
    if (m.covariance_time.count > 0) {
      s.timing_ms["covariance_mean_ms"] = m.covariance_time.mean();
      s.timing_ms["covariance_p99_ms"] = m.covariance_time.p99();
    }
    if (m.lidar_time.count > 0) {
      s.timing_ms["lidar_keyframe_mean_ms"] = m.lidar_time.mean();
      s.timing_ms["lidar_keyframe_p99_ms"] = m.lidar_time.p99();
    }
  }
  if (m.opt.mode == "fgo_ds") {
    s.timing_ms["batch_ms"] = m.batch_ms;
    s.timing_ms["batch_keyframes"] = m.batch_keyframes;
  }
  return s;
}

}  // namespace gilnav
