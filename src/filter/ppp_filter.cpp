#include "gilnav/filter/ppp_filter.hpp"

#include <algorithm>
#include <cmath>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/filter/spp.hpp"
#include "gilnav/gnss/satellite_source.hpp"
#include "gilnav/gnss/signals.hpp"
#include "gilnav/io/antex.hpp"
#include "gilnav/io/code_bias.hpp"
#include "gilnav/io/rinex_obs.hpp"

namespace gilnav {
namespace {

// Block kinds of the PPP state.
enum Kind : int { kPos = 0, kClock = 1, kZwd = 2, kGrad = 3, kAmb = 4 };
constexpr int kCapacity = 3 + kNumGnssSystems + 1 + 2 + 90;
// Post-fit residual variance below this share of the observation's variance: the observation has no
// redundancy (e.g. the phase of a just-restarted ambiguity) and is not tested.
constexpr double kMinRedundancy = 1e-4;

std::string antex_freq(GnssSystem s, char band) { return std::string(1, system_letter(s)) + "0" + std::string(1, band); }

const char* const kReasonNames[] = {"excluded by configuration", "no dual-frequency code and phase",
                                   "GLONASS frequency channel unknown", "unknown frequency", "no precise orbit/clock",
                                   "model failed", "elevation", "eclipse / yaw turn", "code chi-square", "code numerics",
                                   "phase chi-square (ambiguity reset)", "phase numerics"};

}  // namespace

struct PppFilter::Row {
  SatId sat;
  SatelliteState st;
  PppModelOutput mo;
  double code_if_m = 0.0, phase_if_m = 0.0;
  double var_code = 0.0, var_phase = 0.0;
  bool code_ok = true;
};

std::map<std::string, int> PppFilter::rejections() const {
  std::map<std::string, int> m;
  for (int i = 0; i < kReasonCount; ++i)
    if (counts_[static_cast<size_t>(i)] > 0) m[kReasonNames[i]] = counts_[static_cast<size_t>(i)];
  for (int b = 0; b < slip_reason::kCount; ++b)
    if (slip_counts_[static_cast<size_t>(b)] > 0 && (1u << b) != slip_reason::kNew)
      m[std::string("cycle slip (") + slip_reason_name(b) + ")"] = slip_counts_[static_cast<size_t>(b)];
  return m;
}

std::map<std::string, int> PppFilter::last_used_per_system() const {
  std::map<std::string, int> m;
  for (int s = 0; s < kNumGnssSystems; ++s)
    if (used_per_system_[static_cast<size_t>(s)] > 0) m[std::string(1, system_letter(static_cast<GnssSystem>(s)))] = used_per_system_[static_cast<size_t>(s)];
  return m;
}

struct PppFilter::SatTrack {
  bool active = false;  // has an ambiguity block
  GpsTime last_seen;
  double amb_m = 0.0;   // nominal ionosphere-free ambiguity [m]
  double wind_up_cycles = 0.0;
  bool have_wind_up = false;
};

PppFilter::PppFilter(const PppOptions& opt, const SignalPriorities& signals, const SatelliteSource& source,
                     const AntennaSet* antennas, const BiasSet* biases, const RinexObsHeader& header, bool static_mode)
    : opt_(opt),
      signals_(signals),
      source_(source),
      biases_(biases),
      model_(opt.model, antennas, header.antenna_type, header.antenna_delta_hen_m),
      static_mode_(static_mode),
      gate_(opt.gate_probability),
      state_(kCapacity),
      prior_(kCapacity),
      slips_(opt.slip),
      tracks_(kMaxSatIndex) {
  rows_.reserve(64);
  for (int s = 1; s < 100; ++s) {
    if (const auto k = header.glonass_fcn(s)) {
      glonass_fcn_[static_cast<size_t>(s)] = *k;
      has_glonass_fcn_[static_cast<size_t>(s)] = true;
    }
  }
  for (const auto& s : opt_.exclude_sats)
    if (auto id = SatId::parse(s)) excluded_.push_back(*id);
  if (opt_.model.receiver_antenna && !model_.receiver_antenna())
    warn_once("rcvant", "receiver antenna '" + header.antenna_type + "' has no calibration in the given antenna files; no receiver PCO/PCV applied");
  meas_.h.reserve(16);
}

PppFilter::~PppFilter() = default;

void PppFilter::warn_once(const std::string& key, const std::string& text) {
  if (warned_[key]) return;
  warned_[key] = true;
  warnings_.push_back(text);
}

void PppFilter::reset_ambiguity(const Row& r, EkfState* state) {
  state->reset_block({kAmb, r.sat.index()}, opt_.ambiguity_sigma_m * opt_.ambiguity_sigma_m);
  tracks_[static_cast<size_t>(r.sat.index())].amb_m = r.phase_if_m - r.code_if_m;
}

void PppFilter::initialize(const ObsEpoch& epoch, const SppSolution& spp) {
  p_ecef_ = spp.p_ecef;
  const double v0 = opt_.initial_position_sigma_m * opt_.initial_position_sigma_m;
  state_.add_block({kPos, 0}, 3, Eigen::Matrix3d::Identity() * v0);
  const Geodetic g = geodetic_from_ecef(p_ecef_);
  zwd_m_ = a_priori_zenith_delays(g.lat, g.h).zwd_m;
  state_.add_block({kZwd, 0}, opt_.zwd_initial_sigma_m * opt_.zwd_initial_sigma_m);
  if (opt_.estimate_gradients)
    state_.add_block({kGrad, 0}, 2, Eigen::Matrix2d::Identity() * opt_.gradient_initial_sigma_m * opt_.gradient_initial_sigma_m);
  for (int s = 0; s < kNumGnssSystems; ++s) clock_m_[static_cast<size_t>(s)] = spp.has_clock[static_cast<size_t>(s)] ? spp.clock_m[static_cast<size_t>(s)] : 0.0;
  t_prev_ = epoch.time;
  initialized_ = true;
}

void PppFilter::time_update(double dt, const SppSolution* spp) {
  if (!static_mode_) {
    const double q = opt_.kinematic_position_noise_m_per_sqrt_s;
    state_.add_process_noise(state_.column({kPos, 0}), 3, q * q * dt);
  }
  const double qz = opt_.zwd_noise_m_per_sqrt_h / 60.0;
  state_.add_process_noise(state_.column({kZwd, 0}), 1, qz * qz * dt);
  if (opt_.estimate_gradients) {
    const double qg = opt_.gradient_noise_m_per_sqrt_h / 60.0;
    state_.add_process_noise(state_.column({kGrad, 0}), 2, qg * qg * dt);
  }
  // Receiver clocks: white noise, re-initialised from the SPP clock of the epoch when there is one.
  for (size_t bi = 0; bi < state_.blocks().size(); ++bi) {
    const StateBlock b = state_.blocks()[bi];
    if (b.key.kind != kClock) continue;
    const size_t s = static_cast<size_t>(b.key.index);
    if (spp && spp->has_clock[s]) clock_m_[s] = spp->clock_m[s];
    state_.reset_block(b.key, opt_.clock_sigma_m * opt_.clock_sigma_m);
  }
}

std::optional<TrajectoryEpoch> PppFilter::feed(const ObsEpoch& epoch, const SppSolution* spp) {
  used_per_system_.fill(0);
  last_failure_.clear();
  if (!initialized_) {
    if (!spp || !spp->valid) {
      last_failure_ = "waiting for a single-point solution to start from";
      return std::nullopt;
    }
    initialize(epoch, *spp);
  } else {
    const double dt = epoch.time - t_prev_;
    if (!(dt > 0.0)) {
      last_failure_ = "epoch not after the previous one";
      return std::nullopt;
    }
    time_update(dt, spp);
    t_prev_ = epoch.time;
  }
  // Satellites unseen for longer than the gap limit lose their ambiguity.
  for (int i = 0; i < kMaxSatIndex; ++i) {
    SatTrack& tr = tracks_[static_cast<size_t>(i)];
    if (tr.active && epoch.time - tr.last_seen > opt_.max_gap_s) {
      state_.remove_block({kAmb, i});
      tr.active = false;
      tr.have_wind_up = false;
    }
  }

  const PppEpochGeometry geo = model_.begin_epoch(epoch.time, p_ecef_);
  const Geodetic g = geodetic_from_ecef(p_ecef_);
  ZenithDelays zenith = a_priori_zenith_delays(g.lat, g.h);
  zenith.zwd_m = 0.0;  // the wet delay is the state zwd_m_
  const double mask = opt_.elevation_mask_deg * kDegToRad;
  std::vector<Row>& rows = rows_;
  rows.clear();
  for (const SatObs& so : epoch.sats) {
    const GnssSystem sys = so.sat.system;
    if (std::find(opt_.systems.begin(), opt_.systems.end(), sys) == opt_.systems.end()) continue;
    if (std::find(excluded_.begin(), excluded_.end(), so.sat) != excluded_.end()) {
      ++counts_[kExcluded];
      continue;
    }
    const SelectedSignals sig = select_signals(epoch, so, signals_);
    if (!sig.has_dual_code() || !sig.has_dual_phase()) {
      ++counts_[kNoDual];
      continue;
    }
    int k = 0;
    if (sys == GnssSystem::GLONASS) {
      if (!has_glonass_fcn_[static_cast<size_t>(so.sat.prn)]) {
        ++counts_[kGloFcn];
        warn_once("fcn" + so.sat.str(), so.sat.str() + ": no GLONASS SLOT / FRQ # in the header; satellite not used");
        continue;
      }
      k = glonass_fcn_[static_cast<size_t>(so.sat.prn)];
    }
    const auto f1 = carrier_frequency_hz(sys, sig.code1->code.band - '0', k);
    const auto f2 = carrier_frequency_hz(sys, sig.code2->code.band - '0', k);
    if (!f1 || !f2) {
      ++counts_[kFreq];
      continue;
    }
    Row r;
    r.sat = so.sat;
    GpsTime t_tx;
    const auto st = state_at_transmission(source_, so.sat, epoch.time, sig.code1->value, &t_tx);
    if (!st) {
      ++counts_[kNoProducts];
      warn_once("orbit" + so.sat.str(), so.sat.str() + ": not in the precise orbit/clock products at " + to_string(epoch.time) + "; skipped while missing");
      continue;
    }
    r.st = *st;
    SatTrack& tr = tracks_[static_cast<size_t>(so.sat.index())];
    PppSatelliteInput in;
    in.sat = so.sat;
    in.state = &r.st;
    in.f1_hz = *f1;
    in.f2_hz = *f2;
    in.antex_freq1 = antex_freq(sys, sig.code1->code.band);
    in.antex_freq2 = antex_freq(sys, sig.code2->code.band);
    in.prev_wind_up_cycles = tr.wind_up_cycles;
    in.have_prev_wind_up = tr.have_wind_up;
    if (!model_.evaluate(geo, in, p_ecef_, zenith, &r.mo)) {
      ++counts_[kModel];
      continue;
    }
    if (r.mo.el_rad < mask) {
      ++counts_[kElevation];
      continue;
    }
    if (opt_.exclude_eclipsing && r.mo.eclipsing) {
      ++counts_[kEclipse];
      continue;
    }
    if (opt_.model.satellite_antenna && !r.mo.satellite_antenna_applied)
      warn_once("satant" + so.sat.str(),
                so.sat.str() + (r.mo.satellite_pco_fallback ? ": no satellite antenna calibration; conventional PCO (ppp.galileo_fallback_pco_m), no PCV"
                                                            : ": no satellite antenna calibration; used without PCO/PCV"));
    double c1 = sig.code1->value, c2 = sig.code2->value;
    if (biases_) {
      // Observable-specific biases (Bias-SINEX convention: corrected = observed - bias) where given;
      // else, for GPS C1C with P1/P2-based clocks, the P1-C1 DCB.
      const auto osb1 = biases_->satellite_osb_s(so.sat, sig.code1->code.str(), epoch.time);
      const auto osb2 = biases_->satellite_osb_s(so.sat, sig.code2->code.str(), epoch.time);
      if (osb1 && osb2) {
        c1 -= kSpeedOfLightMps * *osb1;
        c2 -= kSpeedOfLightMps * *osb2;
      } else if (sys == GnssSystem::GPS && sig.code1->code == ObsCode("C1C")) {
        if (const auto dcb = biases_->satellite_dsb_s(so.sat, "C1W", "C1C")) c1 += kSpeedOfLightMps * *dcb;
      }
    }
    r.code_if_m = iono_free_m(c1, c2, *f1, *f2);
    r.phase_if_m = iono_free_m(sig.phase1->value * wavelength_m(*f1), sig.phase2->value * wavelength_m(*f2), *f1, *f2);
    const double s = std::max(std::sin(r.mo.el_rad), 0.05);
    double fc = opt_.iono_free_noise_factor;
    if (r.mo.eclipsing) fc *= opt_.eclipse_sigma_factor;
    const double fu = (opt_.model.satellite_antenna && !r.mo.satellite_antenna_applied) ? opt_.uncalibrated_satellite_sigma_factor : 1.0;
    r.var_code = fc * fc * opt_.code_sigma_m * opt_.code_sigma_m * (1.0 + 1.0 / (s * s));
    r.var_phase = fu * fu * fc * fc * opt_.phase_sigma_m * opt_.phase_sigma_m * (1.0 + 1.0 / (s * s));
    // Ambiguity: new, after a gap, or after a cycle slip (LLI, geometry-free, Melbourne-Wubbena).
    SlipInput si;
    si.time = epoch.time;
    si.f1_hz = *f1;
    si.f2_hz = *f2;
    si.phase1_cycles = sig.phase1->value;
    si.phase2_cycles = sig.phase2->value;
    si.code1_m = sig.code1->value;
    si.code2_m = sig.code2->value;
    si.lli1 = sig.phase1->lli;
    si.lli2 = sig.phase2->lli;
    si.elevation_rad = r.mo.el_rad;
    // The weighting model's per-frequency noise at this elevation: GF noise floor, MW prior sigma.
    si.phase_sigma_m = opt_.phase_sigma_m * std::sqrt(1.0 + 1.0 / (s * s));
    si.code_sigma_m = opt_.code_sigma_m * std::sqrt(1.0 + 1.0 / (s * s));
    const SlipResult slip = slips_.check(so.sat, si);
    const bool slipped = (slip.slip_band1 || slip.slip_band2) && !slip.has(slip_reason::kNew);
    const BlockKey ak{kAmb, so.sat.index()};
    if (!tr.active) {
      state_.add_block(ak, opt_.ambiguity_sigma_m * opt_.ambiguity_sigma_m);
      tr.active = true;
      tr.amb_m = r.phase_if_m - r.code_if_m;
    } else if (slipped || slip.has(slip_reason::kNew)) {
      for (int b = 0; b < slip_reason::kCount; ++b)
        if (slip.reasons & (1u << b)) ++slip_counts_[static_cast<size_t>(b)];
      state_.reset_block(ak, opt_.ambiguity_sigma_m * opt_.ambiguity_sigma_m);
      tr.amb_m = r.phase_if_m - r.code_if_m;
    }
    tr.last_seen = epoch.time;
    tr.wind_up_cycles = r.mo.wind_up_cycles;
    tr.have_wind_up = true;
    if (!state_.has({kClock, static_cast<int>(sys)})) {
      state_.add_block({kClock, static_cast<int>(sys)}, opt_.clock_sigma_m * opt_.clock_sigma_m);
      if (!(spp && spp->has_clock[static_cast<size_t>(sys)])) clock_m_[static_cast<size_t>(sys)] = r.code_if_m - r.mo.range_m + kSpeedOfLightMps * r.st.dt_s - r.mo.tropo_a_priori_m;
    }
    rows.push_back(r);
  }

  const int cp = state_.column({kPos, 0}), cz = state_.column({kZwd, 0});
  const int cg = opt_.estimate_gradients ? state_.column({kGrad, 0}) : -1;
  auto fill_common = [&](const Row& r) {
    meas_.clear();
    for (int i = 0; i < 3; ++i) meas_.h.push_back({cp + i, -r.mo.los_ecef[i]});
    meas_.h.push_back({state_.column({kClock, static_cast<int>(r.sat.system)}), 1.0});
    meas_.h.push_back({cz, r.mo.wet_mapping});
    if (cg >= 0) {
      meas_.h.push_back({cg, r.mo.grad_n});
      meas_.h.push_back({cg + 1, r.mo.grad_e});
    }
    return r.mo.range_m + clock_m_[static_cast<size_t>(r.sat.system)] - kSpeedOfLightMps * r.st.dt_s + r.mo.tropo_a_priori_m +
           r.mo.wet_mapping * zwd_m_ + r.mo.grad_n * grad_n_ + r.mo.grad_e * grad_e_;
  };
  // The epoch's code and phase observations, two per row (code at 2i, phase at 2i+1).
  const size_t n_obs = 2 * rows.size();
  if (obs_.size() < n_obs) obs_.resize(n_obs);
  obs_use_.assign(n_obs, 1);
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    SatTrack& tr = tracks_[static_cast<size_t>(r.sat.index())];
    const double computed = fill_common(r);
    ScalarMeasurement& mc = obs_[2 * i];
    mc.h.assign(meas_.h.begin(), meas_.h.end());
    mc.residual = r.code_if_m - computed;
    mc.variance = r.var_code;
    ScalarMeasurement& mp = obs_[2 * i + 1];
    mp.h.assign(meas_.h.begin(), meas_.h.end());
    mp.h.push_back({state_.column({kAmb, r.sat.index()}), 1.0});
    mp.residual = r.phase_if_m - (computed + r.mo.wind_up_m + tr.amb_m);
    mp.variance = r.var_phase;
  }
  // Outlier detection that does not depend on the order of the observations. A sequential gate tests
  // each observation against the state updated by the ones before it; with a kinematic position and a
  // white-noise clock the first few are hardly tested at all, so a gross error early in the order (a
  // reflected signal of a satellite reacquired with a new ambiguity) is taken in, and the good
  // observations after it fail the gate, their ambiguities being reset. Instead (data snooping, Baarda
  // 1968, in Kalman form): apply all observations, test every post-fit residual r_i with its variance
  // R_i - H_i P+ H_i' (w-test, chi-square with 1 dof at gate_probability), exclude the single worst one
  // that fails, restart from the prior and repeat. A rejected phase is taken as an undetected slip: its
  // ambiguity restarts. Observations without redundancy (the phase of a new ambiguity) are not tested.
  prior_ = state_;
  // Terminates: every pass that does not break drops one observation.
  for (bool first = true;; first = false) {
    if (!first) state_ = prior_;
    bool numerics_failed = false;
    for (size_t j = 0; j < n_obs && !numerics_failed; ++j) {
      if (!obs_use_[j] || state_.update(obs_[j], nullptr) == UpdateOutcome::Applied) continue;
      // Numerically unusable: dropped (a phase restarts its ambiguity), and the epoch starts again.
      numerics_failed = true;
      obs_use_[j] = 0;
      ++counts_[j % 2 == 0 ? kCodeNum : kPhaseNum];
      if (j % 2 == 1) reset_ambiguity(rows[j / 2], &prior_);
    }
    if (numerics_failed) continue;
    double worst = 0.0;
    size_t iw = n_obs;
    for (size_t j = 0; j < n_obs; ++j) {
      if (!obs_use_[j]) continue;
      const ScalarMeasurement& m = obs_[j];
      double r = m.residual, hph = 0.0;
      for (const auto& a : m.h) {
        r -= a.second * state_.dx()(a.first);
        for (const auto& b : m.h) hph += a.second * state_.P()(a.first, b.first) * b.second;
      }
      const double q = m.variance - hph;  // variance of the post-fit residual
      if (!(q > kMinRedundancy * m.variance)) continue;
      const double w2 = r * r / q;
      if (w2 > worst) {
        worst = w2;
        iw = j;
      }
    }
    if (iw == n_obs || gate_.pass(worst, 1)) break;
    obs_use_[iw] = 0;
    if (iw % 2 == 0) {
      ++counts_[kCodeChi2];
    } else {
      ++counts_[kPhaseChi2];
      reset_ambiguity(rows[iw / 2], &prior_);
    }
  }
  int code_used = 0, phase_used = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    rows[i].code_ok = obs_use_[2 * i] != 0;
    if (rows[i].code_ok) ++code_used;
    if (obs_use_[2 * i + 1]) {
      ++phase_used;
      ++used_per_system_[static_cast<size_t>(rows[i].sat.system)];
    }
  }
  // Fold the error estimate into the nominal state.
  const auto dx = state_.dx();
  p_ecef_ += dx.segment<3>(cp);
  zwd_m_ += dx(cz);
  if (cg >= 0) {
    grad_n_ += dx(cg);
    grad_e_ += dx(cg + 1);
  }
  for (const auto& b : state_.blocks()) {
    if (b.key.kind == kClock) clock_m_[static_cast<size_t>(b.key.index)] += dx(b.start);
    if (b.key.kind == kAmb) tracks_[static_cast<size_t>(b.key.index)].amb_m += dx(b.start);
  }
  state_.clear_dx();
  if (!state_.healthy()) {
    state_.symmetrize();
    if (!state_.healthy()) {
      last_failure_ = "covariance lost positive definiteness";
      warnings_.push_back(to_string(epoch.time) + ": PPP covariance not healthy");
      return std::nullopt;
    }
  }
  if (code_used < 4) {
    last_failure_ = "fewer than 4 usable satellites";
    return std::nullopt;
  }
  TrajectoryEpoch e;
  e.t = epoch.time;
  e.p_ecef = p_ecef_;
  const Geodetic gp = geodetic_from_ecef(p_ecef_);
  const Eigen::Matrix3d R = R_enu_ecef(gp.lat, gp.lon);
  const Eigen::Matrix3d Pp = state_.P().block<3, 3>(cp, cp);
  e.sd_enu = (R * Pp * R.transpose()).diagonal().cwiseMax(0.0).cwiseSqrt();
  e.status = SolutionStatus::Ppp;
  e.num_sats = phase_used;
  return e;
}

}  // namespace gilnav
