#include "gilnav/filter/gnss_estimator.hpp"

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/filter/ppp_filter.hpp"
#include "gilnav/io/rinex_obs.hpp"

namespace gilnav {
namespace {

TrajectoryEpoch to_epoch(const SppSolution& s) {
  TrajectoryEpoch e;
  e.t = s.t;
  e.p_ecef = s.p_ecef;
  const Geodetic g = geodetic_from_ecef(s.p_ecef);
  const Eigen::Matrix3d R = R_enu_ecef(g.lat, g.lon);
  e.sd_enu = (R * s.cov_ecef * R.transpose()).diagonal().cwiseMax(0.0).cwiseSqrt();
  e.status = SolutionStatus::Single;
  e.num_sats = s.num_used;
  return e;
}

}  // namespace

GnssEstimator::GnssEstimator(const GnssEstimatorOptions& opt, const SatelliteSource& broadcast, const KlobucharCoefficients& klobuchar,
                             const SatelliteSource* precise_source, const AntennaSet* antennas, const BiasSet* biases,
                             const RinexObsHeader& header)
    : opt_(opt), spp_(opt.spp, opt.signals, broadcast, klobuchar) {
  if (opt_.mode != "spp" && opt_.mode != "ppp_static" && opt_.mode != "ppp_kinematic")
    throw Error("GnssEstimator: unknown mode '" + opt_.mode + "' (spp, ppp_static, ppp_kinematic)");
  if (opt_.mode != "spp") {
    if (!precise_source) throw Error("mode " + opt_.mode + " needs precise orbits and clocks (input.sp3)");
    ppp_ = std::make_unique<PppFilter>(opt_.ppp, opt_.signals, *precise_source, antennas, biases, header, opt_.mode == "ppp_static");
  }
  if (opt_.p_b_antenna_m.head<2>().norm() > 0.0)
    warnings_.push_back("extrinsics.p_b_antenna_m: the horizontal lever arm is not applied by the GNSS-only mode " + opt_.mode +
                        " (no attitude); positions are those of the antenna shifted vertically");
}

GnssEstimator::~GnssEstimator() = default;

void GnssEstimator::feed(const ObsEpoch& ep) {
  spp_.solve_into(ep, last_p_ ? &*last_p_ : nullptr, spp_sol_);
  std::optional<TrajectoryEpoch> out;
  std::map<std::string, int> used;
  if (!ppp_) {
    for (const auto& sat : spp_sol_.sats) {
      if (sat.used) ++used[std::string(1, system_letter(sat.sat.system))];
      else if (sat.rejected[0] != '\0') ++rejections_[sat.rejected];
    }
    if (spp_sol_.valid) out = to_epoch(spp_sol_);
    else ++failures_[spp_sol_.failure.empty() ? "unknown" : spp_sol_.failure];
  } else {
    out = ppp_->feed(ep, spp_sol_.valid ? &spp_sol_ : nullptr);
    if (!out) ++failures_[ppp_->last_failure()];
    used = ppp_->last_used_per_system();
  }
  if (!out) return;
  last_p_ = out->p_ecef;
  // Antenna -> IMU point for a level vehicle: the body z axis is the local down.
  const double lz = opt_.p_b_antenna_m.z();
  if (lz != 0.0) {
    const Geodetic g = geodetic_from_ecef(out->p_ecef);
    const Eigen::Vector3d up = R_enu_ecef(g.lat, g.lon).row(2).transpose();
    out->p_ecef += lz * up;
  }
  ++solutions_;
  for (const auto& kv : used) sat_sum_[kv.first] += kv.second;
  publish(*out);
}

EstimatorStats GnssEstimator::stats() const {
  EstimatorStats s;
  s.rejections = rejections_;
  if (ppp_)
    for (const auto& kv : ppp_->rejections()) s.rejections[kv.first] += kv.second;
  s.epoch_failures = failures_;
  s.input_rejections = ignored_;
  s.solutions = solutions_;
  for (const auto& kv : sat_sum_) s.mean_sats_per_system[kv.first] = solutions_ ? kv.second / solutions_ : 0.0;
  if (ppp_) {
    const std::vector<std::string> w = ppp_->warnings();
    s.warnings.insert(s.warnings.end(), w.begin(), w.end());
  }
  s.warnings.insert(s.warnings.end(), warnings_.begin(), warnings_.end());
  return s;
}

}  // namespace gilnav
