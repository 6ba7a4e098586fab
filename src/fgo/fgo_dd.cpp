// FgoEstimator's GNSS keyframes with GLIO's factors (fgo.factors.gnss dd): the double-differenced
// pseudoranges of the rover epoch against the base station's epoch of the same time (one residual block per
// system, the full DD covariance; base position fixed), and the Doppler of each satellite with a receiver
// clock drift per GNSS keyframe (a random walk between them). Models: gnss/double_difference.hpp; factors:
// src/fgo/dd_factors.hpp.
#include <ceres/loss_function.h>

#include <cmath>

#include "dd_factors.hpp"
#include "fgo_impl.hpp"
#include "gilnav/gnss/double_difference.hpp"
#include "gilnav/ins/earth_model.hpp"
#include "gilnav/io/base_obs_buffer.hpp"

namespace gilnav {

using fgo::FactorKind;
using fgo::Keyframe;

void FgoEstimator::Impl::dd_keyframe(const ObsEpoch& ep) {
  Keyframe& kf = keyframe_now();
  const NavState nav = kf.nav();
  const Eigen::Vector3d p_ant = nav.p_ecef + nav.R_e_b * ins.p_b_antenna_m;
  DdOptions o;
  o.elevation_mask_deg = ins.ppp.elevation_mask_deg;
  o.code_sigma_b_m = opt.dd_code_sigma_m;
  o.doppler_sigma_b_m_s = opt.dd_doppler_sigma_m_s;
  auto loss = [&] { return fgo::make_loss(opt.loss, opt.gnss_loss_sigmas); };
  int rows = 0;
  if (const ObsEpoch* b = base->at(ep.time)) {
    DdEpoch dd = build_double_differences(ep, *b, *gnss.broadcast, ins.signals, ins.ppp.systems, p_base, p_ant, o);
    for (const std::string& n : dd.notes) warn(to_string(ep.time) + ": " + n);
    for (DdGroup& g : dd.groups) {
      rows += static_cast<int>(g.sats.size());
      graph->add_factor(FactorKind::Dd,
                        std::make_unique<fgo::DdPseudorangeFactor>(std::move(g), ins.p_b_antenna_m), loss(), {kf.pose}, kf.id);
    }
  } else {
    count(epoch_failures, "gnss epoch without a base epoch of the same time (no double differences)");
  }
  if (opt.dd_doppler) {
    RangeRateRowCounts counts;
    const std::vector<RangeRateRow> dr = doppler_rows(ep, *gnss.broadcast, ins.signals, ins.ppp.systems, p_ant, o, &counts);
    if (!dr.empty()) {
      // The body rate w.r.t. ECEF from the last IMU record (the lever arm's share of the antenna velocity).
      Eigen::Vector3d w_eb_b = Eigen::Vector3d::Zero();
      if (have_raw && last_raw.dt > 0.0)
        w_eb_b = (last_raw.dtheta_b / last_raw.dt - nav.b_g) - nav.R_e_b.transpose() * w_ie_ecef();
      double* drift = graph->add_aux(latest_drift ? *latest_drift : 0.0, true);
      if (latest_drift) {
        const double sigma = opt.dd_clock_drift_noise_m_s_per_sqrt_s * std::sqrt(std::max(ep.time - latest_drift_t, 1e-3));
        graph->add_factor(FactorKind::ZwdWalk, std::make_unique<fgo::RandomWalkFactor>(sigma), nullptr, {latest_drift, drift}, kf.id);
        graph->set_live(latest_drift, false);
      }
      latest_drift = drift;
      latest_drift_t = ep.time;
      for (const RangeRateRow& row : dr)
        graph->add_factor(FactorKind::Dd, std::make_unique<fgo::DopplerFactor>(row, ins.p_b_antenna_m, w_eb_b), loss(),
                          {kf.pose, kf.sb, drift}, kf.id);
      rows += static_cast<int>(dr.size());
    }
  }
  if (rows == 0) {
    count(epoch_failures, "gnss epoch without a usable double difference or Doppler");
    after_keyframe(kf);
    return;
  }
  kf.gnss = true;
  kf.num_sats = rows;
  have_gnss = true;
  last_gnss_t = ep.time;
  aided_status = SolutionStatus::Dgps;
  ++updaters["dd"].applied;
  after_keyframe(kf);
}

}  // namespace gilnav
