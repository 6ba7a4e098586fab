// Point-to-plane scan registration (see scan_registration.hpp).
#include "gilnav/lidar/scan_registration.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "gilnav/core/rotation.hpp"
#include "gilnav/lidar/feature_residuals.hpp"
#include "gilnav/lidar/kd_tree.hpp"

namespace gilnav {

std::vector<Eigen::Vector3d> voxel_downsample(const std::vector<PointXYZIRT>& points, double voxel_m, double min_range_m,
                                              double max_range_m) {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  keyed.reserve(points.size());
  const double inv = 1.0 / voxel_m, rmin2 = min_range_m * min_range_m, rmax2 = max_range_m * max_range_m;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    const double r2 = double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z;
    if (!(r2 >= rmin2 && r2 <= rmax2)) continue;
    // 21 bits per axis around the origin: +-1e6 voxels.
    const auto cell = [&](float v) { return static_cast<std::uint64_t>(std::floor(v * inv) + (1 << 20)) & 0x1fffff; };
    keyed.emplace_back((cell(p.x) << 42) | (cell(p.y) << 21) | cell(p.z), static_cast<std::uint32_t>(i));
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<Eigen::Vector3d> out;
  for (std::size_t b = 0; b < keyed.size();) {
    std::size_t e = b;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    while (e < keyed.size() && keyed[e].first == keyed[b].first) {
      const auto& p = points[keyed[e].second];
      sum += Eigen::Vector3d(p.x, p.y, p.z);
      ++e;
    }
    out.push_back(sum / double(e - b));
    b = e;
  }
  return out;
}

namespace {

struct Stage {
  double max_distance_m;  // correspondence search radius
  double cauchy_m;        // robust scale
  int max_iterations;
};

}  // namespace

RegistrationResult register_scans(const std::vector<PointXYZIRT>& source, const std::vector<PointXYZIRT>& target,
                                  const Eigen::Matrix4d& init, const RegistrationOptions& opt) {
  RegistrationResult res;
  res.T_target_source = init;
  const auto src = voxel_downsample(source, opt.source_voxel_m, opt.min_range_m, opt.max_range_m);
  const auto tgt = voxel_downsample(target, opt.target_voxel_m, opt.min_range_m, opt.max_range_m);
  res.source_points = static_cast<int>(src.size());
  res.target_points = static_cast<int>(tgt.size());
  if (static_cast<int>(src.size()) < opt.min_correspondences || static_cast<int>(tgt.size()) < opt.min_correspondences) {
    res.message = "too few points (source " + std::to_string(src.size()) + ", target " + std::to_string(tgt.size()) +
                  " after downsampling)";
    return res;
  }
  KdTree3 tree;
  tree.build(tgt);
  // Target planes, fitted when first needed: 0 unknown, 1 plane, 2 no plane.
  std::vector<unsigned char> state(tgt.size(), 0);
  std::vector<Eigen::Vector3d> normal(tgt.size()), centre(tgt.size());
  const int k = std::clamp(opt.normal_neighbours, 3, 64);
  const float r2n = static_cast<float>(opt.normal_radius_m * opt.normal_radius_m);
  auto plane_of = [&](int t) {
    if (state[t] == 0) {
      int idx[64];
      float d2[64];
      const int n = tree.knn(tgt[t].cast<float>(), k, r2n, idx, d2);
      state[t] = 2;
      if (n >= k) {
        Eigen::Vector3d m = Eigen::Vector3d::Zero();
        for (int i = 0; i < n; ++i) m += tgt[idx[i]];
        m /= n;
        Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
        for (int i = 0; i < n; ++i) C.noalias() += (tgt[idx[i]] - m) * (tgt[idx[i]] - m).transpose();
        C /= n;
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
        es.computeDirect(C);
        const Eigen::Vector3d ev = es.eigenvalues();
        if (std::sqrt(std::max(0.0, ev(0))) <= opt.normal_max_rms_m && ev(1) > 3.0 * ev(0)) {
          state[t] = 1;
          normal[t] = es.eigenvectors().col(0).normalized();
          centre[t] = m;
        }
      }
    }
    return state[t] == 1;
  };

  Pose3d pose_i, pose_j;
  pose_j.R = orthonormalize(init.topLeftCorner<3, 3>());
  pose_j.p = init.topRightCorner<3, 1>();
  const Extrinsic ext;
  const Stage stages[] = {{2.0, 0.3, 15}, {1.0, 0.1, 15}, {0.5, 0.05, 30}};
  Eigen::Matrix<double, 6, 6> A_last = Eigen::Matrix<double, 6, 6>::Zero();
  double wr2_last = 0.0;
  int used_last = 0;
  bool degenerate = false;
  int it_total = 0;
  for (int s = 0; s < 3 && it_total < opt.max_iterations; ++s) {
    const Stage& st = stages[s];
    const bool last = s == 2;
    const double tol_r = last ? opt.converge_rotation_rad : 1e-4, tol_p = last ? opt.converge_translation_m : 1e-4;
    const float max_d2 = static_cast<float>(st.max_distance_m * st.max_distance_m);
    for (int it = 0; it < st.max_iterations && it_total < opt.max_iterations; ++it) {
      ++it_total;
      Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
      double wr2 = 0.0, inl_r2 = 0.0;
      int used = 0, inl = 0;
      const double c2 = st.cauchy_m * st.cauchy_m;
      for (const auto& x : src) {
        const Eigen::Vector3d q = pose_j.R * x + pose_j.p;
        const int t = tree.nearest(q.cast<float>(), max_d2);
        if (t < 0 || !plane_of(t)) continue;
        PlaneFeature pl;
        pl.a = centre[t];
        pl.n = normal[t];
        Eigen::Matrix<double, 1, 6> H;
        const double r = point_to_plane_residual(pose_i, pose_j, ext, x, pl, nullptr, &H);
        const double w = 1.0 / (1.0 + r * r / c2);
        A.noalias() += w * H.transpose() * H;
        b.noalias() += w * r * H.transpose();
        wr2 += w * r * r;
        ++used;
        if (r * r < 9.0 * c2) {
          ++inl;
          inl_r2 += r * r;
        }
      }
      if (used < opt.min_correspondences) {
        res.message = "only " + std::to_string(used) + " correspondences (stage " + std::to_string(s + 1) + ")";
        res.iterations = it_total;
        return res;
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(A);
      if (!(es.eigenvalues()(0) > 1e-9 * es.eigenvalues()(5))) {
        degenerate = true;
        res.message = "degenerate geometry (information matrix nearly singular)";
        res.iterations = it_total;
        return res;
      }
      const Eigen::Matrix<double, 6, 1> dx = -A.ldlt().solve(b);
      pose_j.R = so3_exp(dx.head<3>()) * pose_j.R;
      pose_j.p += dx.tail<3>();
      A_last = A;
      wr2_last = wr2;
      used_last = used;
      res.inliers = inl;
      res.rms_m = inl > 0 ? std::sqrt(inl_r2 / inl) : 0.0;
      if (dx.head<3>().norm() < tol_r && dx.tail<3>().norm() < tol_p) {
        if (last) res.converged = true;
        break;
      }
    }
  }
  (void)degenerate;
  res.iterations = it_total;
  res.T_target_source.setIdentity();
  res.T_target_source.topLeftCorner<3, 3>() = pose_j.R;
  res.T_target_source.topRightCorner<3, 1>() = pose_j.p;
  const double sigma2 = wr2_last / std::max(1, used_last - 6);
  res.covariance = sigma2 * A_last.inverse();
  if (res.converged)
    res.message = "converged after " + std::to_string(it_total) + " iterations";
  else
    res.message = "not converged within " + std::to_string(opt.max_iterations) + " iterations";
  return res;
}

}  // namespace gilnav
