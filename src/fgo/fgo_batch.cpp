// fgo_ds stage 2 (GLIO-DS): one batch over every keyframe with the stage-1 factors (the marginalisation
// priors left out: the batch has the factors they summarised), scan-to-multiscan factors (each LiDAR
// keyframe's features against the merged features of its neighbouring LiDAR keyframes, the map held in
// the frame of the previous LiDAR keyframe), and rounds of outlier exclusion (GNSS factors and LiDAR
// correspondences beyond fgo.batch.outlier_sigmas removed, then solved again), within an iteration and
// a time budget. The keyframe states are then published at the IMU rate (each keyframe carried to the
// next by mechanizing the records its preintegration kept).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_set>

#include <ceres/problem.h>
#include <ceres/solver.h>

#include "fgo_impl.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/ins/mechanization.hpp"

namespace gilnav {

using fgo::FactorKind;
using fgo::FactorRec;
using fgo::Keyframe;

void FgoEstimator::Impl::batch_stage() {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Keyframe*> kfs;
  for (auto& k : graph->archived_keyframes()) kfs.push_back(k.get());
  for (auto& k : graph->keyframes()) kfs.push_back(k.get());
  batch_keyframes = static_cast<int>(kfs.size());
  if (kfs.empty()) return;
  std::vector<FactorRec*> factors;
  for (auto& f : graph->archived_factors())
    if (f->kind != FactorKind::Marginal && !f->excluded) factors.push_back(f.get());
  for (auto& f : graph->factors())
    if (f->kind != FactorKind::Marginal && !f->excluded) factors.push_back(f.get());

  // Scan-to-multiscan factors.
  std::vector<std::unique_ptr<ceres::CostFunction>> multiscan;
  std::vector<std::pair<double*, double*>> multiscan_blocks;
  std::vector<Keyframe*> lidar;
  for (Keyframe* k : kfs)
    if (k->lidar) lidar.push_back(k);
  const LidarUpdateOptions& u = ins.lidar_update;
  const int m = opt.multiscan_neighbours;
  if (opt.lidar_factors && m > 0 && lidar.size() >= 3) {
    FeatureFrame map;
    FeatureCloud merged;
    for (size_t k = 1; k < lidar.size(); ++k) {
      Keyframe* c = lidar[k - 1];  // the map's frame
      Pose3d pc;
      pc.R = fgo::pose_rotation(c->pose);
      pc.p = fgo::pose_position(c->pose);
      merged.clear();
      const size_t lo = k >= static_cast<size_t>(m) + 1 ? k - static_cast<size_t>(m) - 1 : 0;
      const size_t hi = std::min(lidar.size() - 1, k + static_cast<size_t>(m));
      for (size_t n = lo; n <= hi; ++n) {
        if (n == k) continue;
        Pose3d pn;
        pn.R = fgo::pose_rotation(lidar[n]->pose);
        pn.p = fgo::pose_position(lidar[n]->pose);
        for (const Eigen::Vector3d& x : lidar[n]->sparse.planes) merged.planes.push_back(point_in_frame(pc, pn, ins.T_b_l, x));
        for (const Eigen::Vector3d& x : lidar[n]->sparse.edges) merged.edges.push_back(point_in_frame(pc, pn, ins.T_b_l, x));
      }
      map.build(merged);
      Pose3d pk;
      pk.R = fgo::pose_rotation(lidar[k]->pose);
      pk.p = fgo::pose_position(lidar[k]->pose);
      std::vector<fgo::LidarCorrespondence> corr;
      if (u.use_planes)
        for (const Eigen::Vector3d& x : lidar[k]->sparse.planes) {
          fgo::LidarCorrespondence cr;
          cr.x_l = x;
          if (map.match_plane(point_in_frame(pc, pk, ins.T_b_l, x), u.match, &cr.plane)) corr.push_back(cr);
        }
      if (u.use_lines)
        for (const Eigen::Vector3d& x : lidar[k]->sparse.edges) {
          fgo::LidarCorrespondence cr;
          cr.x_l = x;
          cr.is_line = true;
          if (map.match_line(point_in_frame(pc, pk, ins.T_b_l, x), u.match, &cr.line)) corr.push_back(cr);
        }
      fgo::keep_evenly(&corr, opt.lidar_max_correspondences);
      if (static_cast<int>(corr.size()) < u.min_correspondences) continue;
      auto f = std::make_unique<fgo::LidarPairFactor>(std::move(corr), ins.T_b_l, u.sigma_line_m, u.sigma_plane_m, opt.lidar_loss_sigmas);
      if (f->compress(c->pose, lidar[k]->pose, u.degeneracy_length_m, u.degeneracy_sigma_m, u.degeneracy_ratio) == 0) continue;
      multiscan.push_back(std::move(f));
      multiscan_blocks.push_back({c->pose, lidar[k]->pose});
    }
  }

  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.enable_fast_removal = true;
  ceres::Problem problem(po);
  fgo::PoseManifold manifold;
  for (Keyframe* k : kfs) {
    problem.AddParameterBlock(k->pose, fgo::kPoseAmbient, &manifold);
    problem.AddParameterBlock(k->sb, fgo::kSpeedBias);
  }
  std::vector<ceres::ResidualBlockId> ids(factors.size());
  for (size_t i = 0; i < factors.size(); ++i) ids[i] = problem.AddResidualBlock(factors[i]->cost.get(), factors[i]->loss.get(), factors[i]->blocks);
  std::vector<fgo::LidarPairFactor*> lidar_costs;
  for (FactorRec* f : factors)
    if (f->kind == FactorKind::Lidar) lidar_costs.push_back(static_cast<fgo::LidarPairFactor*>(f->cost.get()));
  std::vector<std::vector<double*>> lidar_blocks;
  for (FactorRec* f : factors)
    if (f->kind == FactorKind::Lidar) lidar_blocks.push_back(f->blocks);
  for (size_t i = 0; i < multiscan.size(); ++i) {
    problem.AddResidualBlock(multiscan[i].get(), nullptr, multiscan_blocks[i].first, multiscan_blocks[i].second);
    lidar_costs.push_back(static_cast<fgo::LidarPairFactor*>(multiscan[i].get()));
    lidar_blocks.push_back({multiscan_blocks[i].first, multiscan_blocks[i].second});
  }

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.num_threads = 1;
  // The step test is relative to |x|, which ECEF positions (6.4e6 m) dominate: the default 1e-8 would stop
  // at steps of decimetres. Convergence is judged by the cost and the gradient instead.
  so.parameter_tolerance = 1e-18;
  so.function_tolerance = 1e-10;
  so.logging_type = ceres::SILENT;
  so.max_num_iterations = opt.batch_max_iterations;
  int excluded_gnss = 0, excluded_lidar = 0;
  for (int round = 0; round <= opt.batch_outlier_rounds; ++round) {
    const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (spent >= opt.batch_max_time_s) {
      count(epoch_failures, "fgo_ds batch stopped at its time budget");
      break;
    }
    so.max_solver_time_in_seconds = opt.batch_max_time_s - spent;
    ceres::Solver::Summary s;
    ceres::Solve(so, &problem, &s);
    if (s.termination_type == ceres::NO_CONVERGENCE) count(epoch_failures, "fgo_ds batch round not converged in its budget");
    if (s.termination_type == ceres::FAILURE) count(epoch_failures, "fgo_ds batch round failed");
    if (round == opt.batch_outlier_rounds) break;
    // Outliers beyond the threshold out, then solved again.
    int removed = 0;
    for (size_t i = 0; i < factors.size(); ++i) {
      FactorRec* f = factors[i];
      if (f->kind != FactorKind::Ppp || f->excluded) continue;
      const auto* pf = static_cast<const fgo::PppFactor*>(f->cost.get());
      const double* b[4] = {f->blocks[0], f->blocks[1], f->blocks[2], f->blocks[3]};
      double rc = 0.0, rp = 0.0;
      if (!pf->raw_residuals(b, &rc, &rp)) continue;
      if (std::abs(rc) / pf->sigma_code() > opt.batch_outlier_sigmas || std::abs(rp) / pf->sigma_phase() > opt.batch_outlier_sigmas) {
        problem.RemoveResidualBlock(ids[i]);
        f->excluded = true;
        ++removed;
        ++excluded_gnss;
      }
    }
    for (size_t i = 0; i < lidar_costs.size(); ++i) {
      const double* b[2] = {lidar_blocks[i][0], lidar_blocks[i][1]};
      for (int c = 0; c < lidar_costs[i]->size(); ++c)
        if (lidar_costs[i]->active(static_cast<size_t>(c)) &&
            lidar_costs[i]->normalized_residual(static_cast<size_t>(c), b) > opt.batch_outlier_sigmas) {
          lidar_costs[i]->set_active(static_cast<size_t>(c), false);
          ++removed;
          ++excluded_lidar;
        }
    }
    if (removed == 0) break;
  }
  if (excluded_gnss) count(rejections, "fgo_ds batch: gnss factors beyond the outlier threshold", excluded_gnss);
  if (excluded_lidar) count(rejections, "fgo_ds batch: lidar correspondences beyond the outlier threshold", excluded_lidar);
  batch_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  publish_keyframes_dense(kfs);
}

void FgoEstimator::Impl::publish_keyframes_dense(const std::vector<Keyframe*>& kfs) {
  GpsTime last_gnss;
  bool have = false;
  for (size_t k = 0; k < kfs.size(); ++k) {
    Keyframe& kf = *kfs[k];
    if (kf.gnss) {
      last_gnss = kf.t;
      have = true;
    }
    NavState s = kf.nav();
    emit(s, kf.num_sats, have && kf.t - last_gnss <= ins.filter.status_hold_s);
    if (k + 1 >= kfs.size() || !kfs[k + 1]->pre) continue;
    const auto& recs = kfs[k + 1]->pre->records();
    ImuRecord prev;
    bool first = true;
    for (const ImuRecord& raw : recs) {
      const ImuRecord c = compensate(raw, s);
      try {
        mechanize(s, first ? c : prev, c);
      } catch (const Error&) {
        break;
      }
      prev = c;
      first = false;
      if (s.t < kfs[k + 1]->t - 1e-6) emit(s, kf.num_sats, have && s.t - last_gnss <= ins.filter.status_hold_s);
    }
  }
}

}  // namespace gilnav
