// FgoStaticEstimator: the GNSS-only static sliding window (header: include/gilnav/fgo/fgo_static_estimator.hpp).
#include "gilnav/fgo/fgo_static_estimator.hpp"

#include <ceres/covariance.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <unordered_map>
#include <unordered_set>

#include "factors.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/troposphere.hpp"
#include "gilnav/io/rinex_obs.hpp"
#include "marginalization.hpp"
#include "ppp_static_factor.hpp"

namespace gilnav {

namespace {

ceres::Problem::Options problem_options() {
  ceres::Problem::Options o;
  o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.enable_fast_removal = true;
  return o;
}

enum class Kind { PositionPrior, Ppp, ZwdWalk, ZwdPrior, Marginal };

struct Factor {
  Kind kind = Kind::Ppp;
  std::unique_ptr<ceres::CostFunction> cost;
  std::unique_ptr<ceres::LossFunction> loss;
  std::vector<double*> blocks;
  ceres::ResidualBlockId id = nullptr;
  int epoch = -1;  // serial of the epoch it was made at (-1: none)
};

struct Epoch {
  int serial = 0;
  GpsTime t;
  std::array<double, kNumGnssSystems> clock{};
  std::array<bool, kNumGnssSystems> has_clock{};
  double zwd = 0.0;
};

struct Row {
  const IfObservation* o;
  IfPrediction pred;
  IfWeights w;
  SlipResult slip;
};

}  // namespace

struct FgoStaticEstimator::Impl {
  Impl(FgoStaticEstimator& o, const FgoOptions& f, const GnssEstimatorOptions& g, const InsGnssInputs& in);
  ~Impl() {
    factors.clear();  // before the problem they are in
    problem.reset();
  }

  void feed(const ObsEpoch& ep);
  void restart();
  Factor& add_factor(Kind kind, std::unique_ptr<ceres::CostFunction> cost, std::unique_ptr<ceres::LossFunction> loss,
                     std::vector<double*> blocks, int epoch);
  double* add_ambiguity(double value);
  void remove_factor(Factor* f);
  ceres::Solver::Summary solve();
  int outliers(const Epoch& e);  // post-fit test of the newest epoch's factors; 1 when one was removed
  bool marginalize_oldest(std::string* why);
  void publish_epoch(const Epoch& e, int used);
  void count(std::map<std::string, int>& m, const std::string& k) { ++m[k]; }
  void warn(const std::string& w) {
    if (warnings.size() < 200) warnings.push_back(w);
  }

  FgoStaticEstimator& owner;
  FgoOptions opt;
  GnssEstimatorOptions gopt;
  InsGnssInputs in;
  std::unique_ptr<SppSolver> spp;
  SppSolution spp_sol;
  std::unique_ptr<PppObservationBuilder> builder;
  std::unique_ptr<PppModel> model;
  std::vector<IfObservation> collected;

  // The graph.
  std::unique_ptr<ceres::Problem> problem;
  bool initialized = false;
  double p[3] = {0, 0, 0};  // marker position, ECEF [m]
  std::deque<std::unique_ptr<Epoch>> epochs;
  std::vector<std::unique_ptr<Factor>> factors;
  struct Amb {
    std::unique_ptr<double> v;
    bool live = true;  // its arc goes on
  };
  std::unordered_map<const double*, Amb> ambs;
  struct Arc {
    double* amb = nullptr;
    GpsTime last_seen;
    double wind_up = 0.0;
    bool have_wind_up = false;
    bool reset = false;  // an outlier phase: the next observation starts a new ambiguity
  };
  std::vector<Arc> arcs;  // by SatId::index()
  double* latest_zwd = nullptr;
  GpsTime latest_zwd_t;
  GpsTime last_t;
  bool have_t = false;
  int next_serial = 0;

