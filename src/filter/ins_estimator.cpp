#include "gilnav/filter/ins_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "gilnav/core/buffers.hpp"
#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/ins/alignment.hpp"
#include "gilnav/ins/earth_model.hpp"
#include "gilnav/ins/ins_measurements.hpp"
#include "gilnav/ins/mechanization.hpp"
#include "imu_window.hpp"
#include "ins_pending.hpp"

namespace gilnav {
namespace {

constexpr int kPendingSlots = 8;
constexpr size_t kMaxWarnings = 500;
// Error states: INS (21 with scale factors), clocks, drift, wet delay, gradients, ambiguities, and the
// LiDAR clones (6 each, one more than the window while the newest is added).
int capacity_for(const InsEstimatorOptions& o) {
  const bool lidar = o.mode == "gil" || o.mode == "lio";
  return ins_idx::kWithScale + kNumGnssSystems + 1 + 1 + 2 + o.filter.max_ambiguities + (lidar ? 6 * (o.lidar_update.window_size + 1) : 0);
}
constexpr size_t kPoseHistory = 512;  // IMU poses kept for the de-skew (2.5 s at 200 Hz)

}  // namespace

void InsFilterOptions::load(Config& cfg) {
  cfg.get_positive("filter.align_window_s", align_window_s);
  cfg.get("filter.unknown_heading_sigma_deg", unknown_heading_sigma_deg, 1.0, 180.0);
  cfg.get_positive("filter.max_imu_gap_s", max_imu_gap_s);
  cfg.get_positive("filter.max_imu_dt_s", max_imu_dt_s);
  cfg.get("filter.max_ambiguities", max_ambiguities, 4, 500);
  cfg.get("output.interval_s", output_interval_s, 0.0);
  cfg.get_positive("output.status_hold_s", status_hold_s);
}


InsEstimator::InsEstimator(const InsEstimatorOptions& opt, const InsGnssInputs& gnss)
    : opt_(opt),
      gnss_(gnss),
      n_(ins_error_dim(opt.ins)),
      state_(capacity_for(opt)),
      window_(std::make_unique<ImuWindow>(opt.filter.align_window_s)),
      short_window_(std::make_unique<ImuWindow>(opt.vehicle.zupt_accel_window_s)),
      lc_(opt.lc),
      vehicle_(opt.vehicle) {
  // gil and lio are ppp_ins and ins_only with the LiDAR.
  if (opt_.mode == "gil" || opt_.mode == "lio") {
    use_lidar_ = true;
    opt_.mode = opt_.mode == "gil" ? "ppp_ins" : "ins_only";
    lidar_ = std::make_unique<LidarUpdater>(opt_.lidar_update, opt_.T_b_l);
    history_.resize(kPoseHistory);
  }
  if (opt_.mode != "ppp_ins" && opt_.mode != "lc_ins" && opt_.mode != "ins_only")
    throw Error("InsEstimator: unknown mode '" + opt_.mode + "' (ppp_ins, lc_ins, ins_only, gil, lio)");
  if (gnss_.broadcast && gnss_.klobuchar) spp_ = std::make_unique<SppSolver>(opt_.spp, opt_.signals, *gnss_.broadcast, *gnss_.klobuchar);
  if (opt_.mode == "ppp_ins") {
    if (!gnss_.precise || !gnss_.header || !spp_) throw Error("mode ppp_ins needs observations, broadcast and precise orbits/clocks (input.obs, input.nav, input.sp3)");
    ppp_ = std::make_unique<PppUpdater>(opt_.ppp, opt_.signals, *gnss_.precise, gnss_.antennas, gnss_.biases, *gnss_.header);
    if (opt_.doppler_update.enabled) {
      doppler_ = std::make_unique<DopplerUpdater>(opt_.doppler_update);
      doppler_->set_glonass_channels(*gnss_.header);
    }
  }
  pending_slots_.resize(kPendingSlots);
  pending_.reserve(kPendingSlots);
  Phi_.resize(n_, n_);
  Qd_.resize(n_, n_);
}

InsEstimator::~InsEstimator() = default;

void InsEstimator::warn(const std::string& w) {
  if (warnings_.size() < kMaxWarnings) warnings_.push_back(w);
}

void InsEstimator::bump(std::map<std::string, int>& m, const char* key, int n) {
  for (int i = 0; i < reason_used_; ++i) {
    ReasonCount& r = reason_counts_[static_cast<size_t>(i)];
    if (r.map == &m && (r.key == key || std::strcmp(r.key, key) == 0)) {
      r.n += n;
      return;
    }
  }
  if (reason_used_ < static_cast<int>(reason_counts_.size())) {
    reason_counts_[static_cast<size_t>(reason_used_++)] = {&m, key, n};
    return;
  }
  m[key] += n;  // more distinct reasons than the table holds: the map (allocates once per reason)
}

int InsEstimator::counted(const std::map<std::string, int>& m, const char* key) const {
  int n = 0;
  for (int i = 0; i < reason_used_; ++i) {
    const ReasonCount& r = reason_counts_[static_cast<size_t>(i)];
    if (r.map == &m && std::strcmp(r.key, key) == 0) n += r.n;
  }
  const auto it = m.find(key);
  return n + (it == m.end() ? 0 : it->second);
}

UpdaterStats& InsEstimator::updater_stats(const char* updater) {
  key_.assign(updater);
  return updaters_[key_];
}

void InsEstimator::record(const char* updater, UpdateOutcome o, double nis, int dof) {
  UpdaterStats& s = updater_stats(updater);
  if (o == UpdateOutcome::Applied) {
    ++s.applied;
    s.add_nis(nis, dof);
  } else {
    bump(s.rejected, update_outcome_name(o));
  }
  if (listener_) listener_->on_update(nav_.t, updater, update_outcome_name(o), nis, dof);
}

void InsEstimator::record_skip(const char* updater, const char* why) {
  bump(updater_stats(updater).rejected, why);
  if (listener_) listener_->on_update(nav_.t, updater, why, 0.0, 0);
}

void InsEstimator::restart(const std::string& why) {
  aligned_ = false;
  heading_unknown_ = false;
  have_prev_ = false;
  ppp_started_ = false;
  have_doppler_t_ = false;  // the drift block went with the state: the next Doppler epoch starts it again
  state_.clear();
  pending_.clear();
  if (lidar_) lidar_->reset();
  history_size_ = 0;
  if (ppp_) ppp_ = std::make_unique<PppUpdater>(opt_.ppp, opt_.signals, *gnss_.precise, gnss_.antennas, gnss_.biases, *gnss_.header);
  ++epoch_failures_["filter restarted: " + why];
  warn(to_string(nav_.t) + ": filter restarted: " + why);
}

void InsEstimator::fold(const char* updater) {
  const StateBlock* b = state_.block({kBlockIns, 0});
  try {
    box_plus(nav_, state_.dx().segment(b->start, n_));
  } catch (const Error&) {
    state_.clear_dx();
    restart(std::string("non-finite correction from the ") + updater + " update");
    return;
  }
  if (ppp_ && ppp_started_) ppp_->fold(state_);
  if (lidar_) lidar_->fold(state_);
  if (doppler_) doppler_->fold(state_);  // (nothing without the drift block)
  state_.clear_dx();
  if (!state_.healthy()) {
    state_.symmetrize();
    if (!state_.healthy()) restart(std::string("covariance not finite and positive after the ") + updater + " update");
  }
}

InsEstimator::Pending& InsEstimator::free_slot(int kind) {
  if (pending_.size() == static_cast<size_t>(kPendingSlots)) {
    bump(input_rejections_, "measurement queue full (no IMU samples arriving)");
    pending_.erase(pending_.begin());
  }
  // The free slot whose buffer for this kind is the largest: sweeps (and epochs) keep going to the
  // same slots, whose memory has grown to them.
  const auto room = [kind](const Pending& p) {
    return kind == Pending::kLidar ? p.sweep.points.capacity() : kind == Pending::kGnss ? p.obs.signals.capacity() : 0;
  };
  int best = -1;
  for (int k = 0; k < kPendingSlots; ++k)
    if (std::find(pending_.begin(), pending_.end(), k) == pending_.end() &&
        (best < 0 || room(pending_slots_[static_cast<size_t>(k)]) > room(pending_slots_[static_cast<size_t>(best)])))
      best = k;
  // (best >= 0: at most kPendingSlots - 1 are queued here)
  Pending& p = pending_slots_[static_cast<size_t>(best)];
  p.kind = static_cast<Pending::Kind>(kind);
  return p;
}

void InsEstimator::queue(const Pending& p) {
  const int slot = static_cast<int>(&p - pending_slots_.data());
  // Keep the queue in time order (sources are merged by time; a late one goes to its place).
  auto it = std::upper_bound(pending_.begin(), pending_.end(), p.t,
                             [this](const GpsTime& t, int q) { return t < pending_slots_[static_cast<size_t>(q)].t; });
  pending_.insert(it, slot);
}

void InsEstimator::feed(const ImuRecord& raw) {
  if (!raw.dtheta_b.allFinite() || !raw.dv_b.allFinite() || !std::isfinite(raw.dt) || !(raw.dt > 0.0)) {
    bump(input_rejections_, "imu record with a non-finite value or interval");
    return;
  }
  if (have_last_imu_ && !(raw.t > last_imu_t_)) {
    bump(input_rejections_, "imu record not after the previous one");
    return;
  }
  const double gap = have_last_imu_ ? raw.t - last_imu_t_ : raw.dt;
  have_last_imu_ = true;
  last_imu_t_ = raw.t;
  if (gap > opt_.filter.max_imu_dt_s || raw.dt > opt_.filter.max_imu_dt_s) {
    bump(input_rejections_, "imu gap longer than filter.max_imu_dt_s (filter restarted)");
    window_->clear();
    short_window_->clear();
    if (aligned_) restart("IMU gap of " + std::to_string(gap) + " s");
    return;
  }
  if (gap > opt_.filter.max_imu_gap_s) bump(input_rejections_, "imu gap longer than filter.max_imu_gap_s (bridged)");
  window_->push(raw);
  short_window_->push(raw);
  if (!aligned_) return;
  // The record covers (nav_.t, raw.t]: its length is what the state needs (a skipped record before
  // it is bridged with this one's rates).
  ImuRecord rest = raw;
  const double span = raw.t - nav_.t;
  if (std::abs(span - raw.dt) > 1e-6) {
    const double k = span / raw.dt;
    rest.dtheta_b *= k;
    rest.dv_b *= k;
    rest.dt = span;
  }
  // Measurements inside this record, at their own time.
  while (!pending_.empty() && pending_slots_[static_cast<size_t>(pending_.front())].t <= raw.t) {
    // The slot stays untouched while it is applied (nothing is queued from apply).
    const Pending& m = pending_slots_[static_cast<size_t>(pending_.front())];
    if (m.t > nav_.t) {
      ImuRecord first, second;
      split_increment(rest, m.t, &first, &second);
      propagate(first);
      rest = second;
    }
    pending_.erase(pending_.begin());
    apply(m);
    if (!aligned_) return;  // restarted
  }
  propagate(rest);
  if (!aligned_) return;
  vehicle_updates(raw);
  if (aligned_) output(raw);
}

void InsEstimator::propagate(const ImuRecord& part) {
  if (!(part.dt > 0.0)) {
    nav_.t = part.t;
    return;
  }
  const ImuRecord c = compensate(part, nav_);
  const Eigen::Vector3d w = mean_rate(c), f = mean_specific_force(c);
  ins_transition(nav_, w, f, c.dt, opt_.ins, Phi_, Qd_);
  mechanize(nav_, have_prev_ ? prev_comp_ : c, c);
  state_.propagate_block({kBlockIns, 0}, Phi_, Qd_);
  prev_comp_ = c;
  have_prev_ = true;
  w_ib_b_ = w;
  if (!nav_.p_ecef.allFinite() || !nav_.v_ecef.allFinite() || !nav_.R_e_b.allFinite()) {
    restart("non-finite navigation state");
    return;
  }
  if (use_lidar_) push_pose_history();
}

void InsEstimator::apply(const Pending& m) {
  if (m.kind == Pending::kGnss) apply_gnss(m.obs);
  else if (m.kind == Pending::kLidar) apply_lidar(m.sweep);
  else apply_fix(m.fix);
}

void InsEstimator::feed(const ObsEpoch& ep) {
  if (opt_.mode == "lc_ins" || !spp_) {
    bump(input_rejections_, "GNSS observation epoch not used by this mode");
    return;
  }
  if (!aligned_) {
    const Eigen::Vector3d* prior = spp_sol_.valid ? &spp_sol_.p_ecef : nullptr;
    const Eigen::Vector3d p_prior = prior ? *prior : Eigen::Vector3d::Zero();
    spp_->solve_into(ep, prior ? &p_prior : nullptr, spp_sol_);
    if (!spp_sol_.valid) {
      bump(epoch_failures_, "alignment: no single-point solution");
      return;
    }
    std::optional<Eigen::Vector3d> v;
    double v_sigma = 0.0;
    if (const auto dv = solve_doppler_velocity(ep, *gnss_.broadcast, opt_.signals, spp_sol_.p_ecef, opt_.spp.systems, opt_.doppler)) {
      v = dv->v_ecef;
      v_sigma = std::sqrt(std::max(dv->cov_v_ecef.trace() / 3.0, 1e-6));
    }
    try_align(ep.time, spp_sol_.p_ecef, std::sqrt(std::max(spp_sol_.cov_ecef.trace() / 3.0, 1.0)), v, v_sigma);
    return;
  }
  if (opt_.mode == "ins_only" && !heading_unknown_) {
    bump(input_rejections_, "GNSS after the alignment (ins_only)");
    return;
  }
  if (ep.time < nav_.t - 1e-6) {
    bump(input_rejections_, "GNSS epoch older than the filter time");
    return;
  }
  if (std::abs(ep.time - nav_.t) <= 1e-6) {
    apply_gnss(ep);
    return;
  }
  Pending& p = free_slot(Pending::kGnss);  // (a kept slot: the copy reuses its buffers)
  p.t = ep.time;
  reserve_with_headroom(p.obs.sats, ep.sats.size());
  reserve_with_headroom(p.obs.signals, ep.signals.size());
  p.obs = ep;
  queue(p);
}

void InsEstimator::feed(const PositionFix& fix) {
  if (opt_.mode == "ppp_ins") {
    bump(input_rejections_, "position fix not used by this mode");
    return;
  }
  if (!fix.p_ecef.allFinite() || !fix.cov_ecef.allFinite() || !(fix.cov_ecef.diagonal().minCoeff() > 0.0) ||
      (fix.has_velocity && (!fix.v_ecef.allFinite() || !fix.cov_v_ecef.allFinite()))) {
    bump(input_rejections_, "position fix with a non-finite value or a non-positive variance");
    return;
  }
  if (!aligned_) {
    std::optional<Eigen::Vector3d> v;
    if (fix.has_velocity) v = fix.v_ecef;
    try_align(fix.t, fix.p_ecef, std::sqrt(fix.cov_ecef.trace() / 3.0),
              v, fix.has_velocity ? std::sqrt(std::max(fix.cov_v_ecef.trace() / 3.0, 1e-6)) : 0.0);
    return;
  }
  if (opt_.mode == "ins_only") {
    bump(input_rejections_, "position fix after the alignment (ins_only)");
    return;
  }
  if (fix.t < nav_.t - 1e-6) {
    bump(input_rejections_, "position fix older than the filter time");
    return;
  }
  if (std::abs(fix.t - nav_.t) <= 1e-6) {
    apply_fix(fix);
    return;
  }
  Pending& p = free_slot(Pending::kFix);
  p.t = fix.t;
  p.fix = fix;
  queue(p);
}

void InsEstimator::apply_fix(const PositionFix& fix) {
  if (heading_unknown_) {
    if (fix.has_velocity) {
      heading_from_velocity(fix.v_ecef, std::sqrt(std::max(fix.cov_v_ecef.trace() / 3.0, 1e-6)), fix.p_ecef, fix.cov_ecef, true);
    } else if (have_course_ref_ && fix.t - course_ref_t_ >= 0.5) {
      // Position-only fixes: the course from two fixes at least 0.5 s apart.
      const double dt = fix.t - course_ref_t_;
      const double sp = std::sqrt(fix.cov_ecef.trace() / 3.0);
      heading_from_velocity((fix.p_ecef - course_ref_p_) / dt, std::sqrt(2.0) * sp / dt, fix.p_ecef, fix.cov_ecef, false);
      have_course_ref_ = false;
    }
    if (heading_unknown_ && !fix.has_velocity && !have_course_ref_) {
      have_course_ref_ = true;
      course_ref_t_ = fix.t;
      course_ref_p_ = fix.p_ecef;
    }
  }
  if (heading_unknown_ && !at_rest_) {
    // Moving with an unknown heading: an update would bend tilt and biases to explain the drift of a
    // wrong heading; wait for the course.
    record_skip("position", "heading not yet known (moving)");
    publish_gnss_fix(fix.p_ecef, fix.cov_ecef, fix.has_velocity ? std::optional<Eigen::Vector3d>(fix.v_ecef) : std::nullopt, fix.num_sats);
    return;
  }
  double nis = 0.0;
  int dof = 0;
  const UpdateOutcome o = lc_.update(state_, nav_, n_, opt_.p_b_antenna_m, w_ib_b_, fix, &nis, &dof);
  record("position", o, nis, dof);
  if (o == UpdateOutcome::RejectedChiSquare && ++lc_rejected_in_a_row_ >= opt_.lc.max_rejections_before_reset) {
    // The fixes keep disagreeing with the prediction: the INS has drifted beyond its covariance (or the
    // fixes jumped). Position (and velocity) restart from the fix; attitude and biases are kept.
    std::optional<Eigen::Vector3d> v;
    if (fix.has_velocity) v = fix.v_ecef;
    const Eigen::Matrix3d cov_v = fix.has_velocity ? fix.cov_v_ecef : Eigen::Matrix3d::Identity();  // (1 m/s)^2 without one
    reset_from_gnss(fix.p_ecef, fix.cov_ecef, v, cov_v, std::nullopt, 0.0);
    bump(epoch_failures_, "position reset to the fix after lc.max_rejections_before_reset rejections");
    lc_rejected_in_a_row_ = 0;
    return;
  }
  if (o != UpdateOutcome::Applied) return;
  lc_rejected_in_a_row_ = 0;
  fold("position");
  if (!aligned_) return;
  last_aided_t_ = fix.t;
  ever_aided_ = true;
  aided_status_ = fix.status == SolutionStatus::None ? SolutionStatus::Single : fix.status;
  last_num_sats_ = fix.num_sats;
}

void InsEstimator::apply_gnss(const ObsEpoch& ep) {
  {
    const Eigen::Vector3d p_ant_prior = nav_.p_ecef + nav_.R_e_b * opt_.p_b_antenna_m;
    spp_->solve_into(ep, &p_ant_prior, spp_sol_);
  }
  const SppSolution* spp = spp_sol_.valid ? &spp_sol_ : nullptr;
  if (heading_unknown_ && spp) {
    const auto dv = solve_doppler_velocity(ep, *gnss_.broadcast, opt_.signals, spp->p_ecef, opt_.spp.systems, opt_.doppler);
    if (dv) heading_from_velocity(dv->v_ecef, std::sqrt(std::max(dv->cov_v_ecef.trace() / 3.0, 1e-6)), spp->p_ecef, spp->cov_ecef, true);
    if (heading_unknown_ && !at_rest_ && opt_.mode != "ins_only")
      publish_gnss_fix(spp->p_ecef, spp->cov_ecef, dv ? std::optional<Eigen::Vector3d>(dv->v_ecef) : std::nullopt, spp->num_used);
  }
  // The antenna point after a heading reset (which turns the attitude and moves the position).
  const Eigen::Vector3d l_e = nav_.R_e_b * opt_.p_b_antenna_m;
  const Eigen::Vector3d p_ant = nav_.p_ecef + l_e;
  if (!ppp_) return;  // ins_only / lio: GNSS for the heading of the alignment only
  if (heading_unknown_ && !at_rest_) {
    record_skip("ppp", "heading not yet known (moving)");
    return;
  }
  if (!ppp_started_) {
    if (!ppp_->start(state_, p_ant, spp_sol_)) {
      restart("no room in the state for the PPP parameters");
      return;
    }
    ppp_started_ = true;
  } else {
    const double dt = ep.time - last_gnss_t_;
    if (dt > 0.0) ppp_->time_update(state_, dt, spp);
  }
  last_gnss_t_ = ep.time;
  AntennaPoint ant;
  ant.p_marker_ecef = p_ant;
  ant.R_e_b = &nav_.R_e_b;
  ant.block = {kBlockIns, 0};
  ant.pos_offset = ins_idx::kPos;
  ant.att_offset = ins_idx::kAtt;
  ant.lever_ecef = l_e;
  const PppEpochResult r = ppp_->update(state_, ep, ant, spp);
  fold("ppp");
  if (!aligned_) return;
  if (doppler_) {
    apply_doppler(ep);
    if (!aligned_) return;
  }
  const int used = r.code_used + r.phase_used;
  if (used == 0) {
    bump(epoch_failures_, "no usable GNSS observation (INS only)");
    record_skip("ppp", "no usable observation");
    return;
  }
  record("ppp", UpdateOutcome::Applied, r.nis, std::max(1, r.applied - r.systems));
  last_aided_t_ = ep.time;
  ever_aided_ = true;
  aided_status_ = SolutionStatus::Ppp;
  last_num_sats_ = r.phase_used;
  ++gnss_solutions_;
  for (int k = 0; k < kNumGnssSystems; ++k)
    if (r.phase_used_per_system[static_cast<size_t>(k)] > 0)
      sat_sum_[std::string(1, system_letter(static_cast<GnssSystem>(k)))] += r.phase_used_per_system[static_cast<size_t>(k)];
}

void InsEstimator::apply_doppler(const ObsEpoch& ep) {
  const double dt = have_doppler_t_ ? ep.time - last_doppler_t_ : std::nan("");
  have_doppler_t_ = true;
  last_doppler_t_ = ep.time;
  const DopplerEpochResult r =
      doppler_->update(state_, nav_, n_, opt_.p_b_antenna_m, w_ib_b_, ep, *gnss_.broadcast, opt_.signals, dt);
  if (r.outcome == UpdateOutcome::Applied) {
    record("doppler", r.outcome, r.nis, r.dof);
    fold("doppler");
  } else if (r.outcome == UpdateOutcome::RejectedChiSquare) {
    record("doppler", r.outcome, r.nis, r.dof);  // the epoch (most rows failed): the state as before
  } else if (r.outcome == UpdateOutcome::RejectedMissingBlock) {
    record("doppler", r.outcome, 0.0, 0);
  } else {
    record_skip("doppler", "no usable Doppler");
  }
}

void InsEstimator::vehicle_updates(const ImuRecord& raw) {
  const double t = raw.t.to_double();
  const ImuWindowStats w = window_->stats();
  // At rest: the IMU window is quiet, the filter's speed small, and the window's mean specific force,
  // turned into ECEF with the current attitude, is gravity (a smooth stop, quiet for the IMU, still
  // decelerates: without this a simulated stop got zero-velocity updates at 0.1-0.3 m/s).
  bool rest = window_->full() && is_stationary(w, opt_.ins) && nav_.v_ecef.norm() < opt_.vehicle.zupt_max_speed_m_s;
  if (rest) {
    // Over the short window, so that the start of a smooth pull-away ends the updates at once.
    const ImuWindowStats ws = short_window_->stats();
    // Horizontal part only: the vertical specific force carries the accelerometer's z bias and scale
    // error (an unknown 14 mg on the rtklibexplorer drive), a pull-away is horizontal.
    const Eigen::Vector3d f_b = (ws.mean_f_b - nav_.b_a).cwiseQuotient(Eigen::Vector3d::Ones() + nav_.s_a);
    rest = horizontal_acceleration(nav_.R_e_b, f_b, nav_.p_ecef) < opt_.vehicle.zupt_max_accel_m_s2;
  }
  at_rest_ = rest;
  if (rest && heading_unknown_) {
    have_rest_anchor_ = true;
    rest_anchor_p_ = nav_.p_ecef;
  }
  double nis = 0.0;
  if (rest && opt_.vehicle.zupt) {
    if (t < next_zupt_t_) return;
    next_zupt_t_ = t + opt_.vehicle.zupt_interval_s;
    UpdateOutcome o = vehicle_.zupt(state_, nav_, n_, &nis);
    record("zupt", o, nis, 3);
    if (o == UpdateOutcome::Applied) fold("zupt");
    // The window's mean rate against the bias plus the Earth rate, once per window (the means of
    // overlapping windows are not independent).
    if (!aligned_ || !opt_.vehicle.zaru || t < next_zaru_t_) return;
    next_zaru_t_ = t + opt_.filter.align_window_s;
    o = vehicle_.zaru(state_, nav_, n_, w.mean_w_ib_b, &nis);
    record("zaru", o, nis, 3);
    if (o == UpdateOutcome::Applied) fold("zaru");
    return;
  }
  if (!opt_.vehicle.nhc || heading_unknown_ || t < next_nhc_t_) return;
  const Eigen::Vector3d v_b = nav_.R_e_b.transpose() * nav_.v_ecef;
  if (v_b.x() < opt_.vehicle.nhc_min_speed_m_s) return;  // forward motion only (a reversing car: skipped)
  next_nhc_t_ = t + opt_.vehicle.nhc_interval_s;
  const UpdateOutcome o = vehicle_.nhc(state_, nav_, n_, &nis);
  record("nhc", o, nis, 2);
  if (o == UpdateOutcome::Applied) fold("nhc");
}

void InsEstimator::finish() {
  if (!pending_.empty()) bump(input_rejections_, "measurement after the last IMU sample", static_cast<int>(pending_.size()));
  pending_.clear();
}

EstimatorStats InsEstimator::stats() const {
  EstimatorStats s;
  s.updaters = updaters_;
  s.input_rejections = input_rejections_;
  for (const auto& kv : ignored_) s.input_rejections[kv.first] += kv.second;
  s.epoch_failures = epoch_failures_;
  s.rejections = rejections_;
  for (int i = 0; i < reason_used_; ++i) {  // the counts of bump()
    const ReasonCount& r = reason_counts_[static_cast<size_t>(i)];
    if (r.map == &input_rejections_ || r.map == &ignored_) s.input_rejections[r.key] += r.n;
    else if (r.map == &epoch_failures_) s.epoch_failures[r.key] += r.n;
    else if (r.map == &rejections_) s.rejections[r.key] += r.n;
    else
      for (const auto& kv : updaters_)
        if (r.map == &kv.second.rejected) s.updaters[kv.first].rejected[r.key] += r.n;
  }
  if (ppp_)
    for (const auto& kv : ppp_->rejections()) s.rejections[kv.first] += kv.second;
  if (doppler_)
    for (const auto& kv : doppler_->rejections()) s.rejections[kv.first] += kv.second;
  s.solutions = solutions_;
  for (const auto& kv : sat_sum_) s.mean_sats_per_system[kv.first] = gnss_solutions_ ? kv.second / gnss_solutions_ : 0.0;
  s.warnings = warnings_;
  if (frame_count_ > 0) {
    s.timing_ms["lidar_frame_mean_ms"] = frame_ms_sum_ / frame_count_;
    const int want = static_cast<int>(std::ceil(0.99 * frame_count_));
    int acc = 0;
    for (size_t b = 0; b < frame_ms_hist_.size(); ++b)
      if ((acc += frame_ms_hist_[b]) >= want) {
        s.timing_ms["lidar_frame_p99_ms"] = 0.1 * static_cast<double>(b + 1);  // upper edge of the bin
        break;
      }
    s.timing_ms["lidar_frames"] = frame_count_;
    const char* stage[3] = {"lidar_prepare_mean_ms", "lidar_features_mean_ms", "lidar_match_update_mean_ms"};
    for (int k = 0; k < 3; ++k)
      if (stage_count_[k] > 0) s.timing_ms[stage[k]] = stage_ms_sum_[k] / stage_count_[k];
  }
  if (ppp_) s.warnings.insert(s.warnings.end(), ppp_->warnings().begin(), ppp_->warnings().end());
  return s;
}

}  // namespace gilnav
