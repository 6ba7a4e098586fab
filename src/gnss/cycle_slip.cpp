// Cycle-slip detection: LLI, geometry-free, Melbourne-Wubbena, Doppler/phase; see cycle_slip.hpp.
#include "gilnav/gnss/cycle_slip.hpp"

#include <algorithm>
#include <cmath>

#include "gilnav/core/error.hpp"
#include "gilnav/gnss/signals.hpp"

namespace gilnav {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr uint8_t kLliLossOfLock = 1;  // RINEX LLI bit 0
constexpr uint8_t kLliHalfCycle = 2;   // RINEX LLI bit 1

constexpr int kMinGfFitPoints = 2;  // fewer GF values: the last one is the prediction

const char* const kReasonNames[slip_reason::kCount] = {"LLI", "GF", "MW", "DOPPLER", "GAP", "NEW"};

double gf_elevation_scale(const CycleSlipOptions& o, const std::optional<double>& elevation_rad) {
  if (!elevation_rad || o.gf_scale_elevation_deg <= 0.0) return 1.0;
  const double ref_rad = o.gf_scale_elevation_deg * kPi / 180.0;
  if (*elevation_rad >= ref_rad) return 1.0;
  const double sin_el = std::sin(*elevation_rad);
  if (sin_el <= 0.0) return o.gf_max_scale;
  return std::min(std::sin(ref_rad) / sin_el, o.gf_max_scale);
}

}  // namespace

const char* slip_reason_name(int bit) {
  return bit >= 0 && bit < slip_reason::kCount ? kReasonNames[bit] : "?";
}

std::string slip_reason_string(uint32_t reasons) {
  std::string s;
  for (int b = 0; b < slip_reason::kCount; ++b) {
    if (!(reasons & (1u << b))) continue;
    if (!s.empty()) s += '|';
    s += kReasonNames[b];
  }
  return s;
}

void CycleSlipOptions::validate() const {
  auto bad = [](const std::string& what) { throw Error("cycle-slip options: " + what); };
  if (!(max_gap_s > 0.0)) bad("max_gap_s must be > 0");
  if (!(gf_threshold_m > 0.0)) bad("gf_threshold_m must be > 0");
  if (!(gf_scale_elevation_deg >= 0.0 && gf_scale_elevation_deg <= 90.0)) bad("gf_scale_elevation_deg must be in [0, 90]");
  if (!(gf_max_scale >= 1.0)) bad("gf_max_scale must be >= 1");
  if (!(gf_sigma_factor >= 0.0)) bad("gf_sigma_factor must be >= 0");
  if (gf_fit_points < 1 || gf_fit_points > kMaxGfFitPoints)
    bad("gf_fit_points must be in [1, " + std::to_string(kMaxGfFitPoints) + "]");
  if (!(mw_sigma_factor > 0.0)) bad("mw_sigma_factor must be > 0");
  if (!(mw_min_threshold_cycles >= 0.0)) bad("mw_min_threshold_cycles must be >= 0");
  if (!(mw_min_sigma_cycles >= 0.0)) bad("mw_min_sigma_cycles must be >= 0");
  if (!(mw_prior_sigma_cycles >= 0.0)) bad("mw_prior_sigma_cycles must be >= 0");
  if (!(doppler_threshold_cycles > 0.0)) bad("doppler_threshold_cycles must be > 0");
  if (!(doppler_threshold_cycles_per_s >= 0.0)) bad("doppler_threshold_cycles_per_s must be >= 0");
}

CycleSlipDetector::CycleSlipDetector(const CycleSlipOptions& options) : options_(options) {
  options_.validate();
  states_.resize(kMaxSatIndex);
  scratch_.resize(kMaxSatIndex);
}

CycleSlipDetector::SatState& CycleSlipDetector::state(const SatId& sat) {
  const int i = sat.index();
  if (!sat.valid() || sat.prn >= 100 || i < 0 || i >= kMaxSatIndex)
    throw Error("cycle-slip detector: invalid satellite '" + sat.str() + "'");
  return states_[static_cast<size_t>(i)];
}

void CycleSlipDetector::reset(const SatId& sat) { state(sat) = SatState{}; }

void CycleSlipDetector::reset_all() { std::fill(states_.begin(), states_.end(), SatState{}); }

