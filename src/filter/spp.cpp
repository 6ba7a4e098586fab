#include "gilnav/filter/spp.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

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
#include "spp_meas.hpp"

namespace gilnav {

std::vector<GnssSystem> parse_systems(const std::vector<std::string>& letters, const std::string& origin, const std::string& key);

void SppOptions::load(Config& cfg) {
  std::vector<std::string> sys;
  for (GnssSystem s : systems) sys.emplace_back(1, system_letter(s));
  cfg.get("spp.systems", sys);
  systems = parse_systems(sys, cfg.origin(), "spp.systems");
  cfg.get("spp.elevation_mask_deg", elevation_mask_deg, 0.0, 90.0);
  cfg.get("spp.ionosphere", ionosphere, {"klobuchar", "iono_free", "auto"});
  cfg.get("spp.weighting", weighting, {"elevation", "cn0", "elevation_cn0"});
  cfg.get_positive("spp.code_sigma_m", code_sigma_m);
  cfg.get("spp.cn0_ref_dbhz", cn0_ref_dbhz, 10.0, 70.0);
  cfg.get("spp.cn0_scale_db", cn0_scale_db, 1.0, 100.0);
  cfg.get("spp.cn0_mask_dbhz", cn0_mask_dbhz, 0.0, 70.0);
  cfg.get("spp.iono_model_error", iono_model_error, 0.0, 10.0);
  cfg.get("spp.iono_unmodelled_sigma_m", iono_unmodelled_sigma_m, 0.0, 100.0);
  cfg.get_positive("spp.glonass_sigma_factor", glonass_sigma_factor);
  cfg.get_positive("spp.iono_free_noise_factor", iono_free_noise_factor);
  cfg.get("spp.troposphere_sigma_m", troposphere_sigma_m, 0.0, 100.0);
  cfg.get("spp.raim_fde", raim_fde);
  cfg.get("spp.raim_method", raim_method, {"trial", "normalized_residual", "positive_residual"});
  cfg.get("spp.max_exclusions", max_exclusions, 0, 30);
  cfg.get("spp.min_redundancy", min_redundancy, 1, 30);
  cfg.get("spp.raim_probability", raim_probability, 0.5, 0.999999);
  cfg.get("spp.max_unit_weight_sigma", max_unit_weight_sigma, 0.0, 1e6);
  cfg.get("spp.reject_raim_failure", reject_raim_failure);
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

namespace {

constexpr double kEarthRadiusIonoRatio = 6371.0 / (6371.0 + 350.0);

}  // namespace

SppSolver::SppSolver(const SppOptions& opt, const SignalPriorities& signals, const SatelliteSource& source,
                     const KlobucharCoefficients& klobuchar)
    : opt_(opt), signals_(signals), source_(source), klobuchar_(klobuchar), raim_gate_(opt.raim_probability) {
  for (const auto& s : opt_.exclude_sats)
    if (auto id = SatId::parse(s)) excluded_.push_back(*id);
}

SppSolver::~SppSolver() = default;

SppSolution SppSolver::solve(const ObsEpoch& epoch, const Eigen::Vector3d* prior) const {
  SppSolution sol;
  solve_into(epoch, prior, sol);
  return sol;
}

void SppSolver::solve_into(const ObsEpoch& epoch, const Eigen::Vector3d* prior, SppSolution& sol) const {
  // A fresh solution, the buffers kept.
  sol.valid = false;
  sol.raim_passed = false;
  sol.failure.clear();
  sol.t = epoch.time;
  sol.p_ecef.setZero();
  sol.clock_m.fill(0.0);
  sol.has_clock.fill(false);
  sol.cov_ecef.setZero();
  sol.pdop = sol.gdop = sol.chi2 = 0.0;
  sol.num_used = 0;
  sol.sats.clear();
  sol.excluded.clear();
  std::vector<Meas>& meas = meas_;
  meas.clear();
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
    m.cn0_dbhz = code_cn0_dbhz(epoch, so, sig.code1->code);
    out.cn0_dbhz = m.cn0_dbhz;
    if (opt_.cn0_mask_dbhz > 0.0 && m.cn0_dbhz > 0.0 && m.cn0_dbhz < opt_.cn0_mask_dbhz) {
      out.rejected = "cn0";
      sol.sats.push_back(out);
      continue;
    }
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

  const Eigen::Vector3d p_start = prior ? *prior : Eigen::Vector3d::Zero();
  Eigen::Vector3d p = p_start;
  before_ = sol;
  if (!least_squares(meas, epoch.time, p, sol)) {
    // One grossly wrong range (a damaged ephemeris, a code blunder) can keep the iteration from
    // converging at all, so that the residual-based FDE below never runs: try without each satellite.
    if (!opt_.raim_fde || !exclude_for_convergence(meas, epoch.time, p_start, before_, p, sol)) return;
  }

  if (!fault_exclusion(meas, epoch.time, p, sol)) return;
  if (sol.pdop > opt_.max_pdop) {
    sol.valid = false;
    sol.failure = "PDOP above spp.max_pdop";
    return;
  }
  if (opt_.reject_raim_failure && !sol.raim_passed) {
    sol.valid = false;
    sol.failure = "chi-square test failed after FDE";
    return;
  }
  const int dof = sol.num_used - 3 - static_cast<int>(std::count(sol.has_clock.begin(), sol.has_clock.end(), true));
  if (opt_.max_unit_weight_sigma > 0.0 && dof > 0 && std::sqrt(sol.chi2 / dof) > opt_.max_unit_weight_sigma) {
    sol.valid = false;
    sol.failure = "unit-weight sigma above spp.max_unit_weight_sigma";
  }
}

double SppSolver::measurement_variance(const Meas& m, double el_rad) const {
  const double sin_el = std::max(std::sin(el_rad), 0.05);
  double sigma = opt_.code_sigma_m;
  if (m.sat.system == GnssSystem::GLONASS) sigma *= opt_.glonass_sigma_factor;
  const double elev_shape = 1.0 + 1.0 / (sin_el * sin_el);
  const double cn0 = m.cn0_dbhz > 0.0 ? m.cn0_dbhz : opt_.cn0_ref_dbhz;
  const double cn0_shape = std::pow(10.0, (opt_.cn0_ref_dbhz - cn0) / opt_.cn0_scale_db);
  double var = sigma * sigma;
  if (opt_.weighting == "elevation") var *= elev_shape;
  else if (opt_.weighting == "cn0") var *= cn0_shape;
  else var *= elev_shape * cn0_shape;
  if (m.iono_free) var *= opt_.iono_free_noise_factor * opt_.iono_free_noise_factor;
  // Troposphere model error, growing at low elevation (SppOptions::troposphere_sigma_m).
  var += std::pow(opt_.troposphere_sigma_m / (sin_el + 0.1), 2);
  return var;
}

namespace {
// The least squares' matrices with their storage inside (no heap per epoch): at most kSppMaxMeas
// measurements and 3 + one clock per system unknowns.
constexpr int kSppMaxMeas = 128;
constexpr int kSppMaxX = 3 + kNumGnssSystems;
using MatNX = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kSppMaxMeas, kSppMaxX>;
using VecN = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kSppMaxMeas, 1>;
using MatXX = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kSppMaxX, kSppMaxX>;
using VecX = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kSppMaxX, 1>;
}  // namespace

bool SppSolver::least_squares(std::vector<Meas>& meas, const GpsTime& t, Eigen::Vector3d& p, SppSolution& sol) const {
  // Unknowns: x, y, z, then one clock per system with a satellite above the mask (the columns are
  // set per iteration, after the elevation mask).
  std::array<int, kNumGnssSystems> col{};
  int nx = 3;
  std::array<double, kNumGnssSystems> clk{};
  for (int s = 0; s < kNumGnssSystems; ++s)
    if (sol.has_clock[static_cast<size_t>(s)]) clk[static_cast<size_t>(s)] = sol.clock_m[static_cast<size_t>(s)];
  const double mask = opt_.elevation_mask_deg * kDegToRad;
  if (meas.size() > static_cast<size_t>(kSppMaxMeas)) {
    sol.failure = "more satellites than the solver holds (128)";
    return false;
  }
  MatNX H;
  VecN v, w;
  std::vector<int>& rows = rows_;
  sol.valid = false;
  // Near the Earth's surface the elevation mask and the atmosphere models apply. Once reached, this
  // stays so: one grossly wrong range (a damaged ephemeris) can hold the iterate some 400 km below
  // the surface, and switching the models off and on as it crosses a radius made the iteration jump
  // between two points for ever ("no convergence" at every epoch of a file with one bad record).
  bool have_position = false;
  for (int iter = 0; iter < 12; ++iter) {
    have_position = have_position || p.norm() > 6.0e6;
    const Geodetic g = geodetic_from_ecef(p);
    rows.clear();
    H.setZero(static_cast<long>(meas.size()), 3 + kNumGnssSystems);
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
      double iono = 0.0, tropo = 0.0;
      double var = measurement_variance(m, el);
      if (have_position) {
        const ZenithDelays z = a_priori_zenith_delays(g.lat, g.h);
        const MappingFunctions mf = niell(mjd_from_calendar(calendar_from_gpst(t)), g.lat, g.h, el);
        tropo = z.zhd_m * mf.hydrostatic + z.zwd_m * mf.wet;
        if (!m.iono_free && klobuchar_.valid) {
          const double l1 = klobuchar_delay_l1_m(klobuchar_.alpha, klobuchar_.beta, g.lat, g.lon, az, el, t);
          iono = l1 * std::pow(freq::kGpsL1Hz / m.f1_hz, 2);
          var += std::pow(opt_.iono_model_error * iono, 2);
        } else if (!m.iono_free) {
          // Unmodelled delay: vertical sigma times the thin-shell obliquity factor (350 km shell).
          const double ratio = kEarthRadiusIonoRatio * std::cos(el);
          const double obliquity = 1.0 / std::sqrt(std::max(1.0 - ratio * ratio, 1e-3));
          var += std::pow(opt_.iono_unmodelled_sigma_m * obliquity * std::pow(freq::kGpsL1Hz / m.f1_hz, 2), 2);
        }
      }
      const int c = 3 + static_cast<int>(m.sat.system);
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
      out.rejected = "";
      rows.push_back(static_cast<int>(i));
      ++n;
    }
    // Every clock column needs a satellite; drop empty systems.
    nx = 3;
    col.fill(-1);
    for (int k = 0; k < n; ++k)
      for (int sidx = 0; sidx < kNumGnssSystems; ++sidx)
        if (H(k, 3 + sidx) != 0.0 && col[static_cast<size_t>(sidx)] < 0) col[static_cast<size_t>(sidx)] = nx++;
    for (int sidx = 0; sidx < kNumGnssSystems; ++sidx)
      if (col[static_cast<size_t>(sidx)] >= 0 && col[static_cast<size_t>(sidx)] != 3 + sidx)
        H.col(col[static_cast<size_t>(sidx)]) = H.col(3 + sidx);
    // Columns above nx are left over from the full layout; only the first nx are used.
    if (n < nx) {
      char text[64];
      std::snprintf(text, sizeof text, "too few satellites (%d for %d unknowns)", n, nx);
      sol.failure.assign(text);
      sol.num_used = n;
      return false;
    }
    const MatNX Hn = H.topLeftCorner(n, nx);
    const VecN vn = v.head(n), wn = w.head(n);
    const MatXX N = Hn.transpose() * wn.asDiagonal() * Hn;
    Eigen::LDLT<MatXX> ldlt(N);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 1e-12).all()) {
      sol.failure = "singular geometry";
      return false;
    }
    const VecX dx = ldlt.solve(Hn.transpose() * (wn.asDiagonal() * vn));
    p += dx.head<3>();
    for (int s = 0; s < kNumGnssSystems; ++s)
      if (col[static_cast<size_t>(s)] >= 0) clk[static_cast<size_t>(s)] += dx(col[static_cast<size_t>(s)]);
    if (!p.allFinite()) {
      sol.failure = "diverged";
      return false;
    }
    if (dx.head<3>().norm() < 1e-4 && have_position) {
      const MatXX Q = ldlt.solve(MatXX::Identity(nx, nx));
      sol.cov_ecef = Q.topLeftCorner<3, 3>();
      // Residuals after the final correction: v - H dx.
      const VecN r = vn - Hn * dx;
      sol.chi2 = r.dot(wn.asDiagonal() * r);
      // Normalized residuals: the residual covariance is W^-1 - H N^-1 H^T (Baarda).
      const MatNX HQ = Hn * Q;
      for (int k = 0; k < n; ++k) {
        Meas& mk = meas[static_cast<size_t>(rows[static_cast<size_t>(k)])];
        sol.sats[mk.out_index].residual_m = r(k);
        const double qv = 1.0 / wn(k) - HQ.row(k).dot(Hn.row(k));
        mk.w_test = qv > 1e-12 ? r(k) / std::sqrt(qv) : 0.0;
      }
      // DOPs from the unweighted geometry.
      const MatXX G = Hn.transpose() * Hn;
      const MatXX Gi = G.inverse();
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
