// FgoEstimator's GNSS keyframes: the EKF's ionosphere-free code and phase as factors (one ambiguity per
// satellite arc, a clock per system, a random-walk wet delay), or position fixes; the post-fit test.
#include <algorithm>
#include <cmath>

#include <ceres/loss_function.h>

#include "fgo_impl.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/gnss/troposphere.hpp"

namespace gilnav {

using fgo::FactorKind;
using fgo::Keyframe;

namespace {
struct Row {
  const IfObservation* o;
  IfPrediction pred;
  IfWeights w;
  SlipResult slip;
};
}  // namespace

void FgoEstimator::Impl::gnss_keyframe(const ObsEpoch& ep) {
  Keyframe& kf = keyframe_now();
  const NavState nav = kf.nav();
  const Eigen::Vector3d lever = nav.R_e_b * ins.p_b_antenna_m;
  const Eigen::Vector3d p_marker = nav.p_ecef + lever;
  const PppEpochGeometry geo = model->begin_epoch(ep.time, p_marker);
  const Geodetic g = geodetic_from_ecef(p_marker);
  ZenithDelays zenith = a_priori_zenith_delays(g.lat, g.h);
  const double zwd_apriori = zenith.zwd_m;
  zenith.zwd_m = 0.0;  // the wet delay is the graph's
  TroposphereState trop;
  trop.zwd_m = latest_zwd ? *latest_zwd : zwd_apriori;
  // Arcs unseen for longer than the gap limit end.
  for (Arc& a : arcs)
    if (a.amb && ep.time - a.last_seen > ins.ppp.max_gap_s) {
      graph->set_live(a.amb, false);
      a.amb = nullptr;
      a.have_wind_up = false;
    }
  builder->collect(ep, &collected);
  std::vector<Row> rows;
  rows.reserve(collected.size());
  for (IfObservation& o : collected) {
    Arc& arc = arcs[static_cast<size_t>(o.sat.index())];
    const PppSatelliteInput in = PppObservationBuilder::model_input(o, arc.wind_up, arc.have_wind_up);
    Row r{&o, {}, {}, {}};
    if (!predict_iono_free(*model, geo, in, p_marker, &nav.R_e_b, zenith, trop, 0.0, &r.pred)) {
      builder->count(PppObservationBuilder::kModel);
      continue;
    }
    if (!builder->accept(o, r.pred.model, &r.w, &r.slip)) continue;
    rows.push_back(r);
  }
  if (rows.empty()) {
    count(epoch_failures, "gnss epoch without a usable satellite");
    after_keyframe(kf);
    return;
  }
  // Clocks: the median code residual per system at the predicted position.
  for (int sys = 0; sys < kNumGnssSystems; ++sys) {
    std::vector<double> v;
    for (const Row& r : rows)
      if (static_cast<int>(r.o->sat.system) == sys) v.push_back(r.o->code_if_m - r.pred.code_m);
    if (v.empty()) continue;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    graph->add_clock_block(kf, sys, v[v.size() / 2]);
  }
  // Wet delay: a new block, a random walk from the previous one (or the a priori model at the start).
  double* zwd = graph->add_aux(trop.zwd_m, true);
  if (latest_zwd) {
    const double dt_h = std::max(ep.time - latest_zwd_t, 1e-3) / 3600.0;
    const double sigma = std::max(ins.ppp.zwd_noise_m_per_sqrt_h * std::sqrt(dt_h), 1e-6);
    graph->add_factor(FactorKind::ZwdWalk, std::make_unique<fgo::RandomWalkFactor>(sigma), nullptr, {latest_zwd, zwd}, kf.id);
    graph->set_live(latest_zwd, false);
  } else {
    graph->add_factor(FactorKind::ZwdPrior, std::make_unique<fgo::ScalarPriorFactor>(zwd_apriori, ins.ppp.zwd_initial_sigma_m), nullptr,
                      {zwd}, kf.id);
  }
  kf.zwd = zwd;
  latest_zwd = zwd;
  latest_zwd_t = ep.time;
  for (const Row& r : rows) {
    const IfObservation& o = *r.o;
    Arc& arc = arcs[static_cast<size_t>(o.sat.index())];
    const bool slipped = (r.slip.slip_band1 || r.slip.slip_band2) && !r.slip.has(slip_reason::kNew);
    if (!arc.amb || arc.reset || slipped || r.slip.has(slip_reason::kNew)) {
      if (arc.amb) {
        if (slipped || r.slip.has(slip_reason::kNew)) builder->count_slip(r.slip);
        graph->set_live(arc.amb, false);
      }
      arc.amb = graph->add_aux(o.phase_if_m - o.code_if_m, true);
      arc.reset = false;
    }
    auto f = std::make_unique<fgo::PppFactor>(model.get(), geo, o, arc.wind_up, arc.have_wind_up, zenith, ins.p_b_antenna_m, r.w);
    arc.last_seen = ep.time;
    arc.wind_up = r.pred.model.wind_up_cycles;
    arc.have_wind_up = true;
    const size_t sys = static_cast<size_t>(o.sat.system);
    graph->add_factor(FactorKind::Ppp, std::move(f), fgo::make_loss(opt.loss, opt.gnss_loss_sigmas), {kf.pose, &kf.clock[sys], zwd, arc.amb},
                      kf.id);
  }
  kf.gnss = true;
  kf.num_sats = static_cast<int>(rows.size());
  have_gnss = true;
  last_gnss_t = ep.time;
  aided_status = SolutionStatus::Ppp;
  ++updaters["ppp"].applied;
  after_keyframe(kf);
}

int FgoEstimator::Impl::gnss_outliers(Keyframe& kf) {
  if (!kf.gnss) return 0;
  fgo::FactorRec* worst = nullptr;
  double worst_w = opt.gnss_outlier_sigmas;
  bool worst_phase = false;
  int n = 0;
  for (auto& f : graph->factors()) {
    if (f->kind != FactorKind::Ppp || f->keyframe != kf.id || f->excluded) continue;
    ++n;
    double w = 0.0;
    bool phase = false;
    if (!fgo::ppp_post_fit_weight(*static_cast<const fgo::PppFactor*>(f->cost.get()), f->blocks.data(), &w, &phase)) continue;
    if (w > worst_w) {
      worst_w = w;
      worst = f.get();
      worst_phase = phase;
    }
  }
  if (!worst || n < 5) return 0;  // with fewer the test has no redundancy to speak of
  const auto* pf = static_cast<const fgo::PppFactor*>(worst->cost.get());
  graph->exclude(*worst);
  if (worst_phase) {
    arcs[static_cast<size_t>(pf->sat().index())].reset = true;  // an undetected slip: the next epoch restarts the arc
    count(rejections, "fgo post-fit phase outlier (factor removed, arc restarted)");
  } else {
    count(rejections, "fgo post-fit code outlier (factor removed)");
  }
  --kf.num_sats;
  return 1;
}

void FgoEstimator::Impl::position_keyframe(const PositionFix& fix) {
  if (!fix.p_ecef.allFinite() || !fix.cov_ecef.allFinite() || !(fix.cov_ecef.diagonal().minCoeff() > 0.0)) {
    count(input_rejections, "position fix with a non-finite value or a non-positive variance");
    return;
  }
  Keyframe& kf = keyframe_now();
  graph->add_factor(FactorKind::Position, std::make_unique<fgo::PositionFactor>(fix.p_ecef, fix.cov_ecef, ins.p_b_antenna_m),
                    fgo::make_loss(opt.loss, opt.gnss_loss_sigmas), {kf.pose}, kf.id);
  kf.gnss = true;
  kf.num_sats = fix.num_sats;
  have_gnss = true;
  last_gnss_t = fix.t;
  aided_status = fix.status == SolutionStatus::None ? SolutionStatus::Single : fix.status;
  ++updaters["position"].applied;
  after_keyframe(kf);
}

}  // namespace gilnav
