// InsEstimator's LiDAR part (modes gil, lio): sweep intake, de-skew with the INS poses, features, the
// clone window update (LidarUpdater).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include "gilnav/core/buffers.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/filter/ins_estimator.hpp"
#include "ins_pending.hpp"

namespace gilnav {

void InsEstimator::push_pose_history() {
  PoseSample& s = history_[history_next_];
  s.t = nav_.t;
  s.R_e_b = nav_.R_e_b;
  s.p_ecef = nav_.p_ecef;
  history_next_ = (history_next_ + 1) % history_.size();
  history_size_ = std::min(history_size_ + 1, history_.size());
}

void InsEstimator::feed(const LidarSweep& sweep) {
  if (!use_lidar_) {
    bump(ignored_, "lidar sweep not used by this mode");
    return;
  }
  if (sweep.points.empty()) {
    bump(input_rejections_, "lidar sweep empty");
    record_skip("lidar", "empty sweep");
    return;
  }
  if (!std::isfinite(sweep.duration_s) || !(sweep.duration_s > 0.0) || sweep.duration_s > 1.0) {
    bump(input_rejections_, "lidar sweep with a bad duration");
    return;
  }
  const GpsTime t = sweep.t_end();
  if (have_lidar_t_ && !(t > last_lidar_t_)) {
    bump(input_rejections_, "lidar sweep not after the previous one");
    return;
  }
  if (!aligned_) {
    bump(input_rejections_, "lidar sweep before the alignment");
    return;
  }
  if (t < nav_.t - 1e-6) {
    bump(input_rejections_, "lidar sweep older than the filter time");
    return;
  }
  have_lidar_t_ = true;
  last_lidar_t_ = t;
  if (std::abs(t - nav_.t) <= 1e-6) {
    apply_lidar(sweep);
    return;
  }
  Pending& p = free_slot(Pending::kLidar);  // (a kept slot: the copy reuses its buffers)
  p.t = t;
  reserve_with_headroom(p.sweep.points, sweep.points.size());
  p.sweep = sweep;
  queue(p);
}

bool InsEstimator::sweep_motion(const LidarSweep& sweep) {
  motion_.clear();
  if (history_size_ < 2) return false;
  const GpsTime t0 = sweep.t_start, t_ref = sweep.t_end();
  // The samples from the last one at or before t0 up to t_ref, oldest first.
  const size_t n = history_.size();
  const size_t oldest = (history_next_ + n - history_size_) % n;
  size_t first = n;  // index into the ring of the first sample to use
  for (size_t k = 0; k < history_size_; ++k) {
    const size_t i = (oldest + k) % n;
    if (history_[i].t <= t0 + 1e-9) first = k;
  }
  if (first == n) return false;  // the history starts inside the sweep: no IMU around it
  const Eigen::Matrix3d R_b_l = opt_.T_b_l.R_b_l;
  const Eigen::Vector3d p_b_l = opt_.T_b_l.p_b_l;
  const Eigen::Matrix3d R_ref_T = nav_.R_e_b.transpose();  // nav_ is at t_ref
  double last_t = -1e9;
  for (size_t k = first; k < history_size_; ++k) {
    const PoseSample& s = history_[(oldest + k) % n];
    if (s.t >= t_ref - 1e-9) break;  // the reference pose is appended below
    const double ts = s.t - t0;
    if (ts - last_t > std::max(4.0 * opt_.filter.max_imu_gap_s, 0.05) && last_t > -1e8) return false;  // a gap inside the sweep
    last_t = ts;
    // T_ref_l(t) = T_b_l^-1 T_e_b(ref)^-1 T_e_b(t) T_b_l.
    motion_.t_s.push_back(ts);
    motion_.R_ref_l.push_back(R_b_l.transpose() * R_ref_T * s.R_e_b * R_b_l);
    motion_.p_ref_l.push_back(R_b_l.transpose() * (R_ref_T * (s.R_e_b * p_b_l + (s.p_ecef - nav_.p_ecef)) - p_b_l));
  }
  // The reference pose itself (nav_ at t_ref) ends the motion.
  motion_.t_s.push_back(t_ref - t0);
  motion_.R_ref_l.push_back(Eigen::Matrix3d::Identity());
  motion_.p_ref_l.push_back(Eigen::Vector3d::Zero());
  return motion_.t_s.size() >= 2 && (t_ref - t0) - last_t <= std::max(4.0 * opt_.filter.max_imu_gap_s, 0.05);
}

void InsEstimator::apply_lidar(const LidarSweep& sweep) {
  const auto t_begin = std::chrono::steady_clock::now();
  struct Timer {  // counts the frame's time on every way out
    InsEstimator& e;
    std::chrono::steady_clock::time_point t0;
    ~Timer() {
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      e.frame_ms_sum_ += ms;
      ++e.frame_count_;
      ++e.frame_ms_hist_[static_cast<size_t>(std::min(1000.0, std::floor(ms * 10.0)))];
    }
  } timer{*this, t_begin};
  auto stage_done = [this, last = t_begin](int k) mutable {
    const auto now = std::chrono::steady_clock::now();
    stage_ms_sum_[k] += std::chrono::duration<double, std::milli>(now - last).count();
    ++stage_count_[k];
    last = now;
  };
  if (heading_unknown_) {
    record_skip("lidar", "heading not yet known");
    return;
  }
  // The finite points into the work sweep (its buffer keeps its capacity), de-skewed there.
  LidarSweep& work = work_sweep_;
  work.points.clear();
  int bad = 0;
  for (const PointXYZIRT& p : sweep.points) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.time)) work.points.push_back(p);
    else ++bad;
  }
  if (bad > 0) bump(input_rejections_, "lidar points with a non-finite value (dropped)", bad);
  if (work.points.empty()) {
    record_skip("lidar", "no finite point");
    return;
  }
  work.t_start = sweep.t_start;
  work.has_time = sweep.has_time;
  work.has_ring = sweep.has_ring;
  const int rings = complete_ring_and_time(work, opt_.lidar_geometry);
  work.duration_s = sweep.duration_s;  // the reference time stays the announced sweep end
  if (!sweep_motion(work)) {
    record_skip("lidar", "no IMU poses around the sweep");
    return;
  }
  deskew(work.points, motion_);
  stage_done(0);
  extract_features(work.points, rings, opt_.features, &features_);
  stage_done(1);
  if (static_cast<int>(features_.edges.size() + features_.planes.size()) < opt_.min_features) {
    record_skip("lidar", "featureless sweep");
    return;
  }
  const LidarFrameResult r = lidar_->process(state_, nav_.t, nav_.R_e_b, nav_.p_ecef, ins_idx::kAtt, ins_idx::kPos, features_);
  stage_done(2);
  if (r.outliers > 0) bump(rejections_, "lidar correspondences beyond the robust spread (moving objects, wrong matches)", r.outliers);
  if (r.gated > 0) bump(rejections_, "lidar correspondences outside the chi-square gate", r.gated);
  if (r.degenerate_pairs > 0) bump(epoch_failures_, "lidar frame degenerate (only the constrained directions updated)");
  switch (r.outcome) {
    case LidarFrameResult::Outcome::Applied:
      record("lidar", UpdateOutcome::Applied, r.nis, r.rows);
      fold("lidar");
      break;
    case LidarFrameResult::Outcome::Rejected:
      record("lidar", r.update, r.nis, r.rows);
      break;
    case LidarFrameResult::Outcome::FirstFrame:
    case LidarFrameResult::Outcome::Disabled:
      break;
    default:
      record_skip("lidar", lidar_outcome_name(r.outcome));
      break;
  }
}

}  // namespace gilnav
