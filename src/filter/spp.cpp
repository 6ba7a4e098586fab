#include "gilnav/filter/spp.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "gilnav/core/chi_square.hpp"
#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/ephemeris.hpp"
#include "gilnav/gnss/geometry.hpp"
#include "gilnav/gnss/klobuchar.hpp"
#include "gilnav/gnss/satellite_source.hpp"
#include "gilnav/gnss/signals.hpp"
#include "gilnav/gnss/troposphere.hpp"

namespace gilnav {

std::vector<GnssSystem> parse_systems(const std::vector<std::string>& letters, const std::string& origin, const std::string& key);

void SppOptions::load(Config& cfg) {
  std::vector<std::string> sys;
  for (GnssSystem s : systems) sys.emplace_back(1, system_letter(s));
  cfg.get("spp.systems", sys);
  systems = parse_systems(sys, cfg.origin(), "spp.systems");
  cfg.get("spp.elevation_mask_deg", elevation_mask_deg, 0.0, 90.0);
  cfg.get("spp.ionosphere", ionosphere, {"klobuchar", "iono_free", "auto"});
  cfg.get_positive("spp.code_sigma_m", code_sigma_m);
  cfg.get("spp.iono_model_error", iono_model_error, 0.0, 10.0);
  cfg.get_positive("spp.glonass_sigma_factor", glonass_sigma_factor);
  cfg.get("spp.raim_fde", raim_fde);
  cfg.get("spp.max_exclusions", max_exclusions, 0, 20);
  cfg.get("spp.raim_probability", raim_probability, 0.5, 0.999999);
  cfg.get_positive("spp.max_pdop", max_pdop);
  cfg.get("spp.exclude_sats", exclude_sats);
  for (const auto& s : exclude_sats)
    if (!SatId::parse(s)) throw ConfigError(cfg.origin(), "spp.exclude_sats", "'" + s + "' is not a satellite (e.g. G05)");
}

std::vector<GnssSystem> parse_systems(const std::vector<std::string>& letters, const std::string& origin, const std::string& key) {
  std::vector<GnssSystem> out;
  for (const auto& l : letters) {
    const auto s = l.size() == 1 ? system_from_letter(l[0]) : std::nullopt;
    if (!s || *s == GnssSystem::SBAS || *s == GnssSystem::IRNSS)
      throw ConfigError(origin, key, "'" + l + "' is not a supported system (G, R, E, C, J)");
    if (std::find(out.begin(), out.end(), *s) == out.end()) out.push_back(*s);
  }
  if (out.empty()) throw ConfigError(origin, key, "needs at least one system");
  return out;
}

struct SppSolver::Meas {
  SatId sat;
  SatelliteState st;
  double pr_m = 0.0;          // pseudorange (ionosphere-free or single) corrected for the group delay
  double f1_hz = 0.0;         // frequency of the single-frequency code (iono scaling)
  bool iono_free = false;
  bool active = true;
  size_t out_index = 0;       // index into SppSolution::sats
};

SppSolver::SppSolver(const SppOptions& opt, const SignalPriorities& signals, const SatelliteSource& source,
                     const KlobucharCoefficients& klobuchar)
    : opt_(opt), signals_(signals), source_(source), klobuchar_(klobuchar) {
  for (const auto& s : opt_.exclude_sats)
    if (auto id = SatId::parse(s)) excluded_.push_back(*id);
}

SppSolution SppSolver::solve(const ObsEpoch& epoch, const Eigen::Vector3d* prior) const {
  SppSolution sol;
  sol.t = epoch.time;
  std::vector<Meas> meas;
  meas.reserve(epoch.sats.size());
  for (const SatObs& so : epoch.sats) {
    if (std::find(opt_.systems.begin(), opt_.systems.end(), so.sat.system) == opt_.systems.end()) continue;
    SppSatellite out;
    out.sat = so.sat;
    if (std::find(excluded_.begin(), excluded_.end(), so.sat) != excluded_.end()) {
      out.rejected = "excluded by configuration";
      sol.sats.push_back(out);
      continue;
    }
    const SelectedSignals sig = select_signals(epoch, so, signals_);
    if (!sig.code1) {
      out.rejected = "no code on the first band";
      sol.sats.push_back(out);
      continue;
    }
    Meas m;
    m.sat = so.sat;
    const bool want_if = opt_.ionosphere == "iono_free" || (opt_.ionosphere == "auto" && sig.has_dual_code());
    if (want_if && !sig.has_dual_code()) {
      out.rejected = "no second-band code for the ionosphere-free pair";
      sol.sats.push_back(out);
      continue;
    }
    GpsTime t_tx;
    auto st = state_at_transmission(source_, so.sat, epoch.time, sig.code1->value, &t_tx);
    if (!st) {
      out.rejected = "no orbit/clock";
      sol.sats.push_back(out);
      continue;
    }
    const int k = st->glonass_channel;
    const auto f1 = carrier_frequency_hz(so.sat.system, sig.code1->code.band - '0', k);
    if (!f1) {
      out.rejected = "unknown frequency";
      sol.sats.push_back(out);
      continue;
    }
    m.st = *st;
    m.f1_hz = *f1;
    if (want_if) {
      const auto f2 = carrier_frequency_hz(so.sat.system, sig.code2->code.band - '0', k);
      if (!f2) {
        out.rejected = "unknown frequency";
        sol.sats.push_back(out);
        continue;
      }
      m.pr_m = iono_free_m(sig.code1->value, sig.code2->value, *f1, *f2);
      m.iono_free = true;
    } else {
      m.pr_m = sig.code1->value;
      // IS-GPS-200 20.3.3.3.3.2: the single-frequency user clock is dt - TGD, i.e. P - c TGD.
      if (st->eph) m.pr_m -= kSpeedOfLightMps * broadcast_group_delay_s(*st->eph, sig.code1->code);
    }
    m.out_index = sol.sats.size();
    sol.sats.push_back(out);
    meas.push_back(m);
  }

  Eigen::Vector3d p = prior ? *prior : Eigen::Vector3d::Zero();
  if (!least_squares(meas, epoch.time, p, sol)) return sol;

  // RAIM FDE: while the chi-square test fails, drop the satellite whose exclusion gives the smallest
  // chi-square (trying each), as long as redundancy remains.
  const ChiSquareGate gate(opt_.raim_probability);
  auto redundancy = [&](const std::vector<Meas>& mm) {
    int n = 0;
    std::array<bool, kNumGnssSystems> sys{};
    for (const auto& x : mm)
      if (x.active) ++n, sys[static_cast<int>(x.sat.system)] = true;
    return n - 3 - static_cast<int>(std::count(sys.begin(), sys.end(), true));
  };
  int dof = redundancy(meas);
  sol.raim_passed = dof <= 0 || gate.pass(sol.chi2, dof);
  for (int round = 0; opt_.raim_fde && !sol.raim_passed && round < opt_.max_exclusions && dof >= 2; ++round) {
    double best_chi2 = 1e300;
    int best = -1;
    for (size_t i = 0; i < meas.size(); ++i) {
      if (!meas[i].active) continue;
      std::vector<Meas> trial = meas;
      trial[i].active = false;
      SppSolution s2 = sol;
      Eigen::Vector3d p2 = p;
      if (!least_squares(trial, epoch.time, p2, s2)) continue;
      const double norm = s2.chi2 / std::max(1, redundancy(trial));
      if (norm < best_chi2) best_chi2 = norm, best = static_cast<int>(i);
    }
    if (best < 0) break;
    meas[static_cast<size_t>(best)].active = false;
    sol.sats[meas[static_cast<size_t>(best)].out_index].rejected = "raim";
    sol.excluded.push_back(meas[static_cast<size_t>(best)].sat);
    if (!least_squares(meas, epoch.time, p, sol)) return sol;
    dof = redundancy(meas);
    sol.raim_passed = dof <= 0 || gate.pass(sol.chi2, dof);
  }
  if (sol.pdop > opt_.max_pdop) {
    sol.valid = false;
    sol.failure = "PDOP " + std::to_string(sol.pdop) + " above spp.max_pdop";
  }
  return sol;
}

bool SppSolver::least_squares(std::vector<Meas>& meas, const GpsTime& t, Eigen::Vector3d& p, SppSolution& sol) const {
  // Unknowns: x, y, z, then one clock per system present.
  std::array<int, kNumGnssSystems> col{};
  col.fill(-1);
  int nx = 3;
  for (const auto& m : meas)
    if (m.active && col[static_cast<int>(m.sat.system)] < 0) col[static_cast<int>(m.sat.system)] = nx++;
  std::array<double, kNumGnssSystems> clk{};
  for (int s = 0; s < kNumGnssSystems; ++s)
    if (sol.has_clock[static_cast<size_t>(s)]) clk[static_cast<size_t>(s)] = sol.clock_m[static_cast<size_t>(s)];
  const double mask = opt_.elevation_mask_deg * kDegToRad;
  Eigen::MatrixXd H;
  Eigen::VectorXd v, w;
  sol.valid = false;
  for (int iter = 0; iter < 12; ++iter) {
    const bool have_position = p.norm() > 6.0e6;  // near the Earth's surface: masks and models apply
    const Geodetic g = geodetic_from_ecef(p);
    std::vector<int> rows;
    H.setZero(static_cast<long>(meas.size()), nx);
    v.setZero(static_cast<long>(meas.size()));
    w.setZero(static_cast<long>(meas.size()));
    int n = 0;
    for (size_t i = 0; i < meas.size(); ++i) {
      Meas& m = meas[i];
      SppSatellite& out = sol.sats[m.out_index];
      if (!m.active) continue;
      Eigen::Vector3d los;
      const double rho = geometric_range_m(m.st.p_ecef, p, &los);
      double el = kPi / 2, az = 0.0;
      if (have_position) {
        const AzEl ae = azimuth_elevation(p, m.st.p_ecef);
        el = ae.el_rad;
        az = ae.az_rad;
        if (el < mask) {
          out.rejected = "elevation";
          out.used = false;
          continue;
        }
      }
      double iono = 0.0, tropo = 0.0, var = 0.0;
      const double sin_el = std::max(std::sin(el), 0.05);
      double sigma = opt_.code_sigma_m;
      if (m.sat.system == GnssSystem::GLONASS) sigma *= opt_.glonass_sigma_factor;
      var = sigma * sigma + sigma * sigma / (sin_el * sin_el);
      if (m.iono_free) var *= 9.0;  // IF amplifies code noise by about 3
      if (have_position) {
        const ZenithDelays z = a_priori_zenith_delays(g.lat, g.h);
        const MappingFunctions mf = niell(mjd_from_calendar(calendar_from_gpst(t)), g.lat, g.h, el);
        tropo = z.zhd_m * mf.hydrostatic + z.zwd_m * mf.wet;
        var += std::pow(0.3 / (sin_el + 0.1), 2);
        if (!m.iono_free && klobuchar_.valid) {
          const double l1 = klobuchar_delay_l1_m(klobuchar_.alpha, klobuchar_.beta, g.lat, g.lon, az, el, t);
          iono = l1 * std::pow(freq::kGpsL1Hz / m.f1_hz, 2);
          var += std::pow(opt_.iono_model_error * iono, 2);
        } else if (!m.iono_free) {
          var += 25.0;  // no ionosphere model: a few metres of unmodelled delay
        }
      }
      const int c = col[static_cast<int>(m.sat.system)];
      const double model = rho + clk[static_cast<size_t>(m.sat.system)] - kSpeedOfLightMps * m.st.dt_s + iono + tropo;
      H.row(n).head<3>() = -los.transpose();
      H(n, c) = 1.0;
      v(n) = m.pr_m - model;
      w(n) = 1.0 / var;
      out.el_rad = el;
      out.az_rad = az;
      out.residual_m = v(n);
      out.sigma_m = std::sqrt(var);
      out.used = true;
      out.rejected.clear();
      rows.push_back(static_cast<int>(i));
      ++n;
    }
    // Every clock column needs a satellite; drop empty systems.
    if (n < nx) {
      sol.failure = "too few satellites (" + std::to_string(n) + " for " + std::to_string(nx) + " unknowns)";
      sol.num_used = n;
      return false;
    }
    const Eigen::MatrixXd Hn = H.topRows(n);
    const Eigen::VectorXd vn = v.head(n), wn = w.head(n);
    const Eigen::MatrixXd N = Hn.transpose() * wn.asDiagonal() * Hn;
    Eigen::LDLT<Eigen::MatrixXd> ldlt(N);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 1e-12).all()) {
      sol.failure = "singular geometry";
      return false;
    }
    const Eigen::VectorXd dx = ldlt.solve(Hn.transpose() * (wn.asDiagonal() * vn));
    p += dx.head<3>();
    for (int s = 0; s < kNumGnssSystems; ++s)
      if (col[static_cast<size_t>(s)] >= 0) clk[static_cast<size_t>(s)] += dx(col[static_cast<size_t>(s)]);
    if (!p.allFinite()) {
      sol.failure = "diverged";
      return false;
    }
    if (dx.head<3>().norm() < 1e-4 && have_position) {
      const Eigen::MatrixXd Q = ldlt.solve(Eigen::MatrixXd::Identity(nx, nx));
      sol.cov_ecef = Q.topLeftCorner<3, 3>();
      // Residuals after the final correction: v - H dx.
      const Eigen::VectorXd r = vn - Hn * dx;
      sol.chi2 = r.dot(wn.asDiagonal() * r);
      for (int k = 0; k < n; ++k) sol.sats[meas[static_cast<size_t>(rows[static_cast<size_t>(k)])].out_index].residual_m = r(k);
      // DOPs from the unweighted geometry.
      const Eigen::MatrixXd G = Hn.transpose() * Hn;
      const Eigen::MatrixXd Gi = G.inverse();
      sol.pdop = std::sqrt(Gi.topLeftCorner<3, 3>().trace());
      sol.gdop = std::sqrt(Gi.trace());
      sol.p_ecef = p;
      sol.clock_m = clk;
      for (int s = 0; s < kNumGnssSystems; ++s) sol.has_clock[static_cast<size_t>(s)] = col[static_cast<size_t>(s)] >= 0;
      sol.num_used = n;
      sol.valid = true;
      sol.failure.clear();
      return true;
    }
  }
  sol.failure = "no convergence";
  return false;
}

}  // namespace gilnav
