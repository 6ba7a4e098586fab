#include "gilnav/filter/doppler_updater.hpp"

#include <algorithm>
#include <cmath>

#include "gilnav/core/config.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/filter/data_snooping.hpp"
#include "gilnav/gnss/signals.hpp"
#include "gilnav/io/rinex_obs.hpp"

namespace gilnav {

std::vector<GnssSystem> parse_systems(const std::vector<std::string>& letters, const std::string& origin, const std::string& key);

namespace {
// Post-fit residual variance below this share of the row's variance: no redundancy, not tested (the
// lone row of a just-started drift).
constexpr double kMinRedundancy = 1e-4;
// A pseudorange that can give the transmission time (flight time plus a receiver clock of up to 0.1 s).
bool plausible_code(double p_m) { return std::isfinite(p_m) && p_m > 1.0e6 && p_m < 1.0e8; }

bool finite(const NavState& s) {
  return s.R_e_b.allFinite() && s.v_ecef.allFinite() && s.p_ecef.allFinite() && s.b_g.allFinite() && s.s_g.allFinite();
}

const char* const kReasonNames[] = {
    "doppler: no first-band code",
    "doppler: no Doppler on the first band", "doppler: zero or non-finite Doppler",
    "doppler: no satellite state",          "doppler: GLONASS channel unknown",
    "doppler: unknown frequency",           "doppler: below the elevation mask",
    "doppler: non-finite prediction",       "doppler: outlier (data snooping)",
    "doppler: numerically unusable",        "doppler: epoch rejected (most rows failed)",
    "doppler: no room for the clock drift"};
}  // namespace

void DopplerUpdateOptions::load(Config& cfg) {
  cfg.get("doppler.enabled", enabled);
  std::vector<std::string> sys;
  for (GnssSystem s : systems) sys.emplace_back(1, system_letter(s));
  cfg.get("doppler.systems", sys);
  systems = parse_systems(sys, cfg.origin(), "doppler.systems");
  cfg.get_positive("doppler.range_rate_sigma_m_s", range_rate_sigma_m_s);
  cfg.get("doppler.weighting", weighting, {"elevation", "elevation_cn0"});
  cfg.get("doppler.cn0_ref_dbhz", cn0_ref_dbhz, 10.0, 70.0);
  cfg.get("doppler.cn0_scale_db", cn0_scale_db, 1.0, 100.0);
  cfg.get("doppler.gate_probability", gate_probability, 0.5, 0.9999999);
  cfg.get_positive("doppler.drift_initial_sigma_m_s", drift_initial_sigma_m_s);
  cfg.get("doppler.drift_noise_m_s_per_sqrt_s", drift_noise_m_s_per_sqrt_s, 0.0);
}

bool doppler_row(const SatelliteState& sat, const NavState& nav, int n_ins, const Eigen::Vector3d& l_b,
                 const Eigen::Vector3d& w_ib_b, double drift_m_s, DopplerRow* row) {
  InsJacobian Hp, Hv;
  const Eigen::Vector3d p_a = body_point_position(nav, l_b, &Hp, n_ins);
  const Eigen::Vector3d v_a = body_point_velocity(nav, l_b, w_ib_b, &Hv, n_ins);
  const RangeRatePrediction pr = predict_range_rate(sat, p_a, v_a);
  const double rdot = pr.rdot_m_s + drift_m_s;
  if (!std::isfinite(rdot) || !std::isfinite(pr.el_rad) || !pr.d_v_rcv.allFinite() || !pr.d_p_rcv.allFinite()) return false;
  row->rdot_pred_m_s = rdot;
  row->el_rad = pr.el_rad;
  row->H_ins = pr.d_v_rcv.transpose() * Hv + pr.d_p_rcv.transpose() * Hp;
  row->H_drift = 1.0;
  return row->H_ins.allFinite();
}

DopplerUpdater::DopplerUpdater(const DopplerUpdateOptions& opt) : opt_(opt), gate_(opt.gate_probability) {
  for (GnssSystem s : opt_.systems) system_used_[static_cast<size_t>(s)] = true;
  cand_.reserve(64);
  obs_.reserve(64);
}

DopplerUpdater::~DopplerUpdater() = default;

void DopplerUpdater::set_glonass_channels(const RinexObsHeader& header) {
  for (int s = 1; s < 100; ++s) {
    const auto k = header.glonass_fcn(s);
    has_glonass_fcn_[static_cast<size_t>(s)] = k.has_value();
    glonass_fcn_[static_cast<size_t>(s)] = k.value_or(0);
  }
}

std::map<std::string, int> DopplerUpdater::rejections() const {
  std::map<std::string, int> out;
  for (int r = 0; r < kReasonCount; ++r)
    if (counts_[static_cast<size_t>(r)] > 0) out[kReasonNames[r]] = counts_[static_cast<size_t>(r)];
  return out;
}

void DopplerUpdater::fold(const EkfState& state) {
  const int c = state.column({kBlockClockDrift, 0});
  if (c >= 0) drift_m_s_ += state.dx()(c);
}

namespace {
class CountingListener final : public SnoopingListener {
 public:
  void excluded(size_t, bool numerics) override { ++(numerics ? numerics_ : outliers_); }
  int outliers_ = 0, numerics_ = 0;
};
}  // namespace

DopplerEpochResult DopplerUpdater::update(EkfState& state, const NavState& nav, int n_ins, const Eigen::Vector3d& l_b,
                                          const Eigen::Vector3d& w_ib_b, const ObsEpoch& epoch, const SatelliteSource& source,
                                          const SignalPriorities& signals, double dt_since_last) {
  DopplerEpochResult res;
  const BlockKey drift_key{kBlockClockDrift, 0};
  // The drift's random walk since the last call (also when this epoch brings nothing).
  if (state.has(drift_key) && std::isfinite(dt_since_last) && dt_since_last > 0.0) {
    const double q = opt_.drift_noise_m_s_per_sqrt_s;
    state.add_process_noise(state.column(drift_key), 1, q * q * dt_since_last);
  }
  const StateBlock* ins = state.block({kBlockIns, 0});
  res.drift_m_s = drift_m_s_;
  if (!ins || ins->size != n_ins || !finite(nav) || !l_b.allFinite() || !w_ib_b.allFinite() || epoch.flag > 1) return res;

  // Satellites with a usable first-band Doppler and a state.
  cand_.clear();
  const auto skip = [&](Reason why) {
    count(why);
    ++(why == kBadValue ? res.bad_values : res.skipped);
  };
  for (const SatObs& so : epoch.sats) {
    const GnssSystem sys = so.sat.system;
    if (!system_used_[static_cast<size_t>(sys)]) continue;
    const SelectedSignals sig = select_signals(epoch, so, signals);
    if (!sig.code1 || !plausible_code(sig.code1->value)) {
      skip(kNoCode);
      continue;
    }
    const ObsSignal* dop = first_band_doppler(epoch, so, sig);
    if (!dop) {
      skip(kNoDoppler);
      continue;
    }
    if (!usable_doppler(*dop)) {
      skip(kBadValue);
      continue;
    }
    const int band = dop->code.band - '0';
    int k = 0;
    if (sys == GnssSystem::GLONASS && (band == 1 || band == 2)) {  // FDMA: the frequency needs the channel
      const size_t slot = static_cast<size_t>(so.sat.prn);
      if (slot >= has_glonass_fcn_.size() || !has_glonass_fcn_[slot]) {
        skip(kGloChannel);
        continue;
      }
      k = glonass_fcn_[slot];
    }
    const auto f = carrier_frequency_hz(sys, band, k);
    if (!f) {
      skip(kFreq);
      continue;
    }
    GpsTime t_tx;
    const auto st = state_at_transmission(source, so.sat, epoch.time, sig.code1->value, &t_tx);
    if (!st || !st->p_ecef.allFinite() || !st->v_ecef.allFinite() || !std::isfinite(st->ddt_s_s)) {
      skip(kNoOrbit);
      continue;
    }
    Candidate c;
    c.sat = so.sat;
    c.st = *st;
    c.rdot_obs_m_s = -wavelength_m(*f) * dop->value;
    c.cn0_dbhz = code_cn0_dbhz(epoch, so, dop->code);
    cand_.push_back(c);
  }

  // Rows at the antenna (the residuals with the nominal drift; a new drift starts at their median).
  const bool have_drift = state.has(drift_key);
  const double drift0 = have_drift ? drift_m_s_ : 0.0;
  size_t n = 0;
  DopplerRow row;
  for (const Candidate& c : cand_) {
    if (!doppler_row(c.st, nav, n_ins, l_b, w_ib_b, drift0, &row)) {
      skip(kModel);
      continue;
    }
    if (row.el_rad < opt_.elevation_mask_deg * kDegToRad) {
      skip(kElevation);
      continue;
    }
    const double s = std::max(std::sin(row.el_rad), 0.05);
    double var = opt_.range_rate_sigma_m_s * opt_.range_rate_sigma_m_s * (1.0 + 1.0 / (s * s));
    if (opt_.weighting == "elevation_cn0") {
      const double cn0 = c.cn0_dbhz > 0.0 && std::isfinite(c.cn0_dbhz) ? c.cn0_dbhz : opt_.cn0_ref_dbhz;
      var *= std::pow(10.0, (opt_.cn0_ref_dbhz - cn0) / opt_.cn0_scale_db);
    }
    const double r = c.rdot_obs_m_s - row.rdot_pred_m_s;
    if (!std::isfinite(r) || !(var > 0.0) || !std::isfinite(var)) {
      skip(kModel);
      continue;
    }
    if (obs_.size() <= n) obs_.resize(n + 1);
    ScalarMeasurement& m = obs_[n++];
    m.clear();
    m.residual = r;
    m.variance = var;
    for (int j = 0; j < n_ins; ++j)
      if (row.H_ins(j) != 0.0) m.h.push_back({ins->start + j, row.H_ins(j)});
  }
  res.rows = static_cast<int>(n);
  if (n == 0) return res;

  // A new drift starts at the median residual.
  if (!have_drift) {
    std::vector<double> r(n);
    for (size_t i = 0; i < n; ++i) r[i] = obs_[i].residual;
    std::nth_element(r.begin(), r.begin() + static_cast<long>(n / 2), r.end());
    double med = r[n / 2];
    if (n % 2 == 0) med = 0.5 * (med + *std::max_element(r.begin(), r.begin() + static_cast<long>(n / 2)));
    if (!state.add_block(drift_key, opt_.drift_initial_sigma_m_s * opt_.drift_initial_sigma_m_s)) {
      count(kNoRoom);
      res.outcome = UpdateOutcome::RejectedMissingBlock;
      return res;
    }
    ins = state.block({kBlockIns, 0});  // (blocks are appended: the INS block did not move)
    drift_m_s_ = med;
    for (size_t i = 0; i < n; ++i) obs_[i].residual -= med;
    res.drift_started = true;
  }
  const int cd = state.column(drift_key);
  for (size_t i = 0; i < n; ++i) obs_[i].h.push_back({cd, 1.0});

  // Data snooping over the epoch, then the majority check.
  use_.assign(n, 1);
  if (!prior_ || prior_->capacity() != state.capacity()) prior_ = std::make_unique<EkfState>(state.capacity());
  CountingListener listener;
  const SnoopingResult sr = update_with_data_snooping(state, *prior_, obs_, n, use_, gate_, kMinRedundancy, listener);
  res.outliers = sr.excluded;
  if (2 * sr.excluded > static_cast<int>(n) || sr.applied == 0) {
    state.copy_from(*prior_);  // as before the rows (the drift block, if new, stays with its prior)
    count(kEpochRejected);
    res.epoch_rejected = true;
    res.outcome = UpdateOutcome::RejectedChiSquare;
    res.drift_m_s = drift_m_s_;
    return res;
  }
  count(kOutlier, listener.outliers_);
  count(kNumerics, listener.numerics_);
  res.applied = sr.applied;
  res.nis = sr.nis;
  res.dof = std::max(1, sr.applied - (res.drift_started ? 1 : 0));
  res.drift_m_s = drift_m_s_ + state.dx()(cd);
  res.outcome = UpdateOutcome::Applied;
  return res;
}

}  // namespace gilnav