void CycleSlipDetector::restart_arcs(SatState& s) const {
  s.gf_count = 0;
  s.gf_head = 0;
  s.mw_count = 0;
  s.mw_mean_cycles = 0.0;
  s.mw_var_cycles2 = 0.0;
}

void CycleSlipDetector::push_gf(SatState& s, const GpsTime& t, double gf_m) const {
  s.gf_m[static_cast<size_t>(s.gf_head)] = gf_m;
  s.gf_time[static_cast<size_t>(s.gf_head)] = t;
  s.gf_head = (s.gf_head + 1) % options_.gf_fit_points;
  s.gf_count = std::min(s.gf_count + 1, options_.gf_fit_points);
}

// GF predicted at t: least-squares line through the arc values when there are >= kMinGfFitPoints,
// else the last value. Times are taken relative to t so the fit is well conditioned.
double CycleSlipDetector::predict_gf(const SatState& s, const GpsTime& t, int* points, double* variance_factor) const {
  const int n = s.gf_count;
  const int last = (s.gf_head + options_.gf_fit_points - 1) % options_.gf_fit_points;
  *points = 1;
  *variance_factor = 1.0;
  if (n < kMinGfFitPoints) return s.gf_m[static_cast<size_t>(last)];
  double sx = 0.0, sy = 0.0;
  for (int i = 0; i < n; ++i) {
    sx += s.gf_time[static_cast<size_t>(i)] - t;
    sy += s.gf_m[static_cast<size_t>(i)];
  }
  const double mx = sx / n, my = sy / n;
  double sxx = 0.0, sxy = 0.0;
  for (int i = 0; i < n; ++i) {
    const double dx = (s.gf_time[static_cast<size_t>(i)] - t) - mx;
    sxx += dx * dx;
    sxy += dx * (s.gf_m[static_cast<size_t>(i)] - my);
  }
  if (sxx <= 0.0) return s.gf_m[static_cast<size_t>(last)];
  *points = n;
  *variance_factor = 1.0 / n + mx * mx / sxx;
  return my - (sxy / sxx) * mx;  // value of the line at x = 0
}

std::optional<double> CycleSlipDetector::raw_doppler_residual(const SatState& s, const SlipInput& in, int k,
                                                              double* dt_s) const {
  const SatState::Band& b = s.band[static_cast<size_t>(k)];
  const std::optional<double>& phase = k == 0 ? in.phase1_cycles : in.phase2_cycles;
  const std::optional<double>& doppler = k == 0 ? in.doppler1_hz : in.doppler2_hz;
  const double f_hz = k == 0 ? in.f1_hz : in.f2_hz;
  const double f_prev_hz = k == 0 ? s.f1_hz : s.f2_hz;
  if (!s.seen || !b.has_phase || !b.doppler_hz || !phase || !doppler || f_hz <= 0.0 || f_hz != f_prev_hz) return std::nullopt;
  *dt_s = in.time - b.time;
  if (*dt_s <= 0.0 || *dt_s > options_.max_gap_s) return std::nullopt;
  return (*phase - b.phase_cycles) + 0.5 * (*doppler + *b.doppler_hz) * *dt_s;
}

std::optional<double> CycleSlipDetector::doppler_clock_term_s(const SatId* sats, const SlipInput* inputs, size_t count) {
  size_t n = 0;
  for (size_t i = 0; i < count && n < scratch_.size(); ++i) {
    const SatState& s = state(sats[i]);
    if (inputs[i].lli1 & kLliLossOfLock) continue;
    double dt_s = 0.0;
    const std::optional<double> r = raw_doppler_residual(s, inputs[i], 0, &dt_s);
    if (r) scratch_[n++] = *r / inputs[i].f1_hz;
  }
  if (n < 3) return std::nullopt;
  const auto mid = scratch_.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(scratch_.begin(), mid, scratch_.begin() + static_cast<std::ptrdiff_t>(n));
  if (n % 2 == 1) return *mid;
  const double upper = *mid;
  const double lower = *std::max_element(scratch_.begin(), mid);
  return 0.5 * (lower + upper);
}

