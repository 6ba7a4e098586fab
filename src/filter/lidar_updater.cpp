#include "gilnav/filter/lidar_updater.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/rotation.hpp"

namespace gilnav {

void LidarUpdateOptions::load(Config& cfg) {
  cfg.get("lidar.update.enabled", enabled);
  cfg.get("lidar.update.use_lines", use_lines);
  cfg.get("lidar.update.use_planes", use_planes);
  cfg.get("lidar.update.window_size", window_size, 2, 30);
  cfg.get_positive("lidar.update.sigma_line_m", sigma_line_m);
  cfg.get_positive("lidar.update.sigma_plane_m", sigma_plane_m);
  cfg.get("lidar.update.correspondence_gate_probability", correspondence_probability, 0.5, 0.999999);
  cfg.get("lidar.update.robust_k", robust_k, 0.0);
  cfg.get("lidar.update.frame_gate_probability", frame_probability, 0.5, 0.999999);
  cfg.get("lidar.update.min_correspondences", min_correspondences, 1);
  cfg.get_positive("lidar.update.degeneracy_length_m", degeneracy_length_m);
  cfg.get_positive("lidar.update.degeneracy_sigma_m", degeneracy_sigma_m);
  cfg.get("lidar.update.degeneracy_ratio", degeneracy_ratio, 0.0, 1.0);
  match.load(cfg);
}

const char* lidar_outcome_name(LidarFrameResult::Outcome o) {
  switch (o) {
    case LidarFrameResult::Outcome::Applied: return "applied";
    case LidarFrameResult::Outcome::FirstFrame: return "first frame of the window";
    case LidarFrameResult::Outcome::NoCorrespondences: return "too few correspondences";
    case LidarFrameResult::Outcome::Rejected: return "rejected";
    case LidarFrameResult::Outcome::NoRoom: return "no room in the state for a clone";
    case LidarFrameResult::Outcome::Disabled: return "disabled";
  }
  return "?";
}

LidarUpdater::LidarUpdater(const LidarUpdateOptions& opt, const Extrinsic& ext)
    : opt_(opt), ext_(ext), gate_corr_(opt.correspondence_probability), gate_frame_(opt.frame_probability) {
  rows_H_.reserve(static_cast<size_t>(6 * opt.window_size));
  rows_r_.reserve(static_cast<size_t>(6 * opt.window_size));
  rows_pair_.reserve(static_cast<size_t>(6 * opt.window_size));
  window_.reserve(static_cast<size_t>(opt.window_size + 1));
  spare_.reserve(static_cast<size_t>(opt.window_size + 2));
  clone_from_.push_back({kBlockIns, 0});
}

LidarUpdater::~LidarUpdater() = default;

void LidarUpdater::reset() {
  for (Clone& c : window_) spare_.push_back(std::move(c.frame));
  window_.clear();
}

void LidarUpdater::drop_all(EkfState& state) {
  for (const Clone& c : window_) state.remove_block({kBlockLidarClone, c.id});
  reset();
}

void LidarUpdater::fold(const EkfState& state) {
  for (Clone& c : window_) {
    const int col = state.column({kBlockLidarClone, c.id});
    if (col < 0) continue;
    const Eigen::Vector3d dth = state.dx().segment<3>(col), dp = state.dx().segment<3>(col + 3);
    c.pose.R = so3_exp(dth) * c.pose.R;
    c.pose.p += dp;
  }
}

bool LidarUpdater::accumulate_pair(const EkfState& state, const Clone& ci, const Clone& cj, const FeatureCloud& f,
                                   LidarFrameResult& res) {
  A_.setZero();
  B_.setZero();
  c_.setZero();
  const int col_i = state.column({kBlockLidarClone, ci.id}), col_j = state.column({kBlockLidarClone, cj.id});
  if (col_i < 0 || col_j < 0) return false;
  Eigen::Matrix<double, 12, 12> P;
  P.topLeftCorner<6, 6>() = state.P().block<6, 6>(col_i, col_i);
  P.topRightCorner<6, 6>() = state.P().block<6, 6>(col_i, col_j);
  P.bottomLeftCorner<6, 6>() = state.P().block<6, 6>(col_j, col_i);
  P.bottomRightCorner<6, 6>() = state.P().block<6, 6>(col_j, col_j);
  int used = 0;
  for (int kind = 0; kind < 2; ++kind) {  // 0: lines, 1: planes
    if (kind == 0 ? !opt_.use_lines : !opt_.use_planes) continue;
    const double sigma = kind == 0 ? opt_.sigma_line_m : opt_.sigma_plane_m;
    const double var = sigma * sigma, w = 1.0 / sigma;
    const int rows = kind == 0 ? 2 : 1;
    const double thr = gate_corr_.threshold(rows);
    // Matched correspondences of this kind, with their innovations and Jacobians.
    cand_.clear();
    abs_r_.clear();
    const std::vector<Eigen::Vector3d>& pts = kind == 0 ? f.edges : f.planes;
    for (const Eigen::Vector3d& x : pts) {
      const Eigen::Vector3d q = point_in_frame(ci.pose, cj.pose, ext_, x);
      Candidate c;
      c.rows = rows;
      if (kind == 0) {
        LineFeature line;
        if (!ci.frame.match_line(q, opt_.match, &line)) {
          ++res.unmatched;
          continue;
        }
        // Innovation: the point lies on the line (0) minus the prediction.
        c.r = -point_to_line_residual(ci.pose, cj.pose, ext_, x, line, &c.Hi, &c.Hj);
        abs_r_.push_back(c.r.norm() / std::sqrt(2.0));
      } else {
        PlaneFeature plane;
        if (!ci.frame.match_plane(q, opt_.match, &plane)) {
          ++res.unmatched;
          continue;
        }
        Eigen::Matrix<double, 1, 6> hi, hj;
        c.r(0) = -point_to_plane_residual(ci.pose, cj.pose, ext_, x, plane, &hi, &hj);
        c.r(1) = 0.0;
        c.Hi.setZero();
        c.Hj.setZero();
        c.Hi.row(0) = hi;
        c.Hj.row(0) = hj;
        abs_r_.push_back(std::abs(c.r(0)));
      }
      cand_.push_back(c);
    }
    if (cand_.empty()) continue;
    double limit = std::numeric_limits<double>::infinity();
    if (opt_.robust_k > 0.0) {
      const size_t mid = abs_r_.size() / 2;
      std::nth_element(abs_r_.begin(), abs_r_.begin() + static_cast<std::ptrdiff_t>(mid), abs_r_.end());
      limit = opt_.robust_k * 1.4826 * abs_r_[mid] * (rows == 2 ? std::sqrt(2.0) : 1.0);
    }
    for (Candidate& c : cand_) {
      const double rn = rows == 2 ? c.r.norm() : std::abs(c.r(0));
      if (rn > limit) {
        ++res.outliers;
        continue;
      }
      double nis = 0.0;
      if (rows == 2) {
        Eigen::Matrix<double, 2, 12> H;
        H << c.Hi, c.Hj;
        Eigen::Matrix2d S = H * P * H.transpose();
        S.diagonal().array() += var;
        nis = c.r.dot(S.ldlt().solve(c.r));
      } else {
        Eigen::Matrix<double, 1, 12> H;
        H << c.Hi.row(0), c.Hj.row(0);
        nis = c.r(0) * c.r(0) / ((H * P * H.transpose())(0, 0) + var);
      }
      if (!(nis <= thr)) {
        ++res.gated;
        continue;
      }
      const Eigen::Matrix<double, 2, 6> Hi = c.Hi.topRows(2) * w, Hj = c.Hj.topRows(2) * w;
      const Eigen::Vector2d rw = c.r * w;  // (the unused second row of a plane is zero)
      A_.noalias() += Hj.transpose() * Hj;
      B_.noalias() += Hj.transpose() * Hi;
      c_.noalias() += Hj.transpose() * rw;
      ++used;
    }
  }
  res.correspondences += used;
  return used >= opt_.min_correspondences;
}

int LidarUpdater::append_pair_rows(int pair, LidarFrameResult& res) {
  // Directions of the relative pose in comparable units: an attitude change as the displacement it
  // makes at degeneracy_length_m (H theta = (H / L) (theta L): the attitude columns divided by L).
  Eigen::Matrix<double, 6, 1> s;
  s << Eigen::Vector3d::Constant(1.0 / opt_.degeneracy_length_m), Eigen::Vector3d::Ones();
  const Eigen::Matrix<double, 6, 6> As = s.asDiagonal() * A_ * s.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(As);
  if (es.info() != Eigen::Success) return 0;
  const double lambda_min = std::max(1.0 / (opt_.degeneracy_sigma_m * opt_.degeneracy_sigma_m),
                                     opt_.degeneracy_ratio * es.eigenvalues().maxCoeff());
  int added = 0, dropped = 0;
  for (int k = 0; k < 6; ++k) {
    const double lambda = es.eigenvalues()(k);
    if (!(lambda > lambda_min) || !std::isfinite(lambda)) {
      ++dropped;
      continue;
    }
    // Row along u_k = H_j S v_k / sqrt(lambda): w_k = S v_k / sqrt(lambda).
    const Eigen::Matrix<double, 6, 1> wk = s.asDiagonal() * es.eigenvectors().col(k) / std::sqrt(lambda);
    Eigen::Matrix<double, 1, 12> row;
    row.head<6>() = wk.transpose() * B_;
    row.tail<6>() = wk.transpose() * A_;
    rows_H_.push_back(row);
    rows_r_.push_back(wk.dot(c_));
    rows_pair_.push_back(pair);
    ++added;
  }
  res.degenerate_directions += dropped;
  if (dropped > 0) ++res.degenerate_pairs;
  return added;
}

LidarFrameResult LidarUpdater::process(EkfState& state, const GpsTime& t, const Eigen::Matrix3d& R_e_b, const Eigen::Vector3d& p_ecef,
                                       int att_col, int pos_col, const FeatureCloud& features) {
  LidarFrameResult res;
  const StateBlock* ins = state.block({kBlockIns, 0});
  if (!ins) throw Error("LidarUpdater::process: the state has no INS block");
  // Room for the new clone: the oldest beyond the window goes first.
  while (static_cast<int>(window_.size()) >= opt_.window_size) {
    state.remove_block({kBlockLidarClone, window_.front().id});
    spare_.push_back(std::move(window_.front().frame));
    window_.erase(window_.begin());  // (the moved-from frames shift down: nothing freed)
  }
  // Drop clones whose blocks the state no longer has (a restart elsewhere).
  window_.erase(std::remove_if(window_.begin(), window_.end(), [&](const Clone& c) { return !state.has({kBlockLidarClone, c.id}); }),
                window_.end());
  ins = state.block({kBlockIns, 0});
  J_clone_.setZero(6, ins->size);
  J_clone_.block<3, 3>(0, att_col).setIdentity();
  J_clone_.block<3, 3>(3, pos_col).setIdentity();
  Q_clone_.setZero(6, 6);
  const int id = next_id_++;
  if (!state.augment({kBlockLidarClone, id}, clone_from_, J_clone_, Q_clone_)) {
    res.outcome = LidarFrameResult::Outcome::NoRoom;
    return res;
  }
  // The new clone takes a spare frame (its buffers kept); a new one only while the window fills.
  if (spare_.empty()) spare_.emplace_back();
  window_.push_back(Clone{id, t, Pose3d{}, std::move(spare_.back())});
  spare_.pop_back();
  Clone& cj = window_.back();
  cj.pose.R = R_e_b;
  cj.pose.p = p_ecef;
  // Every frame sized for the largest cloud so far (frames take turns: each would grow on its own).
  const std::size_t sizes[4] = {features.edges.size(), features.planes.size(), features.edges_dense.size(), features.planes_dense.size()};
  for (int k = 0; k < 4; ++k) max_sizes_[k] = std::max(max_sizes_[k], sizes[k]);
  cj.frame.reserve(max_sizes_[0], max_sizes_[1], max_sizes_[2], max_sizes_[3]);
  cj.frame.build(features);
  const Clone& newest = cj;
  if (!opt_.enabled) {
    res.outcome = LidarFrameResult::Outcome::Disabled;
    return res;
  }
  if (window_.size() < 2) {
    res.outcome = LidarFrameResult::Outcome::FirstFrame;
    return res;
  }
  rows_H_.clear();
  rows_r_.clear();
  rows_pair_.clear();
  for (size_t k = 0; k + 1 < window_.size(); ++k) {
    ++res.pairs;
    if (accumulate_pair(state, window_[k], newest, features, res)) append_pair_rows(static_cast<int>(k), res);
  }
  res.rows = static_cast<int>(rows_H_.size());
  if (res.rows == 0) {
    res.outcome = LidarFrameResult::Outcome::NoCorrespondences;
    return res;
  }
  // Blocks: the older clones with rows, then the newest.
  blocks_.clear();
  block_of_pair_.assign(window_.size(), -1);
  for (int p : rows_pair_)
    if (block_of_pair_[static_cast<size_t>(p)] < 0) {
      block_of_pair_[static_cast<size_t>(p)] = static_cast<int>(blocks_.size());
      blocks_.push_back({{kBlockLidarClone, window_[static_cast<size_t>(p)].id}, 6});
    }
  const int jb = static_cast<int>(blocks_.size());
  blocks_.push_back({{kBlockLidarClone, newest.id}, 6});
  meas_.resize(res.rows, blocks_);
  for (int r = 0; r < res.rows; ++r) {
    const size_t k = static_cast<size_t>(r);
    meas_.H_block(block_of_pair_[static_cast<size_t>(rows_pair_[k])]).row(r) = rows_H_[k].head<6>();
    meas_.H_block(jb).row(r) = rows_H_[k].tail<6>();
    meas_.residual()(r) = rows_r_[k];
  }
  meas_.R().setIdentity();
  res.update = state.update(meas_, &gate_frame_, &res.nis);
  res.outcome = res.update == UpdateOutcome::Applied ? LidarFrameResult::Outcome::Applied : LidarFrameResult::Outcome::Rejected;
  return res;
}

}  // namespace gilnav
