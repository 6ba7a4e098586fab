#include "gilnav/gnss/ppp_observations.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/signals.hpp"
#include "gilnav/io/code_bias.hpp"
#include "gilnav/io/rinex_obs.hpp"

namespace gilnav {
namespace {

const char* const kReasonNames[] = {"excluded by configuration", "no dual-frequency code and phase",
                                   "GLONASS frequency channel unknown", "unknown frequency", "no precise orbit/clock",
                                   "model failed", "elevation", "eclipse / yaw turn", "code chi-square", "code numerics",
                                   "phase chi-square (ambiguity reset)", "phase numerics", "no room in the state"};
static_assert(sizeof(kReasonNames) / sizeof(kReasonNames[0]) == PppObservationBuilder::kReasonCount, "reason names");

std::string antex_freq(GnssSystem s, char band) { return std::string(1, system_letter(s)) + "0" + std::string(1, band); }

}  // namespace

// The code biases of one satellite for one signal pair, valid over [from, until) (the span between
// the bias records' validity boundaries around the time they were looked up).
struct PppObservationBuilder::BiasEntry {
  bool filled = false;
  ObsCode c1, c2;
  GpsTime from, until;
  bool open_from = true, open_until = true;
  double b1_m = 0.0, b2_m = 0.0;  // to subtract from code 1 and code 2
  bool covers(const ObsCode& a, const ObsCode& b, const GpsTime& t) const {
    return filled && a == c1 && b == c2 && (open_from || from <= t) && (open_until || t < until);
  }
};

const char* PppObservationBuilder::reason_name(int reason) {
  return reason >= 0 && reason < kReasonCount ? kReasonNames[reason] : "unknown";
}

PppObservationBuilder::PppObservationBuilder(const PppObservationOptions& opt, const SignalPriorities& signals,
                                             const SatelliteSource& source, const BiasSet* biases, const RinexObsHeader& header)
    : opt_(opt),
      signals_(signals),
      source_(source),
      biases_(biases),
      excluded_(kMaxSatIndex, 0),
      slips_(opt.slip),
      bias_table_(kMaxSatIndex),
      last_accept_t_(kMaxSatIndex),
      has_last_accept_(kMaxSatIndex, 0) {
  for (int s = 1; s < 100; ++s) {
    if (const auto k = header.glonass_fcn(s)) {
      glonass_fcn_[static_cast<size_t>(s)] = *k;
      has_glonass_fcn_[static_cast<size_t>(s)] = true;
    }
  }
  for (GnssSystem s : opt_.systems) system_used_[static_cast<size_t>(s)] = true;
  for (const auto& s : opt_.exclude_sats)
    if (auto id = SatId::parse(s)) excluded_[static_cast<size_t>(id->index())] = 1;
}

PppObservationBuilder::~PppObservationBuilder() = default;

void PppObservationBuilder::warn_once(const std::string& key, const std::string& text) {
  if (warned_[key]) return;
  warned_[key] = true;
  warnings_.push_back(text);
}

void PppObservationBuilder::count_slip(const SlipResult& s) {
  for (int b = 0; b < slip_reason::kCount; ++b)
    if (s.reasons & (1u << b)) ++slip_counts_[static_cast<size_t>(b)];
}

std::map<std::string, int> PppObservationBuilder::rejections() const {
  std::map<std::string, int> m;
  for (int i = 0; i < kReasonCount; ++i)
    if (counts_[static_cast<size_t>(i)] > 0) m[kReasonNames[i]] = counts_[static_cast<size_t>(i)];
  for (int b = 0; b < slip_reason::kCount; ++b)
    if (slip_counts_[static_cast<size_t>(b)] > 0 && (1u << b) != slip_reason::kNew)
      m[std::string("cycle slip (") + slip_reason_name(b) + ")"] = slip_counts_[static_cast<size_t>(b)];
  return m;
}

void PppObservationBuilder::code_biases_m(const SatId& sat, const ObsCode& c1, const ObsCode& c2, const GpsTime& t,
                                          double* b1, double* b2) {
  BiasEntry& e = bias_table_[static_cast<size_t>(sat.index())];
  if (!e.covers(c1, c2, t)) {
    // Observable-specific biases (Bias-SINEX convention: corrected = observed - bias) where given;
    // else, for GPS C1C with P1/P2-based clocks, the P1-C1 DCB (a monthly DCB is used for any month).
    e = BiasEntry{};
    e.filled = true;
    e.c1 = c1;
    e.c2 = c2;
    const auto osb1 = biases_->satellite_osb_s(sat, c1.str(), t);
    const auto osb2 = biases_->satellite_osb_s(sat, c2.str(), t);
    if (osb1 && osb2) {
      e.b1_m = kSpeedOfLightMps * *osb1;
      e.b2_m = kSpeedOfLightMps * *osb2;
    } else if (sat.system == GnssSystem::GPS && c1 == ObsCode("C1C")) {
      if (const auto dcb = biases_->satellite_dsb_s(sat, "C1W", "C1C")) e.b1_m = -(kSpeedOfLightMps * *dcb);
    }
    // Valid until the next validity boundary of any record of this satellite (and since the last one).
    for (const SignalBias& b : biases_->biases) {
      if (!b.sat || *b.sat != sat) continue;
      for (const auto& edge : {b.start, b.end}) {
        if (!edge) continue;
        if (*edge <= t) {
          if (e.open_from || e.from < *edge) e.from = *edge, e.open_from = false;
        } else if (e.open_until || *edge < e.until) {
          e.until = *edge, e.open_until = false;
        }
      }
    }
  }
  *b1 = e.b1_m;
  *b2 = e.b2_m;
}

void PppObservationBuilder::collect(const ObsEpoch& epoch, std::vector<IfObservation>* out) {
  out->clear();
  epoch_t_ = epoch.time;
  for (const SatObs& so : epoch.sats) {
    const GnssSystem sys = so.sat.system;
    if (!system_used_[static_cast<size_t>(sys)]) continue;
    if (excluded_[static_cast<size_t>(so.sat.index())]) {
      count(kExcluded);
      continue;
    }
    const SelectedSignals sig = select_signals(epoch, so, signals_);
    if (!sig.has_dual_code() || !sig.has_dual_phase()) {
      count(kNoDual);
      continue;
    }
    int k = 0;
    if (sys == GnssSystem::GLONASS) {
      if (!has_glonass_fcn_[static_cast<size_t>(so.sat.prn)]) {
        count(kGloFcn);
        warn_once("fcn" + so.sat.str(), so.sat.str() + ": no GLONASS SLOT / FRQ # in the header; satellite not used");
        continue;
      }
      k = glonass_fcn_[static_cast<size_t>(so.sat.prn)];
    }
    const auto f1 = carrier_frequency_hz(sys, sig.code1->code.band - '0', k);
    const auto f2 = carrier_frequency_hz(sys, sig.code2->code.band - '0', k);
    if (!f1 || !f2) {
      count(kFreq);
      continue;
    }
    IfObservation o;
    o.sat = so.sat;
    GpsTime t_tx;
    const auto st = state_at_transmission(source_, so.sat, epoch.time, sig.code1->value, &t_tx);
    if (!st) {
      count(kNoProducts);
      warn_once("orbit" + so.sat.str(), so.sat.str() + ": not in the precise orbit/clock products at " + to_string(epoch.time) + "; skipped while missing");
      continue;
    }
    o.st = *st;
    o.f1_hz = *f1;
    o.f2_hz = *f2;
    o.band1 = sig.code1->code.band;
    o.band2 = sig.code2->code.band;
    double c1 = sig.code1->value, c2 = sig.code2->value;
    if (biases_) {
      double b1 = 0.0, b2 = 0.0;
      code_biases_m(so.sat, sig.code1->code, sig.code2->code, epoch.time, &b1, &b2);
      c1 -= b1;
      c2 -= b2;
    }
    o.code_if_m = iono_free_m(c1, c2, *f1, *f2);
    o.phase_if_m = iono_free_m(sig.phase1->value * wavelength_m(*f1), sig.phase2->value * wavelength_m(*f2), *f1, *f2);
    o.cn0_dbhz = code_cn0_dbhz(epoch, so, sig.code1->code);
    SlipInput& si = o.slip;
    si.time = epoch.time;
    si.f1_hz = *f1;
    si.f2_hz = *f2;
    si.phase1_cycles = sig.phase1->value;
    si.phase2_cycles = sig.phase2->value;
    si.code1_m = sig.code1->value;
    si.code2_m = sig.code2->value;
    si.lli1 = sig.phase1->lli;
    si.lli2 = sig.phase2->lli;
    out->push_back(o);
  }
}

PppSatelliteInput PppObservationBuilder::model_input(const IfObservation& o, double prev_wind_up_cycles, bool have_prev_wind_up) {
  PppSatelliteInput in;
  in.sat = o.sat;
  in.state = &o.st;
  in.f1_hz = o.f1_hz;
  in.f2_hz = o.f2_hz;
  in.antex_freq1 = antex_freq(o.sat.system, o.band1);
  in.antex_freq2 = antex_freq(o.sat.system, o.band2);
  in.prev_wind_up_cycles = prev_wind_up_cycles;
  in.have_prev_wind_up = have_prev_wind_up;
  return in;
}

bool PppObservationBuilder::accept(IfObservation& o, const PppModelOutput& mo, IfWeights* w, SlipResult* slip) {
  if (mo.el_rad < opt_.elevation_mask_deg * kDegToRad) {
    count(kElevation);
    return false;
  }
  if (opt_.exclude_eclipsing && mo.eclipsing) {
    count(kEclipse);
    return false;
  }
  if (opt_.model.satellite_antenna && !mo.satellite_antenna_applied)
    warn_once("satant" + o.sat.str(),
              o.sat.str() + (mo.satellite_pco_fallback ? ": no satellite antenna calibration; conventional PCO (ppp.galileo_fallback_pco_m), no PCV"
                                                       : ": no satellite antenna calibration; used without PCO/PCV"));
  const double s = std::max(std::sin(mo.el_rad), 0.05);
  double fc = opt_.iono_free_noise_factor;
  if (mo.eclipsing) fc *= opt_.eclipse_sigma_factor;
  const double fu = (opt_.model.satellite_antenna && !mo.satellite_antenna_applied) ? opt_.uncalibrated_satellite_sigma_factor : 1.0;
  double f_cn0 = 1.0;
  if (opt_.weighting == "elevation_cn0") {
    const double cn0 = o.cn0_dbhz > 0.0 ? o.cn0_dbhz : opt_.cn0_ref_dbhz;
    f_cn0 = std::pow(10.0, (opt_.cn0_ref_dbhz - cn0) / opt_.cn0_scale_db);
  }
  // Time-correlation inflation of the variances (see PppObservationOptions).
  double f_code = 1.0, f_phase = 1.0;
  const size_t si_idx = static_cast<size_t>(o.sat.index());
  if (has_last_accept_[si_idx]) {
    const double dt = epoch_t_ - last_accept_t_[si_idx];
    const auto inflation = [dt](double tau) {
      if (!(tau > 0.0) || !(dt > 0.0)) return 1.0;
      const double rho = std::exp(-dt / tau);
      return std::min((1.0 + rho) / std::max(1.0 - rho, 1e-12), 1e4);
    };
    f_code = inflation(opt_.code_correlation_time_s);
    f_phase = inflation(opt_.phase_correlation_time_s);
  }
  last_accept_t_[si_idx] = epoch_t_;
  has_last_accept_[si_idx] = 1;
  w->var_code = fc * fc * opt_.code_sigma_m * opt_.code_sigma_m * (1.0 + 1.0 / (s * s)) * f_cn0 * f_code;
  w->var_phase = fu * fu * fc * fc * opt_.phase_sigma_m * opt_.phase_sigma_m * (1.0 + 1.0 / (s * s)) * f_cn0 * f_phase;
  // Cycle slips (LLI, geometry-free, Melbourne-Wubbena) with the weighting model's per-frequency noise
  // at this elevation: GF noise floor, MW prior sigma.
  SlipInput& si = o.slip;
  si.elevation_rad = mo.el_rad;
  si.phase_sigma_m = opt_.phase_sigma_m * std::sqrt(1.0 + 1.0 / (s * s));
  si.code_sigma_m = opt_.code_sigma_m * std::sqrt(1.0 + 1.0 / (s * s));
  *slip = slips_.check(o.sat, si);
  return true;
}

}  // namespace gilnav