  // Stats.
  UpdaterStats ppp_stats;
  std::map<std::string, int> rejections, input_rejections, epoch_failures;
  std::map<std::string, double> sat_sum;
  std::vector<std::string> warnings;
  int solutions = 0;
  double solve_ms_sum = 0.0;
  int solve_count = 0;
};

FgoStaticEstimator::Impl::Impl(FgoStaticEstimator& o, const FgoOptions& f, const GnssEstimatorOptions& g, const InsGnssInputs& i)
    : owner(o), opt(f), gopt(g), in(i), problem(std::make_unique<ceres::Problem>(problem_options())) {
  if (opt.mode != "fgo_ss") throw Error("fgo.motion=static: only mode fgo_ss is a static window (not '" + opt.mode + "')");
  if (opt.gnss_factors != "ppp") throw Error("fgo.motion=static: needs fgo.factors.gnss=ppp (not '" + opt.gnss_factors + "')");
  if (!in.header || !in.precise) throw Error("fgo.motion=static: needs observations and precise orbits and clocks (input.obs, input.sp3)");
  if (!in.broadcast || !in.klobuchar) throw Error("fgo.motion=static: needs broadcast navigation (input.nav) for the initial single-point solution");
  spp = std::make_unique<SppSolver>(gopt.spp, gopt.signals, *in.broadcast, *in.klobuchar);
  builder = std::make_unique<PppObservationBuilder>(gopt.ppp, gopt.signals, *in.precise, in.biases, *in.header);
  model = std::make_unique<PppModel>(gopt.ppp.model, in.antennas, in.header->antenna_type, in.header->antenna_delta_hen_m);
  if (gopt.ppp.model.receiver_antenna && !model->receiver_antenna())
    builder->warn_once("rcvant", "receiver antenna '" + in.header->antenna_type +
                                     "' has no calibration in the given antenna files; no receiver PCO/PCV applied");
  collected.reserve(64);
  arcs.resize(static_cast<size_t>(kMaxSatIndex));
  if (gopt.ppp.estimate_gradients)
    warn("ppp.estimate_gradients: the static factor graph estimates no troposphere gradients (the zenith wet delay only)");
  if (gopt.p_b_antenna_m.head<2>().norm() > 0.0)
    warn("extrinsics.p_b_antenna_m: the horizontal lever arm is not applied by the static factor graph (no attitude); "
         "positions are those of the antenna shifted vertically");
}

Factor& FgoStaticEstimator::Impl::add_factor(Kind kind, std::unique_ptr<ceres::CostFunction> cost, std::unique_ptr<ceres::LossFunction> loss,
                                             std::vector<double*> blocks, int epoch) {
  auto f = std::make_unique<Factor>();
  f->kind = kind;
  f->cost = std::move(cost);
  f->loss = std::move(loss);
  f->blocks = std::move(blocks);
  f->epoch = epoch;
  f->id = problem->AddResidualBlock(f->cost.get(), f->loss.get(), f->blocks);
  factors.push_back(std::move(f));
  return *factors.back();
}

double* FgoStaticEstimator::Impl::add_ambiguity(double value) {
  Amb a;
  a.v = std::make_unique<double>(value);
  double* b = a.v.get();
  ambs.emplace(b, std::move(a));
  problem->AddParameterBlock(b, 1);
  return b;
}

void FgoStaticEstimator::Impl::remove_factor(Factor* f) {
  if (f->id) problem->RemoveResidualBlock(f->id);
  f->id = nullptr;
  // An ambiguity no factor touches any more (a new arc whose only phase was an outlier) leaves too.
  for (double* b : f->blocks) {
    auto it = ambs.find(b);
    if (it == ambs.end() || !problem->HasParameterBlock(b)) continue;
    std::vector<ceres::ResidualBlockId> rb;
    problem->GetResidualBlocksForParameterBlock(b, &rb);
    if (!rb.empty()) continue;
    problem->RemoveParameterBlock(b);
    for (Arc& a : arcs)
      if (a.amb == b) a.amb = nullptr;
    ambs.erase(it);
  }
  factors.erase(std::remove_if(factors.begin(), factors.end(), [&](const std::unique_ptr<Factor>& x) { return x.get() == f; }),
                factors.end());
}

void FgoStaticEstimator::Impl::restart() {
  factors.clear();
  problem = std::make_unique<ceres::Problem>(problem_options());
  epochs.clear();
  ambs.clear();
  for (Arc& a : arcs) a = Arc{};
  latest_zwd = nullptr;
  initialized = false;
}

ceres::Solver::Summary FgoStaticEstimator::Impl::solve() {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = opt.max_iterations;
  o.max_solver_time_in_seconds = opt.max_solver_time_s;
  o.num_threads = 1;
  // The step test is relative to |x|, which the ECEF position (6.4e6 m) and the clocks dominate: the default
  // 1e-8 would stop at decimetre steps; 1e-12 stops at steps of about 10 micrometres. The cost test alone does
  // not end the solve: on ESBC the cost's evaluation noise (1e-8 relative) is above function_tolerance.
  o.parameter_tolerance = 1e-12;
  o.function_tolerance = 1e-10;
  // The window is nearly linear (a static position, clocks, wet delays, float ambiguities) but ill-conditioned
  // while the ambiguities are young: Levenberg-Marquardt's default start (radius 1e4: damping 1e-4 of the
  // diagonal) crawls along the weak position-ambiguity directions at centimetres per iteration. Starting close
  // to Gauss-Newton converges in 2-4 iterations; a bad step still shrinks the region.
  o.initial_trust_region_radius = 1e10;
  o.logging_type = ceres::SILENT;
  ceres::Solver::Summary s;
  ceres::Solve(o, problem.get(), &s);

  return s;
}

int FgoStaticEstimator::Impl::outliers(const Epoch& e) {
  Factor* worst = nullptr;
  double worst_w = opt.gnss_outlier_sigmas;
  bool worst_phase = false;
  int n = 0;
  for (auto& f : factors) {
    if (f->kind != Kind::Ppp || f->epoch != e.serial) continue;
    ++n;
    double w = 0.0;
    bool phase = false;
    if (!fgo::ppp_post_fit_weight(*static_cast<const fgo::PppStaticFactor*>(f->cost.get()), f->blocks.data(), &w, &phase)) continue;
    if (w > worst_w) {
      worst_w = w;
      worst = f.get();
      worst_phase = phase;
    }
  }
  if (!worst || n < 5) return 0;  // with fewer the test has no redundancy to speak of
  const auto* pf = static_cast<const fgo::PppStaticFactor*>(worst->cost.get());
  Arc& arc = arcs[static_cast<size_t>(pf->sat().index())];
  if (worst_phase) {
    arc.reset = true;  // an undetected slip: the next epoch restarts the arc
    count(rejections, "fgo post-fit phase outlier (factor removed, arc restarted)");
  } else {
    count(rejections, "fgo post-fit code outlier (factor removed)");
  }
  remove_factor(worst);
  return 1;
}

bool FgoStaticEstimator::Impl::marginalize_oldest(std::string* why) {
  Epoch& old = *epochs.front();
  std::unordered_set<const double*> drop;
  for (size_t s = 0; s < old.clock.size(); ++s)
    if (old.has_clock[s]) drop.insert(&old.clock[s]);
  if (&old.zwd != latest_zwd) drop.insert(&old.zwd);
  auto touches = [&](const Factor& f) {
    for (double* b : f.blocks)
      if (drop.count(b)) return true;
    return false;
  };
  std::vector<Factor*> going;
  for (auto& f : factors)
    if (touches(*f)) going.push_back(f.get());
  // Ambiguities of ended arcs whose factors all go.
  {
    std::unordered_map<const double*, int> uses, uses_going;
    for (auto& f : factors)
      for (double* b : f->blocks) ++uses[b];
    for (Factor* f : going)
      for (double* b : f->blocks) ++uses_going[b];
    for (const auto& kv : uses_going) {
      auto it = ambs.find(kv.first);
      if (it != ambs.end() && !it->second.live && uses[kv.first] == kv.second) drop.insert(kv.first);
    }
  }
  fgo::Marginalizer m;
  std::vector<double*> drop_list;
  std::unordered_set<const double*> seen;
  for (Factor* f : going) {
    m.add_factor(f->cost.get(), f->loss.get(), f->blocks);
    for (double* b : f->blocks)
      if (seen.insert(b).second) {
        fgo::BlockInfo bi;
        bi.data = b;
        bi.ambient = bi.tangent = b == p ? 3 : 1;
        m.add_block(bi);
        if (drop.count(b)) drop_list.push_back(b);
      }
  }
  bool ok = !going.empty();
  std::unique_ptr<fgo::MarginalizationPrior> prior;
  if (ok) {
    ok = m.marginalize(drop_list, why);
    if (ok) prior = m.release_prior();
  } else if (why) {
    *why = "no factor touches the oldest epoch";
  }
  for (Factor* f : going) {
    problem->RemoveResidualBlock(f->id);
    f->id = nullptr;
  }
  factors.erase(std::remove_if(factors.begin(), factors.end(), [](const std::unique_ptr<Factor>& x) { return x->id == nullptr; }),
                factors.end());
  for (const double* b : drop) {
    double* q = const_cast<double*>(b);
    if (problem->HasParameterBlock(q)) problem->RemoveParameterBlock(q);
    auto it = ambs.find(b);
    if (it != ambs.end()) ambs.erase(it);
  }
  epochs.pop_front();
  if (prior) {
    std::vector<double*> blocks = prior->parameter_blocks();
    add_factor(Kind::Marginal, std::move(prior), nullptr, std::move(blocks), -1);
  }
  return ok;
}

void FgoStaticEstimator::Impl::publish_epoch(const Epoch& e, int used) {
  TrajectoryEpoch out;
  out.t = e.t;
  out.p_ecef = Eigen::Vector3d(p[0], p[1], p[2]);
  const Geodetic g = geodetic_from_ecef(out.p_ecef);
  const Eigen::Matrix3d Rn = R_enu_ecef(g.lat, g.lon);
  {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank = -1;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> blocks{{p, p}};
    double c[9];
    if (cov.Compute(blocks, problem.get()) && cov.GetCovarianceBlock(p, p, c)) {
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> P(c);
      const Eigen::Vector3d sd = (Rn * P * Rn.transpose()).diagonal().cwiseMax(0.0).cwiseSqrt();
      if (sd.allFinite()) out.sd_enu = sd;
    }
  }
  // Antenna -> IMU point for a level vehicle (as GnssEstimator): the body z axis is the local down.
  const double lz = gopt.p_b_antenna_m.z();
  if (lz != 0.0) out.p_ecef += lz * Rn.row(2).transpose();
  out.status = SolutionStatus::Ppp;
  out.num_sats = used;
  if (!out.p_ecef.allFinite()) {
    count(epoch_failures, "solution not finite (not published)");
    return;
  }
  ++solutions;
  owner.publish(out);
}

void FgoStaticEstimator::Impl::feed(const ObsEpoch& ep) {
  if (have_t && !(ep.time - last_t > 0.0)) {
    count(input_rejections, "gnss epoch not after the previous one");
    return;
  }
  if (!initialized) {
    spp->solve_into(ep, nullptr, spp_sol);
    if (!spp_sol.valid || !spp_sol.p_ecef.allFinite()) {
      count(epoch_failures, "waiting for a single-point solution to start from");
      return;
    }
    for (int i = 0; i < 3; ++i) p[i] = spp_sol.p_ecef[i];
    problem->AddParameterBlock(p, 3);
    add_factor(Kind::PositionPrior, std::make_unique<fgo::PositionPriorFactor>(spp_sol.p_ecef, gopt.ppp.initial_position_sigma_m), nullptr,
               {p}, -1);
    initialized = true;
  }
  have_t = true;
  last_t = ep.time;
  const PppOptions& po = gopt.ppp;
  const Eigen::Vector3d p_marker(p[0], p[1], p[2]);
  const PppEpochGeometry geo = model->begin_epoch(ep.time, p_marker);
  const Geodetic g = geodetic_from_ecef(p_marker);
  ZenithDelays zenith = a_priori_zenith_delays(g.lat, g.h);
  const double zwd_apriori = zenith.zwd_m;
  zenith.zwd_m = 0.0;  // the wet delay is the graph's
  TroposphereState trop;
  trop.zwd_m = latest_zwd ? *latest_zwd : zwd_apriori;
  // Arcs unseen for longer than the gap limit end.
  for (Arc& a : arcs)
    if (a.amb && ep.time - a.last_seen > po.max_gap_s) {
      auto it = ambs.find(a.amb);
      if (it != ambs.end()) it->second.live = false;
      a.amb = nullptr;
      a.have_wind_up = false;
    }
  builder->collect(ep, &collected);
  std::vector<Row> rows;
  rows.reserve(collected.size());
  for (IfObservation& o : collected) {
    if (!std::isfinite(o.code_if_m) || !std::isfinite(o.phase_if_m)) {
      count(rejections, "non-finite code or phase");
      continue;
    }
    Arc& arc = arcs[static_cast<size_t>(o.sat.index())];
    const PppSatelliteInput pin = PppObservationBuilder::model_input(o, arc.wind_up, arc.have_wind_up);
    Row r{&o, {}, {}, {}};
    if (!predict_iono_free(*model, geo, pin, p_marker, nullptr, zenith, trop, 0.0, &r.pred)) {
      builder->count(PppObservationBuilder::kModel);
      continue;
    }
    if (!builder->accept(o, r.pred.model, &r.w, &r.slip)) continue;
    if (!(r.w.var_code > 0.0) || !(r.w.var_phase > 0.0) || !std::isfinite(r.w.var_code) || !std::isfinite(r.w.var_phase)) {
      count(rejections, "non-positive or non-finite observation variance");
      continue;
    }
    rows.push_back(r);
  }
  if (rows.empty()) {
    count(epoch_failures, "gnss epoch without a usable satellite");
    return;
  }
  auto e = std::make_unique<Epoch>();
  e->serial = next_serial++;
  e->t = ep.time;
  // Clocks: the median code residual per system at the current position.
  for (int sys = 0; sys < kNumGnssSystems; ++sys) {
    std::vector<double> v;
    for (const Row& r : rows)
      if (static_cast<int>(r.o->sat.system) == sys) v.push_back(r.o->code_if_m - r.pred.code_m);
    if (v.empty()) continue;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    e->clock[static_cast<size_t>(sys)] = v[v.size() / 2];
    e->has_clock[static_cast<size_t>(sys)] = true;
    problem->AddParameterBlock(&e->clock[static_cast<size_t>(sys)], 1);
  }
  // Wet delay: a random walk from the previous epoch's (or the a priori model at the start).
  e->zwd = trop.zwd_m;
  double* zwd = &e->zwd;
  problem->AddParameterBlock(zwd, 1);
  if (latest_zwd) {
    const double dt_h = std::max(ep.time - latest_zwd_t, 1e-3) / 3600.0;
    const double sigma = std::max(po.zwd_noise_m_per_sqrt_h * std::sqrt(dt_h), 1e-6);
    add_factor(Kind::ZwdWalk, std::make_unique<fgo::RandomWalkFactor>(sigma), nullptr, {latest_zwd, zwd}, e->serial);
  } else {
    add_factor(Kind::ZwdPrior, std::make_unique<fgo::ScalarPriorFactor>(zwd_apriori, po.zwd_initial_sigma_m), nullptr, {zwd}, e->serial);
  }
  latest_zwd = zwd;
  latest_zwd_t = ep.time;
  for (const Row& r : rows) {
    const IfObservation& o = *r.o;
    Arc& arc = arcs[static_cast<size_t>(o.sat.index())];
    const bool slipped = (r.slip.slip_band1 || r.slip.slip_band2) && !r.slip.has(slip_reason::kNew);
    if (!arc.amb || arc.reset || slipped || r.slip.has(slip_reason::kNew)) {
      if (arc.amb) {
        if (slipped || r.slip.has(slip_reason::kNew)) builder->count_slip(r.slip);
        auto it = ambs.find(arc.amb);
        if (it != ambs.end()) it->second.live = false;
      }
      arc.amb = add_ambiguity(o.phase_if_m - o.code_if_m);
      arc.reset = false;
    }
    auto f = std::make_unique<fgo::PppStaticFactor>(model.get(), geo, o, arc.wind_up, arc.have_wind_up, zenith, r.w);
    arc.last_seen = ep.time;
    arc.wind_up = r.pred.model.wind_up_cycles;
    arc.have_wind_up = true;
    const size_t sys = static_cast<size_t>(o.sat.system);
    add_factor(Kind::Ppp, std::move(f), fgo::make_loss(opt.loss, opt.gnss_loss_sigmas), {p, &e->clock[sys], zwd, arc.amb}, e->serial);
  }
  epochs.push_back(std::move(e));
  const Epoch& newest = *epochs.back();

  const auto t0 = std::chrono::steady_clock::now();
  ceres::Solver::Summary s = solve();
  for (int round = 0; round < 4; ++round) {
    if (outliers(newest) == 0) break;
    s = solve();
  }
  if (s.termination_type == ceres::FAILURE) count(epoch_failures, "window solve failed (window kept)");
  else if (s.termination_type == ceres::NO_CONVERGENCE) count(epoch_failures, "window solve not converged in the iteration / time budget");
  solve_ms_sum += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ++solve_count;
  bool finite = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
  for (const auto& q : epochs) finite = finite && std::isfinite(q->zwd);
  if (!finite) {
    count(epoch_failures, "window solution not finite (graph restarted)");
    warn(to_string(ep.time) + ": static window solution not finite; graph restarted from the next single-point solution");
    restart();
    return;
  }
  // Per system: the satellites whose phase was used.
  int used = 0;
  std::array<int, kNumGnssSystems> per_sys{};
  for (const auto& f : factors)
    if (f->kind == Kind::Ppp && f->epoch == newest.serial) {
      ++used;
      ++per_sys[static_cast<size_t>(static_cast<const fgo::PppStaticFactor*>(f->cost.get())->sat().system)];
    }
  if (used >= 4) {
    const int before = solutions;
    publish_epoch(newest, used);
    if (solutions > before) ++ppp_stats.applied;
    if (solutions > before)
      for (int sy = 0; sy < kNumGnssSystems; ++sy)
        if (per_sys[static_cast<size_t>(sy)] > 0) sat_sum[std::string(1, system_letter(static_cast<GnssSystem>(sy)))] += per_sys[static_cast<size_t>(sy)];
  } else {
    count(epoch_failures, "fewer than 4 usable satellites");
  }
  while (static_cast<int>(epochs.size()) > opt.window_size) {
    std::string why;
    if (!marginalize_oldest(&why)) {
      count(epoch_failures, "marginalisation failed (information of the oldest epoch dropped)");
      warn(to_string(epochs.empty() ? ep.time : epochs.front()->t) + ": marginalisation failed: " + why);
    }
  }
}

FgoStaticEstimator::FgoStaticEstimator(const FgoOptions& fgo, const GnssEstimatorOptions& gnss, const InsGnssInputs& inputs)
    : impl_(std::make_unique<Impl>(*this, fgo, gnss, inputs)) {}

FgoStaticEstimator::~FgoStaticEstimator() = default;

void FgoStaticEstimator::feed(const ObsEpoch& epoch) { impl_->feed(epoch); }

EstimatorStats FgoStaticEstimator::stats() const {
  const Impl& m = *impl_;
  EstimatorStats s;
  s.updaters["fgo_ppp"] = m.ppp_stats;
  s.rejections = m.rejections;
  for (const auto& kv : m.builder->rejections()) s.rejections[kv.first] += kv.second;
  s.input_rejections = m.input_rejections;
  for (const auto& kv : ignored_) s.input_rejections[kv.first] += kv.second;
  s.epoch_failures = m.epoch_failures;
  s.solutions = m.solutions;
  for (const auto& kv : m.sat_sum) s.mean_sats_per_system[kv.first] = m.solutions ? kv.second / m.solutions : 0.0;
  if (m.solve_count > 0) s.timing_ms["epoch_solve_mean_ms"] = m.solve_ms_sum / m.solve_count;
  s.warnings = m.builder->warnings();
  s.warnings.insert(s.warnings.end(), m.warnings.begin(), m.warnings.end());
  return s;
}

}  // namespace gilnav
