#include "gilnav/gnss/doppler_velocity.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/signals.hpp"
#include "gilnav/io/rinex_obs.hpp"

namespace gilnav {
namespace {
constexpr double kOmegaEarth = 7.2921151467e-5;  // WGS84 [rad/s]
}  // namespace

RangeRatePrediction predict_range_rate(const SatelliteState& sat, const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  RangeRatePrediction out;
  const Eigen::Vector3d d = sat.p_ecef - p;
  const Eigen::Vector3d u = d.normalized();
  const double sagnac_rate = kOmegaEarth / kSpeedOfLightMps *
                             (sat.v_ecef.x() * p.y() + sat.p_ecef.x() * v.y() - sat.v_ecef.y() * p.x() - sat.p_ecef.y() * v.x());
  out.rdot_m_s = u.dot(sat.v_ecef - v) - kSpeedOfLightMps * sat.ddt_s_s + sagnac_rate;
  const double k = kOmegaEarth / kSpeedOfLightMps;
  out.d_v_rcv = -u + k * Eigen::Vector3d(-sat.p_ecef.y(), sat.p_ecef.x(), 0.0);
  out.d_p_rcv = -(Eigen::Matrix3d::Identity() - u * u.transpose()) * (sat.v_ecef - v) / d.norm() +
                k * Eigen::Vector3d(-sat.v_ecef.y(), sat.v_ecef.x(), 0.0);
  const Geodetic g = geodetic_from_ecef(p);
  out.el_rad = std::asin(std::clamp((R_enu_ecef(g.lat, g.lon) * u).z(), -1.0, 1.0));
  return out;
}

const ObsSignal* first_band_doppler(const ObsEpoch& epoch, const SatObs& so, const SelectedSignals& sig) {
  if (!sig.code1) return nullptr;
  const ObsSignal* best = nullptr;
  int best_rank = -1;  // 2: usable with the code's attribute, 1: usable, 0: unusable
  for (const ObsSignal* s = epoch.begin(so); s != epoch.end(so); ++s) {
    if (s->code.type != 'D' || s->code.band != sig.code1->code.band) continue;
    const int rank = usable_doppler(*s) ? (s->code.attr == sig.code1->code.attr ? 2 : 1) : 0;
    if (rank > best_rank) best = s, best_rank = rank;
  }
  return best;
}

std::optional<DopplerVelocity> solve_doppler_velocity(const ObsEpoch& epoch, const SatelliteSource& source,
                                                      const SignalPriorities& signals, const Eigen::Vector3d& p,
                                                      const std::vector<GnssSystem>& systems, const DopplerVelocityOptions& opt) {
  struct Row {
    SatelliteState st;
    double rdot_obs;  // -lambda D
    double var;
  };
  std::vector<Row> rows;
  rows.reserve(epoch.sats.size());
  for (const SatObs& so : epoch.sats) {
    if (std::find(systems.begin(), systems.end(), so.sat.system) == systems.end()) continue;
    if (so.sat.system == GnssSystem::GLONASS) continue;  // FDMA frequency per channel: not handled here
    const SelectedSignals sig = select_signals(epoch, so, signals);
    if (!sig.code1) continue;
    const ObsSignal* dop = first_band_doppler(epoch, so, sig);
    if (!dop || !usable_doppler(*dop)) continue;
    const auto f = carrier_frequency_hz(so.sat.system, dop->code.band - '0');
    if (!f) continue;
    GpsTime t_tx;
    const auto st = state_at_transmission(source, so.sat, epoch.time, sig.code1->value, &t_tx);
    if (!st) continue;
    const RangeRatePrediction pr = predict_range_rate(*st, p, Eigen::Vector3d::Zero());
    if (pr.el_rad < opt.elevation_mask_deg * kDegToRad) continue;
    const double s = std::max(std::sin(pr.el_rad), 0.05);
    rows.push_back({*st, -wavelength_m(*f) * dop->value, opt.doppler_sigma_m_s * opt.doppler_sigma_m_s * (1.0 + 1.0 / (s * s))});
  }
  std::vector<char> use(rows.size(), 1);
  DopplerVelocity out;
  for (;;) {
    int n = 0;
    for (char u : use) n += u;
    if (n < std::max(opt.min_satellites, 4)) return std::nullopt;
    Eigen::Vector4d x = Eigen::Vector4d::Zero();
    Eigen::Matrix4d N;
    for (int it = 0; it < 3; ++it) {  // the Sagnac term depends on v: one extra pass is plenty
      N.setZero();
      Eigen::Vector4d b = Eigen::Vector4d::Zero();
      for (size_t i = 0; i < rows.size(); ++i) {
        if (!use[i]) continue;
        const RangeRatePrediction pr = predict_range_rate(rows[i].st, p, x.head<3>());
        Eigen::Vector4d h;
        h << pr.d_v_rcv, 1.0;
        const double r = rows[i].rdot_obs - (pr.rdot_m_s + x(3));
        N += h * h.transpose() / rows[i].var;
        b += h * r / rows[i].var;
      }
      const Eigen::LDLT<Eigen::Matrix4d> ldlt(N);
      if (ldlt.info() != Eigen::Success) return std::nullopt;
      x += ldlt.solve(b);
    }
    // Normalised residuals; remove the worst beyond the threshold and solve again.
    double worst = 0.0;
    size_t iw = rows.size();
    for (size_t i = 0; i < rows.size(); ++i) {
      if (!use[i]) continue;
      const RangeRatePrediction pr = predict_range_rate(rows[i].st, p, x.head<3>());
      const double r = rows[i].rdot_obs - (pr.rdot_m_s + x(3));
      const double w = std::abs(r) / std::sqrt(rows[i].var);
      if (w > worst) worst = w, iw = i;
    }
    if (iw == rows.size() || worst <= opt.outlier_sigma_factor) {
      const Eigen::Matrix4d C = N.inverse();
      out.v_ecef = x.head<3>();
      out.cov_v_ecef = C.topLeftCorner<3, 3>();
      out.drift_m_s = x(3);
      out.num_used = n;
      if (!out.v_ecef.allFinite() || !out.cov_v_ecef.allFinite()) return std::nullopt;
      return out;
    }
    use[iw] = 0;
    ++out.num_rejected;
  }
}

}  // namespace gilnav
