#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/fgo/fgo_estimator.hpp"

namespace gilnav {

void FgoOptions::load(Config& cfg) {
  cfg.get("fgo.window_size", window_size, 2, 1000);
  cfg.get("fgo.motion", motion, {"ins", "static"});
  cfg.get("fgo.factors.gnss", gnss_factors, {"ppp", "dd", "position", "none"});
  cfg.get_positive("fgo.dd.code_sigma_m", dd_code_sigma_m);
  cfg.get_positive("fgo.dd.doppler_sigma_m_s", dd_doppler_sigma_m_s);
  cfg.get("fgo.dd.doppler", dd_doppler);
  cfg.get_positive("fgo.dd.clock_drift_noise_m_s_per_sqrt_s", dd_clock_drift_noise_m_s_per_sqrt_s);
  cfg.get("fgo.dd.base_position_ecef_m", dd_base_position_ecef_m);
  if (!dd_base_position_ecef_m.empty() && dd_base_position_ecef_m.size() != 3)
    throw Error("fgo.dd.base_position_ecef_m: three ECEF coordinates [m], or empty for the base file's header position");
  cfg.get("fgo.factors.lidar", lidar_factors);
  cfg.get("fgo.lidar_pairs", lidar_pairs, 1, 50);
  cfg.get("fgo.lidar_max_correspondences", lidar_max_correspondences, 6, 100000);
  cfg.get("fgo.output_covariance", output_covariance);
  cfg.get("fgo.covariance_interval_s", covariance_interval_s, 0.0, 3600.0);
  cfg.get("fgo.max_keyframe_interval_s", max_keyframe_interval_s, 0.01, 10.0);
  cfg.get("fgo.lidar_keyframe_min_interval_s", lidar_keyframe_min_interval_s, 0.0, 10.0);
  cfg.get("fgo.loss", loss, {"huber", "cauchy", "none"});
  cfg.get("fgo.gnss_loss_sigmas", gnss_loss_sigmas, 0.1, 1e3);
  cfg.get("fgo.lidar_loss_sigmas", lidar_loss_sigmas, 0.1, 1e3);
  cfg.get("fgo.solver.max_iterations", max_iterations, 1, 1000);
  cfg.get("fgo.solver.max_time_s", max_solver_time_s, 1e-3, 1e4);
  cfg.get("fgo.init_after_s", init_after_s, 0.0, 1e5);
  cfg.get("fgo.reintegrate_accel_bias_m_s2", reintegrate_accel_bias_m_s2, 1e-6, 10.0);
  double gyro_deg_h = reintegrate_gyro_bias_rad_s * 180.0 / 3.14159265358979323846 * 3600.0;
  cfg.get("fgo.reintegrate_gyro_bias_deg_h", gyro_deg_h, 1e-3, 1e5);
  reintegrate_gyro_bias_rad_s = gyro_deg_h * 3.14159265358979323846 / 180.0 / 3600.0;
  cfg.get("fgo.gnss_outlier_sigmas", gnss_outlier_sigmas, 1.0, 1e3);
  cfg.get("fgo.gnss_outlier_rounds", gnss_outlier_rounds, 0, 100);
  cfg.get("fgo.batch.max_iterations", batch_max_iterations, 1, 10000);
  cfg.get("fgo.batch.max_time_s", batch_max_time_s, 0.1, 1e6);
  cfg.get("fgo.batch.outlier_rounds", batch_outlier_rounds, 0, 20);
  cfg.get("fgo.batch.outlier_sigmas", batch_outlier_sigmas, 1.0, 1e3);
  cfg.get("fgo.batch.multiscan_neighbours", multiscan_neighbours, 0, 20);
}

}  // namespace gilnav