SlipResult CycleSlipDetector::check(const SatId& sat, const SlipInput& in) {
  SatState& s = state(sat);
  SlipResult r;
  const bool has[2] = {in.phase1_cycles.has_value() && in.f1_hz > 0.0, in.phase2_cycles.has_value() && in.f2_hz > 0.0};
  if (!has[0] && !has[1]) return r;
  const double phase[2] = {has[0] ? *in.phase1_cycles : 0.0, has[1] ? *in.phase2_cycles : 0.0};
  const double f_hz[2] = {in.f1_hz, in.f2_hz};
  const std::optional<double> doppler[2] = {in.doppler1_hz, in.doppler2_hz};
  const uint8_t lli[2] = {in.lli1, in.lli2};
  bool band_slip[2] = {false, false};

  // A different carrier on a band: another signal, the old state means nothing.
  if (s.seen && ((has[0] && s.f1_hz > 0.0 && in.f1_hz != s.f1_hz) || (has[1] && s.f2_hz > 0.0 && in.f2_hz != s.f2_hz)))
    s = SatState{};

  if (!s.seen) {
    r.reasons |= slip_reason::kNew;
  } else {
    r.dt_s = in.time - s.last_time;
    if (r.dt_s <= 0.0 || r.dt_s > options_.max_gap_s) r.reasons |= slip_reason::kGap;
  }
  const bool continuous = r.reasons == 0;
  if (!continuous) band_slip[0] = band_slip[1] = true;

  // LLI and per-band continuity.
  double band_dt_s[2] = {0.0, 0.0};
  bool band_continuous[2] = {false, false};
  for (int k = 0; k < 2; ++k) {
    if (!has[k]) continue;
    if (lli[k] & kLliLossOfLock) {
      r.reasons |= slip_reason::kLli;
      band_slip[k] = true;
    }
    (k == 0 ? r.half_cycle1 : r.half_cycle2) = (lli[k] & kLliHalfCycle) != 0;
    if (!continuous) continue;
    const SatState::Band& b = s.band[static_cast<size_t>(k)];
    if (!b.has_phase) {
      r.reasons |= slip_reason::kNew;
      band_slip[k] = true;
      continue;
    }
    band_dt_s[k] = in.time - b.time;
    if (band_dt_s[k] <= 0.0 || band_dt_s[k] > options_.max_gap_s) {
      r.reasons |= slip_reason::kGap;
      band_slip[k] = true;
      continue;
    }
    band_continuous[k] = true;
  }

  // Geometry-free.
  const bool dual = has[0] && has[1];
  double gf_m = 0.0;
  if (dual) {
    gf_m = wavelength_m(f_hz[0]) * phase[0] - wavelength_m(f_hz[1]) * phase[1];
    r.gf_m = gf_m;
    if (continuous && s.gf_count > 0) {
      const int last = (s.gf_head + options_.gf_fit_points - 1) % options_.gf_fit_points;
      const double age_s = in.time - s.gf_time[static_cast<size_t>(last)];
      if (age_s > 0.0 && age_s <= options_.max_gap_s) {
        r.gf_tested = true;
        double variance_factor = 1.0;
        r.gf_predicted_m = predict_gf(s, in.time, &r.gf_fit_points, &variance_factor);
        r.gf_threshold_m = options_.gf_threshold_m * gf_elevation_scale(options_, in.elevation_rad);
        if (in.phase_sigma_m && *in.phase_sigma_m > 0.0 && options_.gf_sigma_factor > 0.0)
          r.gf_threshold_m = std::max(r.gf_threshold_m, options_.gf_sigma_factor * std::sqrt(2.0) * *in.phase_sigma_m *
                                                            std::sqrt(1.0 + variance_factor));
        if (std::abs(gf_m - r.gf_predicted_m) > r.gf_threshold_m) {
          r.reasons |= slip_reason::kGeometryFree;
          band_slip[0] = band_slip[1] = true;
        }
      }
    }
  }

  // Melbourne-Wubbena against the running mean of the arc.
  const bool has_mw = dual && in.code1_m && in.code2_m && f_hz[0] != f_hz[1];
  double mw_cycles = 0.0;
  if (has_mw) {
    mw_cycles = melbourne_wubbena_m(wavelength_m(f_hz[0]) * phase[0], wavelength_m(f_hz[1]) * phase[1], *in.code1_m,
                                    *in.code2_m, f_hz[0], f_hz[1]) /
                wide_lane_wavelength_m(f_hz[0], f_hz[1]);
    r.mw_cycles = mw_cycles;
    if (continuous && s.mw_count > 0) {
      r.mw_tested = true;
      r.mw_count = s.mw_count;
      r.mw_mean_cycles = s.mw_mean_cycles;
      // Running variance with a prior of weight one epoch: short arcs are not trusted to be quiet.
      const double n = s.mw_count;
      // The prior is at least the MW noise of the caller's code sigma (low satellites are noisier).
      double prior = options_.mw_prior_sigma_cycles;
      if (in.code_sigma_m && *in.code_sigma_m > 0.0)
        prior = std::max(prior, *in.code_sigma_m * std::hypot(f_hz[0], f_hz[1]) / (f_hz[0] + f_hz[1]) /
                                    wide_lane_wavelength_m(f_hz[0], f_hz[1]));
      const double var = (n * std::max(s.mw_var_cycles2, 0.0) + prior * prior) / (n + 1.0);
      r.mw_sigma_cycles = std::max(std::sqrt(var), options_.mw_min_sigma_cycles);
      // The jump is taken from the running mean: its sigma includes the mean's, sigma / sqrt(n).
      r.mw_threshold_cycles = std::max(options_.mw_sigma_factor * r.mw_sigma_cycles * std::sqrt(1.0 + 1.0 / n),
                                       options_.mw_min_threshold_cycles);
      if (std::abs(mw_cycles - s.mw_mean_cycles) > r.mw_threshold_cycles) {
        r.reasons |= slip_reason::kMelbourneWubbena;
        band_slip[0] = band_slip[1] = true;
      }
    }
  }

  // Doppler/phase: dL/dt = -D (RINEX), trapezoid over the two epochs.
  if (options_.doppler_check_dual_frequency || !dual) {
    for (int k = 0; k < 2; ++k) {
      if (!band_continuous[k]) continue;
      double dt_s = 0.0;
      const std::optional<double> raw = raw_doppler_residual(s, in, k, &dt_s);
      if (!raw) continue;
      const double residual = *raw - f_hz[k] * in.doppler_clock_term_s.value_or(0.0);
      const double threshold = options_.doppler_threshold_cycles + options_.doppler_threshold_cycles_per_s * dt_s;
      (k == 0 ? r.doppler1_tested : r.doppler2_tested) = true;
      (k == 0 ? r.doppler1_residual_cycles : r.doppler2_residual_cycles) = residual;
      r.doppler_threshold_cycles = threshold;
      if (std::abs(residual) > threshold) {
        r.reasons |= slip_reason::kDoppler;
        band_slip[k] = true;
      }
    }
  }

  // Update the state: arcs restart after any slip; then the current values join them.
  if (r.reasons != 0) restart_arcs(s);
  if (dual) {
    // A GF arc older than max_gap (band 2 missing for long) is not extrapolated across the hole.
    if (s.gf_count > 0) {
      const int last = (s.gf_head + options_.gf_fit_points - 1) % options_.gf_fit_points;
      if (in.time - s.gf_time[static_cast<size_t>(last)] > options_.max_gap_s) s.gf_count = s.gf_head = 0;
    }
    push_gf(s, in.time, gf_m);
  }
  if (has_mw) {
    const int n = s.mw_count + 1;
    const double d = mw_cycles - s.mw_mean_cycles;
    s.mw_mean_cycles += d / n;
    s.mw_var_cycles2 += ((n - 1.0) / n * d * d - s.mw_var_cycles2) / n;
    s.mw_count = n;
  }
  for (int k = 0; k < 2; ++k) {
    if (!has[k]) continue;
    SatState::Band& b = s.band[static_cast<size_t>(k)];
    b.has_phase = true;
    b.time = in.time;
    b.phase_cycles = phase[k];
    b.doppler_hz = doppler[k];
  }
  s.seen = true;
  s.last_time = in.time;
  if (has[0]) s.f1_hz = in.f1_hz;
  if (has[1]) s.f2_hz = in.f2_hz;
  r.slip_band1 = band_slip[0] && has[0];
  r.slip_band2 = band_slip[1] && has[1];
  return r;
}

}  // namespace gilnav
