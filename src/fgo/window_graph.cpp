#include "window_graph.hpp"

#include <ceres/covariance.h>

#include <algorithm>
#include <unordered_set>

namespace gilnav::fgo {

NavState Keyframe::nav() const {
  NavState s = nav_from_blocks(pose, sb);
  s.t = t;
  return s;
}

namespace {
ceres::Problem::Options problem_options() {
  ceres::Problem::Options o;
  o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.enable_fast_removal = true;
  return o;
}
}  // namespace

WindowGraph::WindowGraph(bool keep_history) : keep_history_(keep_history), problem_(std::make_unique<ceres::Problem>(problem_options())) {}

WindowGraph::~WindowGraph() {
  factors_.clear();  // before the problem they are in (the problem does not own them)
  problem_.reset();
}

void WindowGraph::clear() {
  problem_ = std::make_unique<ceres::Problem>(problem_options());
  factors_.clear();
  kfs_.clear();
  aux_.clear();
  sizes_.clear();
}

Keyframe& WindowGraph::add_keyframe(const GpsTime& t, const NavState& init, std::unique_ptr<ImuPreintegration> pre) {
  auto kf = std::make_unique<Keyframe>();
  kf->id = next_id_++;
  kf->t = t;
  blocks_from_nav(init, kf->pose, kf->sb);
  kf->pre = std::move(pre);
  problem_->AddParameterBlock(kf->pose, kPoseAmbient, &pose_manifold_);
  problem_->AddParameterBlock(kf->sb, kSpeedBias);
  sizes_[kf->pose] = kPoseAmbient;
  sizes_[kf->sb] = kSpeedBias;
  kfs_.push_back(std::move(kf));
  return *kfs_.back();
}

double* WindowGraph::add_aux(double value, bool live) {
  Aux a;
  a.v = std::make_unique<double>(value);
  a.live = live;
  double* p = a.v.get();
  aux_.emplace(p, std::move(a));
  problem_->AddParameterBlock(p, 1);
  sizes_[p] = 1;
  return p;
}

void WindowGraph::set_live(double* aux, bool live) {
  auto it = aux_.find(aux);
  if (it != aux_.end()) it->second.live = live;
}

void WindowGraph::add_clock_block(Keyframe& kf, int sys, double value) {
  kf.clock[static_cast<size_t>(sys)] = value;
  kf.has_clock[static_cast<size_t>(sys)] = true;
  double* p = &kf.clock[static_cast<size_t>(sys)];
  problem_->AddParameterBlock(p, 1);
  sizes_[p] = 1;
}

FactorRec& WindowGraph::add_factor(FactorKind kind, std::unique_ptr<ceres::CostFunction> cost, std::unique_ptr<ceres::LossFunction> loss,
                                   std::vector<double*> blocks, int keyframe) {
  auto f = std::make_unique<FactorRec>();
  f->kind = kind;
  f->cost = std::move(cost);
  f->loss = std::move(loss);
  f->blocks = std::move(blocks);
  f->keyframe = keyframe;
  f->id = problem_->AddResidualBlock(f->cost.get(), f->loss.get(), f->blocks);
  factors_.push_back(std::move(f));
  return *factors_.back();
}

void WindowGraph::remove_factor_from_problem(FactorRec& f) {
  if (f.id) problem_->RemoveResidualBlock(f.id);
  f.id = nullptr;
}

void WindowGraph::exclude(FactorRec& f) {
  remove_factor_from_problem(f);
  f.excluded = true;
}

ceres::Solver::Summary WindowGraph::solve(int max_iterations, double max_time_s) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_SCHUR;
  o.max_num_iterations = max_iterations;
  o.max_solver_time_in_seconds = max_time_s;
  o.num_threads = 1;
  // The step test is relative to |x|, which ECEF positions (6.4e6 m) dominate: the default 1e-8 would stop
  // at steps of decimetres. Convergence is judged by the cost and the gradient instead.
  o.parameter_tolerance = 1e-18;
  // Levenberg-Marquardt from a wide trust region: near Gauss-Newton from the first step (the window starts
  // at the prediction, close to the solution; the default radius 1e4 needed all 8 iterations).
  o.initial_trust_region_radius = 1e10;
  o.function_tolerance = 1e-10;
  o.minimizer_progress_to_stdout = false;
  o.logging_type = ceres::SILENT;
  ceres::Solver::Summary s;
  ceres::Solve(o, problem_.get(), &s);
  return s;
}

bool WindowGraph::newest_covariance(Eigen::Matrix<double, 6, 6>* pose_cov, Eigen::Matrix3d* vel_cov) {
  if (kfs_.empty()) return false;
  Keyframe& kf = *kfs_.back();
  ceres::Covariance::Options o;
  o.algorithm_type = ceres::SPARSE_QR;
  o.num_threads = 1;
  o.apply_loss_function = true;
  ceres::Covariance cov(o);
  const std::vector<std::pair<const double*, const double*>> blocks = {{kf.pose, kf.pose}, {kf.sb, kf.sb}};
  if (!cov.Compute(blocks, problem_.get())) return false;
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> P;
  Eigen::Matrix<double, kSpeedBias, kSpeedBias, Eigen::RowMajor> S;
  if (!cov.GetCovarianceBlockInTangentSpace(kf.pose, kf.pose, P.data()) || !cov.GetCovarianceBlock(kf.sb, kf.sb, S.data()))
    return false;
  if (!P.allFinite() || !S.allFinite()) return false;
  *pose_cov = P;
  *vel_cov = S.topLeftCorner<3, 3>();
  return true;
}

