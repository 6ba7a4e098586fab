#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/filter/ppp_filter.hpp"

namespace gilnav {

std::vector<GnssSystem> parse_systems(const std::vector<std::string>& letters, const std::string& origin, const std::string& key);

void PppOptions::load(Config& cfg) {
  std::vector<std::string> sys;
  for (GnssSystem s : systems) sys.emplace_back(1, system_letter(s));
  cfg.get("ppp.systems", sys);
  systems = parse_systems(sys, cfg.origin(), "ppp.systems");
  cfg.get("ppp.elevation_mask_deg", elevation_mask_deg, 0.0, 90.0);
  cfg.get_positive("ppp.code_sigma_m", code_sigma_m);
  cfg.get_positive("ppp.phase_sigma_m", phase_sigma_m);
  cfg.get_positive("ppp.iono_free_noise_factor", iono_free_noise_factor);
  cfg.get("ppp.weighting", weighting, {"elevation", "elevation_cn0"});
  cfg.get("ppp.cn0_ref_dbhz", cn0_ref_dbhz, 10.0, 70.0);
  cfg.get("ppp.cn0_scale_db", cn0_scale_db, 1.0, 100.0);
  cfg.get("ppp.code_correlation_time_s", code_correlation_time_s, 0.0, 3600.0);
  cfg.get("ppp.phase_correlation_time_s", phase_correlation_time_s, 0.0, 3600.0);
  cfg.get("ppp.gate_probability", gate_probability, 0.5, 0.9999999);
  cfg.get_positive("ppp.initial_position_sigma_m", initial_position_sigma_m);
  cfg.get("ppp.kinematic_position_noise_m_per_sqrt_s", kinematic_position_noise_m_per_sqrt_s, 0.0);
  cfg.get_positive("ppp.clock_sigma_m", clock_sigma_m);
  cfg.get_positive("ppp.zwd_initial_sigma_m", zwd_initial_sigma_m);
  cfg.get("ppp.zwd_noise_m_per_sqrt_h", zwd_noise_m_per_sqrt_h, 0.0);
  cfg.get("ppp.estimate_gradients", estimate_gradients);
  cfg.get_positive("ppp.gradient_initial_sigma_m", gradient_initial_sigma_m);
  cfg.get("ppp.gradient_noise_m_per_sqrt_h", gradient_noise_m_per_sqrt_h, 0.0);
  cfg.get_positive("ppp.ambiguity_sigma_m", ambiguity_sigma_m);
  cfg.get_positive("ppp.max_gap_s", max_gap_s);
  cfg.get("ppp.exclude_eclipsing", exclude_eclipsing);
  cfg.get_positive("ppp.eclipse_sigma_factor", eclipse_sigma_factor);
  cfg.get_positive("ppp.uncalibrated_satellite_sigma_factor", uncalibrated_satellite_sigma_factor);
  cfg.get("ppp.exclude_sats", exclude_sats);
  for (const auto& s : exclude_sats)
    if (!SatId::parse(s)) throw ConfigError(cfg.origin(), "ppp.exclude_sats", "'" + s + "' is not a satellite (e.g. G05)");
  cfg.get_positive("ppp.slip_gf_threshold_m", slip.gf_threshold_m);
  cfg.get_positive("ppp.slip_mw_sigma_factor", slip.mw_sigma_factor);
  cfg.get_positive("ppp.slip_max_gap_s", slip.max_gap_s);
  // The other CycleSlipOptions (cycle_slip.hpp), ppp.slip_ + the field's name, ranges as in
  // CycleSlipOptions::validate.
  cfg.get("ppp.slip_gf_scale_elevation_deg", slip.gf_scale_elevation_deg, 0.0, 90.0);
  cfg.get("ppp.slip_gf_max_scale", slip.gf_max_scale, 1.0);
  cfg.get("ppp.slip_gf_fit_points", slip.gf_fit_points, 1, kMaxGfFitPoints);
  cfg.get("ppp.slip_gf_sigma_factor", slip.gf_sigma_factor, 0.0);
  cfg.get("ppp.slip_mw_min_threshold_cycles", slip.mw_min_threshold_cycles, 0.0);
  cfg.get("ppp.slip_mw_min_sigma_cycles", slip.mw_min_sigma_cycles, 0.0);
  cfg.get("ppp.slip_mw_prior_sigma_cycles", slip.mw_prior_sigma_cycles, 0.0);
  cfg.get_positive("ppp.slip_doppler_threshold_cycles", slip.doppler_threshold_cycles);
  cfg.get("ppp.slip_doppler_threshold_cycles_per_s", slip.doppler_threshold_cycles_per_s, 0.0);
  cfg.get("ppp.slip_doppler_check_dual_frequency", slip.doppler_check_dual_frequency);
  cfg.get("ppp.solid_tide", model.solid_tide);
  cfg.get("ppp.satellite_antenna", model.satellite_antenna);
  cfg.get("ppp.galileo_fallback_pco_m", model.galileo_fallback_pco_m);
  if (!model.galileo_fallback_pco_m.empty() && model.galileo_fallback_pco_m.size() != 3)
    throw ConfigError(cfg.origin(), "ppp.galileo_fallback_pco_m", "needs [x, y, z] in metres, or [] for none");
  cfg.get("ppp.receiver_antenna", model.receiver_antenna);
  cfg.get("ppp.shapiro", model.shapiro);
  cfg.get("ppp.wind_up", model.wind_up);
  cfg.get("ppp.mapping_function", model.mapping_function, {"gmf", "niell"});
}

}  // namespace gilnav
