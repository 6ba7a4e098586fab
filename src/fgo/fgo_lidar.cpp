// FgoEstimator's LiDAR keyframes: the sweep de-skewed with the predicted poses inside it, its features,
// and point-to-plane / point-to-line factors against the previous LiDAR keyframes of the window,
// correspondences found and screened as the EKF's LiDAR updater does (lidar.update.*, lidar.match.*).
#include <algorithm>
#include <chrono>
#include <cmath>

#include "fgo_impl.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/ins/mechanization.hpp"

namespace gilnav {

using fgo::FactorKind;
using fgo::Keyframe;

// The sensor's motion inside the sweep, mechanized from the keyframe at or before its start through the
// records the preintegrations kept (the current estimate, self-consistent: a pose history recorded before
// the window's last solve would put that solve's correction into the de-skew).
bool FgoEstimator::Impl::sweep_motion(const LidarSweep& sweep) {
  motion.clear();
  const GpsTime t0 = sweep.t_start, t_ref = sweep.t_end();
  auto& kfs = graph->keyframes();
  int k0 = -1;
  for (int k = 0; k < static_cast<int>(kfs.size()); ++k)
    if (kfs[static_cast<size_t>(k)]->t <= t0 + 1e-6) k0 = k;
  if (k0 < 0) return false;
  NavState s = kfs[static_cast<size_t>(k0)]->nav();
  history.clear();
  history.push_back({s.t, s.R_e_b, s.p_ecef});
  ImuRecord prev;
  bool first = true;
  auto run = [&](const ImuPreintegration& p) {
    for (const ImuRecord& raw : p.records()) {
      const ImuRecord c = compensate(raw, s);
      try {
        mechanize(s, first ? c : prev, c);
      } catch (const Error&) {
        return false;
      }
      prev = c;
      first = false;
      history.push_back({s.t, s.R_e_b, s.p_ecef});
    }
    return true;
  };
  for (size_t k = static_cast<size_t>(k0) + 1; k < kfs.size(); ++k)
    if (kfs[k]->pre && !run(*kfs[k]->pre)) return false;
  if (!run(*pre)) return false;
  if (std::abs(s.t - t_ref) > 1e-6) return false;
  const Eigen::Matrix3d& R_b_l = ins.T_b_l.R_b_l;
  const Eigen::Vector3d& p_b_l = ins.T_b_l.p_b_l;
  const Eigen::Matrix3d R_ref_T = s.R_e_b.transpose();
  size_t firsti = 0;
  for (size_t k = 0; k < history.size(); ++k)
    if (history[k].t <= t0 + 1e-9) firsti = k;
  for (size_t k = firsti; k < history.size(); ++k) {
    const PoseSample& h = history[k];
    if (h.t >= t_ref - 1e-9) break;
    motion.t_s.push_back(h.t - t0);
    motion.R_ref_l.push_back(R_b_l.transpose() * R_ref_T * h.R * R_b_l);
    motion.p_ref_l.push_back(R_b_l.transpose() * (R_ref_T * (h.R * p_b_l + (h.p - s.p_ecef)) - p_b_l));
  }
  motion.t_s.push_back(t_ref - t0);
  motion.R_ref_l.push_back(Eigen::Matrix3d::Identity());
  motion.p_ref_l.push_back(Eigen::Vector3d::Zero());
  return motion.t_s.size() >= 2;
}

void FgoEstimator::Impl::lidar_keyframe(const LidarSweep& sweep) {
  struct Timer {  // the whole keyframe, on every way out
    TimeHistogram& h;
    std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
    ~Timer() { h.add(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count()); }
  } timer{lidar_time};
  have_lidar_t = true;
  last_lidar_t = sweep.t_end();
  work.points.clear();
  int bad = 0;
  for (const PointXYZIRT& p : sweep.points) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.time)) work.points.push_back(p);
    else ++bad;
  }
  if (bad > 0) count(input_rejections, "lidar points with a non-finite value (dropped)", bad);
  if (work.points.empty()) {
    count(epoch_failures, "lidar sweep without a finite point");
    return;
  }
  work.t_start = sweep.t_start;
  work.has_time = sweep.has_time;
  work.has_ring = sweep.has_ring;
  const int rings = complete_ring_and_time(work, ins.lidar_geometry);
  work.duration_s = sweep.duration_s;
  if (!sweep_motion(work)) {
    count(epoch_failures, "lidar sweep without predicted poses around it (skipped)");
    return;
  }
  deskew(work.points, motion);
  extract_features(work.points, rings, ins.features, &features);
  if (static_cast<int>(features.edges.size() + features.planes.size()) < ins.min_features) {
    count(epoch_failures, "lidar sweep featureless (no keyframe)");
    return;
  }
  Keyframe& kf = keyframe_now();
  kf.lidar = true;
  kf.frame = std::make_unique<FeatureFrame>();
  kf.frame->build(features);
  kf.sparse.edges = features.edges;
  kf.sparse.planes = features.planes;
  const LidarUpdateOptions& u = ins.lidar_update;
  Pose3d pj;
  pj.R = fgo::pose_rotation(kf.pose);
  pj.p = fgo::pose_position(kf.pose);
  int pairs = 0;
  auto& kfs = graph->keyframes();
  for (auto it = kfs.rbegin(); it != kfs.rend() && pairs < opt.lidar_pairs; ++it) {
    Keyframe& ki = **it;
    if (&ki == &kf || !ki.lidar || !ki.frame) continue;
    ++pairs;
    Pose3d pi;
    pi.R = fgo::pose_rotation(ki.pose);
    pi.p = fgo::pose_position(ki.pose);
    std::vector<fgo::LidarCorrespondence> corr;
    std::vector<double> res;
    if (u.use_planes)
      for (const Eigen::Vector3d& x : features.planes) {
        fgo::LidarCorrespondence c;
        c.x_l = x;
        const Eigen::Vector3d q = point_in_frame(pi, pj, ins.T_b_l, x);
        if (!ki.frame->match_plane(q, u.match, &c.plane)) continue;
        res.push_back(std::abs(c.plane.n.dot(q - c.plane.a)) / u.sigma_plane_m);
        corr.push_back(c);
      }
    if (u.use_lines)
      for (const Eigen::Vector3d& x : features.edges) {
        fgo::LidarCorrespondence c;
        c.x_l = x;
        c.is_line = true;
        const Eigen::Vector3d q = point_in_frame(pi, pj, ins.T_b_l, x);
        if (!ki.frame->match_line(q, u.match, &c.line)) continue;
        res.push_back((line_normals(c.line.u).transpose() * (q - c.line.a)).norm() / u.sigma_line_m);
        corr.push_back(c);
      }
    // Outliers beyond robust_k robust spreads (moving objects, wrong matches), as the LiDAR updater.
    if (u.robust_k > 0.0 && corr.size() >= 5) {
      std::vector<double> tmp = res;
      std::nth_element(tmp.begin(), tmp.begin() + static_cast<long>(tmp.size() / 2), tmp.end());
      const double spread = std::max(1.4826 * tmp[tmp.size() / 2], 1e-3);
      std::vector<fgo::LidarCorrespondence> kept;
      kept.reserve(corr.size());
      int out = 0;
      for (size_t i = 0; i < corr.size(); ++i) {
        if (res[i] > u.robust_k * spread) ++out;
        else kept.push_back(corr[i]);
      }
      if (out > 0) count(rejections, "lidar correspondences beyond the robust spread (moving objects, wrong matches)", out);
      corr.swap(kept);
    }
    fgo::keep_evenly(&corr, opt.lidar_max_correspondences);
    if (static_cast<int>(corr.size()) < u.min_correspondences) {
      count(epoch_failures, "lidar pair with too few correspondences");
      continue;
    }
    auto f = std::make_unique<fgo::LidarPairFactor>(std::move(corr), ins.T_b_l, u.sigma_line_m, u.sigma_plane_m, opt.lidar_loss_sigmas);
    const int kept = f->compress(ki.pose, kf.pose, u.degeneracy_length_m, u.degeneracy_sigma_m, u.degeneracy_ratio);
    if (kept < 6) count(epoch_failures, "lidar pair degenerate (only the constrained directions used)");
    if (kept == 0) continue;
    graph->add_factor(FactorKind::Lidar, std::move(f), nullptr, {ki.pose, kf.pose}, kf.id);
    ++updaters["lidar"].applied;
  }
  after_keyframe(kf);
}

}  // namespace gilnav