bool WindowGraph::is_pose(const double* b) const {
  for (const auto& kf : kfs_)
    if (kf->pose == b) return true;
  return false;
}

int WindowGraph::block_tangent(const double* b) const {
  auto it = sizes_.find(b);
  if (it == sizes_.end()) return 0;
  return it->second == kPoseAmbient ? kPoseTangent : it->second;
}

BlockInfo WindowGraph::info(double* b) const {
  BlockInfo i;
  i.data = b;
  auto it = sizes_.find(b);
  i.ambient = it == sizes_.end() ? 0 : it->second;
  const bool pose = i.ambient == kPoseAmbient;
  i.tangent = pose ? kPoseTangent : i.ambient;
  i.manifold = pose ? &pose_manifold_ : nullptr;
  return i;
}

bool WindowGraph::marginalize_oldest(std::string* why) {
  if (kfs_.empty()) return false;
  Keyframe& old = *kfs_.front();
  std::unordered_set<const double*> drop{old.pose, old.sb};
  for (size_t s = 0; s < old.clock.size(); ++s)
    if (old.has_clock[s]) drop.insert(&old.clock[s]);
  if (old.zwd) {
    auto it = aux_.find(old.zwd);
    if (it != aux_.end() && !it->second.live) drop.insert(old.zwd);
  }
  auto touches = [&](const FactorRec& f) {
    for (double* b : f.blocks)
      if (drop.count(b)) return true;
    return false;
  };
  // Factors going with the keyframe; then every auxiliary block no longer live that they touch goes too,
  // with all of its factors (a wet delay superseded by a newer one, the ambiguity of an ended arc: nothing
  // new will constrain them, and keeping them would keep their factors in the window for ever), until
  // nothing is added. The live blocks those factors touch stay, in the prior.
  std::vector<FactorRec*> going;
  std::unordered_set<const FactorRec*> in_going;
  for (auto& f : factors_)
    if (!f->excluded && touches(*f)) {
      going.push_back(f.get());
      in_going.insert(f.get());
    }
  for (bool grew = true; grew;) {
    grew = false;
    std::vector<const double*> dead;
    for (FactorRec* f : going)
      for (double* b : f->blocks) {
        auto it = aux_.find(b);
        if (it != aux_.end() && !it->second.live && !drop.count(b)) dead.push_back(b);
      }
    for (const double* b : dead) {
      if (!drop.insert(b).second) continue;
      grew = true;
      for (auto& f : factors_)
        if (!f->excluded && !in_going.count(f.get()) && std::find(f->blocks.begin(), f->blocks.end(), b) != f->blocks.end()) {
          going.push_back(f.get());
          in_going.insert(f.get());
        }
    }
  }
  // Auxiliary blocks no factor touches any more (a dead ambiguity whose factors were excluded).
  Marginalizer m;
  std::vector<double*> drop_list;
  std::unordered_set<const double*> seen;
  for (FactorRec* f : going) {
    m.add_factor(f->cost.get(), f->loss.get(), f->blocks);
    for (double* b : f->blocks)
      if (seen.insert(b).second) {
        m.add_block(info(b));
        if (drop.count(b)) drop_list.push_back(b);
      }
  }
  bool ok = !going.empty();
  std::unique_ptr<MarginalizationPrior> prior;
  if (ok) {
    ok = m.marginalize(drop_list, why);
    if (ok) prior = m.release_prior();
  } else if (why) {
    *why = "no factor touches the oldest keyframe";
  }
  // Out of the problem: the factors, then the dropped blocks.
  for (FactorRec* f : going) remove_factor_from_problem(*f);
  std::vector<std::unique_ptr<FactorRec>> keep;
  keep.reserve(factors_.size());
  for (auto& f : factors_) {
    // (an excluded factor goes once a block of it is dropped: it would point at nothing)
    const bool gone = in_going.count(f.get()) > 0 || (f->excluded && touches(*f));
    if (!gone) {
      keep.push_back(std::move(f));
    } else if (keep_history_ && f->kind != FactorKind::Marginal) {
      archive_factors_.push_back(std::move(f));
    }
  }
  factors_ = std::move(keep);
  for (const double* b : drop) {
    double* p = const_cast<double*>(b);
    if (problem_->HasParameterBlock(p)) problem_->RemoveParameterBlock(p);
    sizes_.erase(b);
    auto it = aux_.find(b);
    if (it != aux_.end()) {
      if (keep_history_) archive_aux_.push_back(std::move(it->second.v));
      aux_.erase(it);
    }
  }
  if (keep_history_) {
    kfs_.front()->frame.reset();  // the batch stage builds its own merged maps
    archive_kfs_.push_back(std::move(kfs_.front()));
  }
  kfs_.pop_front();
  if (prior) {
    std::vector<double*> blocks = prior->parameter_blocks();
    add_factor(FactorKind::Marginal, std::move(prior), nullptr, std::move(blocks), -1);
  }
  return ok;
}

std::string WindowGraph::census() const {
  int live = 0;
  for (const auto& kv : aux_) live += kv.second.live ? 1 : 0;
  int kinds[16] = {0}, excluded = 0;
  for (const auto& f : factors_) {
    ++kinds[static_cast<int>(f->kind)];
    excluded += f->excluded ? 1 : 0;
  }
  std::string s = "keyframes " + std::to_string(kfs_.size()) + " aux " + std::to_string(aux_.size()) + " (live " + std::to_string(live) +
                  ") excluded " + std::to_string(excluded) + " kinds";
  for (int k = 0; k < 11; ++k) s += " " + std::to_string(kinds[k]);
  return s;
}

}  // namespace gilnav::fgo
