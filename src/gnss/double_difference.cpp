// GLIO's DD pseudorange and Doppler models; see double_difference.hpp.
#include "gilnav/gnss/double_difference.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <optional>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/strings.hpp"
#include "gilnav/gnss/doppler_velocity.hpp"
#include "gilnav/gnss/geometry.hpp"
#include "gilnav/gnss/signals.hpp"

namespace gilnav {
namespace {

// d rho / d p_rcv of geometric_range_m: -u + w_e / c (-y_s, x_s, 0).
Eigen::RowVector3d range_gradient(const Eigen::Vector3d& p_sat, const Eigen::Vector3d& p_rcv) {
  const double k = wgs84::kOmegaE / kSpeedOfLightMps;
  return -(p_sat - p_rcv).normalized().transpose() + k * Eigen::RowVector3d(-p_sat.y(), p_sat.x(), 0.0);
}

enum class Reject { None, NoCode, MissingAtBase, NoState, BelowMask, NotFinite };

bool usable_code(const std::optional<double>& v) { return v && *v != 0.0; }

}  // namespace

double elevation_variance(double a, double b, double el_rad) {
  const double s = std::max(std::sin(el_rad), 0.05);
  return a * a + b * b / (s * s);
}

int DdEpoch::rows() const {
  int n = 0;
  for (const DdGroup& g : groups) n += g.rows();
  return n;
}

DdEpoch build_double_differences(const ObsEpoch& rover, const ObsEpoch& base, const SatelliteSource& source,
                                 const SignalPriorities& signals, const std::vector<GnssSystem>& systems,
                                 const Eigen::Vector3d& p_base, const Eigen::Vector3d& p_approx, const DdOptions& opt) {
  if (!p_base.allFinite() || p_base.norm() < 1.0e6)
    throw Error(strprintf("double differences: base position [%g, %g, %g] m is not a position on the Earth", p_base.x(), p_base.y(),
                          p_base.z()));
  DdEpoch out;
  out.time = rover.time;
  if (!p_approx.allFinite()) {
    out.notes.push_back("double differences at " + to_string(rover.time) + ": the approximate rover position is not finite");
    return out;
  }
  if (rover.flag > 1 || base.flag > 1) {
    out.notes.push_back(strprintf("double differences at %s: epoch flags %d (rover, line %d) / %d (base, line %d) carry no observations",
                                  to_string(rover.time).c_str(), rover.flag, rover.line, base.flag, base.line));
    return out;
  }
  const double dt = base.time - rover.time;
  if (!(std::abs(dt) <= opt.max_time_diff_s)) {
    out.notes.push_back(strprintf("double differences: rover epoch %s (line %d) and base epoch %s (line %d) are %.6f s apart (limit %g s)",
                                  to_string(rover.time, 6).c_str(), rover.line, to_string(base.time, 6).c_str(), base.line, dt,
                                  opt.max_time_diff_s));
    return out;
  }
  const double mask = opt.elevation_mask_deg * kDegToRad;

  // Both receivers' parts of one satellite on one code.
  auto fill = [&](const SatId& sat, const ObsCode& code, DdSatellite* d) {
    const std::optional<double> pr = rover.value(sat, code);
    if (!usable_code(pr)) return Reject::NoCode;
    const std::optional<double> pb = base.value(sat, code);
    if (!usable_code(pb)) return Reject::MissingAtBase;
    if (!std::isfinite(*pr) || !std::isfinite(*pb)) return Reject::NotFinite;
    GpsTime t_tx;
    const auto sr = state_at_transmission(source, sat, rover.time, *pr, &t_tx);
    const auto sb = state_at_transmission(source, sat, base.time, *pb, &t_tx);
    if (!sr || !sb) return Reject::NoState;
    if (!sr->p_ecef.allFinite() || !sb->p_ecef.allFinite()) return Reject::NotFinite;
    d->sat = sat;
    d->rover_state = *sr;
    d->rover_code_m = *pr;
    d->base_code_m = *pb;
    d->base_range_m = geometric_range_m(sb->p_ecef, p_base);
    d->el_rover_rad = azimuth_elevation(p_approx, sr->p_ecef).el_rad;
    d->el_base_rad = azimuth_elevation(p_base, sb->p_ecef).el_rad;
    if (d->el_rover_rad < mask || d->el_base_rad < mask) return Reject::BelowMask;
    d->sd_var_m2 = elevation_variance(opt.code_sigma_a_m, opt.code_sigma_b_m, d->el_rover_rad) +
                   elevation_variance(opt.code_sigma_a_m, opt.code_sigma_b_m, d->el_base_rad);
    if (!std::isfinite(d->sd_var_m2) || d->sd_var_m2 <= 0.0) return Reject::NotFinite;
    return Reject::None;
  };
  auto count = [&](Reject r) {
    switch (r) {
      case Reject::NoCode: ++out.no_code; break;
      case Reject::MissingAtBase: ++out.missing_at_base; break;
      case Reject::NoState: ++out.no_state; break;
      case Reject::BelowMask: ++out.below_mask; break;
      case Reject::NotFinite: ++out.not_finite; break;
      case Reject::None: break;
    }
  };

  struct Candidate {
    SatId sat;
    ObsCode code;
    DdSatellite d;
    Reject r = Reject::None;
  };
  std::vector<Candidate> cand;
  for (GnssSystem sys : systems) {
    if (sys == GnssSystem::GLONASS || sys == GnssSystem::Unknown) continue;
    cand.clear();
    for (const SatObs& so : rover.sats) {
      if (so.sat.system != sys) continue;
      const SelectedSignals sig = select_signals(rover, so, signals);
      if (!sig.code1) {
        ++out.no_code;
        continue;
      }
      Candidate c;
      c.sat = so.sat;
      c.code = sig.code1->code;
      c.r = fill(so.sat, c.code, &c.d);
      cand.push_back(c);
    }
    // Reference: the highest rover elevation among the satellites usable on their own code.
    int iref = -1;
    for (size_t i = 0; i < cand.size(); ++i)
      if (cand[i].r == Reject::None && (iref < 0 || cand[i].d.el_rover_rad > cand[static_cast<size_t>(iref)].d.el_rover_rad))
        iref = static_cast<int>(i);
    if (iref < 0) {
      for (const Candidate& c : cand) count(c.r);
      continue;
    }
    DdGroup g;
    g.system = sys;
    g.code = cand[static_cast<size_t>(iref)].code;
    g.ref = cand[static_cast<size_t>(iref)].d;
    for (size_t i = 0; i < cand.size(); ++i) {
      if (static_cast<int>(i) == iref) continue;
      Candidate& c = cand[i];
      if (c.code != g.code) c.r = fill(c.sat, g.code, &c.d);  // the reference's code, else biases remain
      if (c.r == Reject::None)
        g.sats.push_back(c.d);
      else
        count(c.r);
    }
    if (g.sats.empty()) {
      ++out.single_satellite;
      continue;
    }
    const Eigen::Index n = g.rows();
    g.z_m.resize(n);
    g.cov_m2 = Eigen::MatrixXd::Constant(n, n, g.ref.sd_var_m2);
    const double sd_ref = g.ref.rover_code_m - g.ref.base_code_m;
    for (Eigen::Index i = 0; i < n; ++i) {
      const DdSatellite& s = g.sats[static_cast<size_t>(i)];
      g.z_m(i) = (s.rover_code_m - s.base_code_m) - sd_ref;
      g.cov_m2(i, i) += s.sd_var_m2;
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(g.cov_m2);
    if (llt.info() != Eigen::Success || !g.z_m.allFinite()) {
      out.notes.push_back(strprintf("double differences at %s: %s rows not usable (covariance not positive definite or values not finite)",
                                    to_string(rover.time).c_str(), system_name(sys)));
      out.not_finite += static_cast<int>(n);
      continue;
    }
    g.sqrt_info = llt.matrixL().solve(Eigen::MatrixXd::Identity(n, n));
    out.groups.push_back(std::move(g));
  }
  return out;
}

void dd_residuals(const DdGroup& g, const Eigen::Vector3d& p, Eigen::VectorXd* r, Eigen::Matrix<double, Eigen::Dynamic, 3>* J) {
  const Eigen::Index n = g.rows();
  r->resize(n);
  if (J) J->resize(n, 3);
  const Eigen::Vector3d& pw = g.ref.rover_state.p_ecef;
  const double h_ref = geometric_range_m(pw, p) - g.ref.base_range_m;
  const Eigen::RowVector3d dh_ref = J ? range_gradient(pw, p) : Eigen::RowVector3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const DdSatellite& s = g.sats[static_cast<size_t>(i)];
    (*r)(i) = g.z_m(i) - ((geometric_range_m(s.rover_state.p_ecef, p) - s.base_range_m) - h_ref);
    if (J) J->row(i) = -(range_gradient(s.rover_state.p_ecef, p) - dh_ref);
  }
}

void dd_whitened_residuals(const DdGroup& g, const Eigen::Vector3d& p, Eigen::VectorXd* r, Eigen::Matrix<double, Eigen::Dynamic, 3>* J) {
  dd_residuals(g, p, r, J);
  const auto L_inv = g.sqrt_info.triangularView<Eigen::Lower>();
  *r = L_inv * *r;
  if (J) *J = L_inv * *J;
}

std::vector<RangeRateRow> doppler_rows(const ObsEpoch& rover, const SatelliteSource& source, const SignalPriorities& signals,
                                     const std::vector<GnssSystem>& systems, const Eigen::Vector3d& p_approx, const DdOptions& opt,
                                     RangeRateRowCounts* counts) {
  std::vector<RangeRateRow> rows;
  RangeRateRowCounts c;
  if (!p_approx.allFinite() || rover.flag > 1) {
    if (counts) *counts = c;
    return rows;
  }
  const double mask = opt.elevation_mask_deg * kDegToRad;
  for (const SatObs& so : rover.sats) {
    if (so.sat.system == GnssSystem::GLONASS) continue;
    if (std::find(systems.begin(), systems.end(), so.sat.system) == systems.end()) continue;
    const SelectedSignals sig = select_signals(rover, so, signals);
    const ObsSignal* dop = sig.code1 ? first_band_doppler(rover, so, sig) : nullptr;
    if (!dop || dop->value == 0.0) {
      ++c.no_doppler;
      continue;
    }
    const auto f = carrier_frequency_hz(so.sat.system, dop->code.band - '0');
    if (!f) {
      ++c.no_doppler;
      continue;
    }
    if (!std::isfinite(dop->value) || !std::isfinite(sig.code1->value)) {
      ++c.not_finite;
      continue;
    }
    GpsTime t_tx;
    const auto st = state_at_transmission(source, so.sat, rover.time, sig.code1->value, &t_tx);
    if (!st) {
      ++c.no_state;
      continue;
    }
    if (!st->p_ecef.allFinite() || !st->v_ecef.allFinite() || !std::isfinite(st->ddt_s_s)) {
      ++c.not_finite;
      continue;
    }
    RangeRateRow row;
    row.sat = so.sat;
    row.state = *st;
    row.rdot_obs_m_s = -wavelength_m(*f) * dop->value;
    row.el_rad = azimuth_elevation(p_approx, st->p_ecef).el_rad;
    if (row.el_rad < mask) {
      ++c.below_mask;
      continue;
    }
    row.sigma_m_s = std::sqrt(elevation_variance(opt.doppler_sigma_a_m_s, opt.doppler_sigma_b_m_s, row.el_rad));
    if (!(row.sigma_m_s > 0.0) || !std::isfinite(row.sigma_m_s)) {
      ++c.not_finite;
      continue;
    }
    rows.push_back(row);
  }
  if (counts) *counts = c;
  return rows;
}

double doppler_residual(const RangeRateRow& row, const Eigen::Vector3d& p, const Eigen::Vector3d& v, double drift_m_s, Eigen::RowVector3d* d_v,
                        double* d_drift, Eigen::RowVector3d* d_p) {
  const RangeRatePrediction pr = predict_range_rate(row.state, p, v);
  if (d_v) *d_v = -pr.d_v_rcv.transpose();
  if (d_drift) *d_drift = -1.0;
  if (d_p) *d_p = -pr.d_p_rcv.transpose();
  return row.rdot_obs_m_s - (pr.rdot_m_s + drift_m_s);
}

}  // namespace gilnav
