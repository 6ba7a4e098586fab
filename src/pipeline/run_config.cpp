#include "gilnav/pipeline/run_config.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/io/byte_output.hpp"
#include "gilnav/io/nmea.hpp"

namespace gilnav {

void OutputOptions::load(Config& cfg) {
  cfg.get("output.trajectory_formats", trajectory_formats);
  cfg.get("output.update_log", update_log);
  for (const auto& f : trajectory_formats)
    if (f != "tum" && f != "kitti" && f != "pos" && f != "kml")
      throw ConfigError(cfg.origin(), "output.trajectory_formats", "unknown format '" + f + "' (tum, kitti, pos, kml)");
  cfg.get("output.pos_time", pos_time, {"calendar", "week_tow"});
  cfg.get("output.kml_interval_s", kml_interval_s, 0.0);
  cfg.get("output.nmea", nmea);
  for (const auto& uri : nmea) parse_byte_output_uri(uri, cfg.origin(), "output.nmea");
  cfg.get_positive("output.nmea_rate_hz", nmea_rate_hz);
  cfg.get("output.nmea_sentences", nmea_sentences);
  for (const auto& s : nmea_sentences)
    if (!parse_nmea_sentence(s))
      throw ConfigError(cfg.origin(), "output.nmea_sentences", "unknown sentence '" + s + "' (GGA, RMC, GST, VTG)");
  cfg.get("output.nmea_talker", nmea_talker);
  if (nmea_talker.size() != 2 || !std::isupper(static_cast<unsigned char>(nmea_talker[0])) ||
      !std::isupper(static_cast<unsigned char>(nmea_talker[1])))
    throw ConfigError(cfg.origin(), "output.nmea_talker", "'" + nmea_talker + "' is not two upper-case letters (GN, GP, ...)");
  cfg.get("output.nmea_tcp_max_clients", nmea_tcp_max_clients, 1, 64);
  cfg.get_positive("output.nmea_tcp_stall_s", nmea_tcp_stall_s);
  cfg.get("output.nmea_tcp_send_buffer_bytes", nmea_tcp_send_buffer_bytes, 0, 64 << 20);
}

void InputOptions::load(Config& cfg) {
  cfg.get("input.obs", obs);
  cfg.get("input.nav", nav);
  cfg.get("input.sp3", sp3);
  cfg.get("input.clk", clk);
  cfg.get("input.satellite_antex", satellite_antex);
  cfg.get("input.receiver_antenna", receiver_antenna);
  cfg.get("input.code_biases", code_biases);
  cfg.get("input.position_fixes", position_fixes);
  cfg.get("input.lidar_index", lidar_index);
  cfg.get("input.base_obs", base_obs);
}

void LidarRunOptions::load(Config& cfg) {
  cfg.get("lidar.rings", geometry.rings, 0, 256);
  cfg.get_positive("lidar.rotation_hz", geometry.rotation_hz);
  cfg.get("lidar.min_features", min_features, 0);
  features.load(cfg);
  update.load(cfg);
}

const std::vector<std::string>& run_modes() {
  static const std::vector<std::string> modes{"spp", "ppp_static", "ppp_kinematic", "ppp_ins", "lc_ins", "ins_only", "gil", "lio", "fgo_ss", "fgo_ds"};
  return modes;
}

void RunOptions::load(Config& cfg) {
  cfg.get("run.mode", mode, run_modes());
  std::vector<std::string> win;
  for (const auto& w : outages) win.push_back(std::to_string(w.first) + ":" + std::to_string(w.second));
  cfg.get("run.outages", win);
  outages.clear();
  for (const auto& w : win) {
    const auto c = w.find(':');
    char* e1 = nullptr;
    char* e2 = nullptr;
    const double a = c == std::string::npos ? 0.0 : std::strtod(w.c_str(), &e1);
    const double b = c == std::string::npos ? 0.0 : std::strtod(w.c_str() + c + 1, &e2);
    if (c == std::string::npos || e1 != w.c_str() + c || *e2 != '\0' || !std::isfinite(a) || !std::isfinite(b) || !(b > a) || a < 0 ||
        b > 604800.0)
      throw ConfigError(cfg.origin(), "run.outages", "'" + w + "' is not a window TOW0:TOW1 (GPST seconds of week, TOW0 < TOW1)");
    outages.emplace_back(a, b);
  }
  auto time_pair = [&](const char* wk, const char* tw, std::optional<GpsTime>& out) {
    int week = out ? out->week() : -1;
    double tow = out ? out->tow() : -1.0;
    cfg.get(wk, week, -1, 10000);
    cfg.get(tw, tow, -1.0, 604800.0);
    if ((week >= 0) != (tow >= 0.0)) throw ConfigError(cfg.origin(), week >= 0 ? tw : wk, "give both the week and the time of week");
    if (week >= 0) out = GpsTime::from_week_tow(week, tow);
  };
  time_pair("run.start_week", "run.start_tow", start);
  time_pair("run.end_week", "run.end_tow", end);
  cfg.get("run.interval_s", interval_s, 0.0);
  if (start && end && *end < *start) throw ConfigError(cfg.origin(), "run.end_tow", "the run ends before it starts");
}

void ExtrinsicsOptions::load(Config& cfg) {
  cfg.get("extrinsics.p_b_antenna_m", p_b_antenna_m);
  std::vector<double> r(R_b_l.data(), R_b_l.data() + 9);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[static_cast<size_t>(3 * i + j)] = R_b_l(i, j);
  cfg.get("extrinsics.R_b_l_row_major", r);
  if (r.size() != 9) throw ConfigError(cfg.origin(), "extrinsics.R_b_l_row_major", "needs 9 numbers (row-major 3x3)");
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R_b_l(i, j) = r[static_cast<size_t>(3 * i + j)];
  if (!((R_b_l.transpose() * R_b_l - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6) || !(R_b_l.determinant() > 0.0))
    throw ConfigError(cfg.origin(), "extrinsics.R_b_l_row_major", "is not a rotation matrix (orthonormal, determinant +1)");
  cfg.get("extrinsics.p_b_l_m", p_b_l_m);
}

RunConfig RunConfig::load(Config& cfg) {
  RunConfig rc;
  rc.run.load(cfg);
  rc.extrinsics.load(cfg);
  rc.input.load(cfg);
  rc.lidar.load(cfg);
  rc.output.load(cfg);
  rc.signals.load(cfg);
  rc.ephemeris.load(cfg);
  rc.spp.load(cfg);
  rc.ppp.load(cfg);
  rc.eval.load(cfg);
  rc.ins.load(cfg);
  rc.filter.load(cfg);
  rc.lc.load(cfg);
  rc.vehicle.load(cfg);
  rc.imu.load(cfg);
  rc.rt.load(cfg);
  rc.fgo.load(cfg);
  rc.fgo.mode = rc.run.fgo_mode() ? rc.run.mode : "fgo_ss";
  cfg.get_positive("doppler.velocity_sigma_m_s", rc.doppler.doppler_sigma_m_s);
  cfg.get_positive("doppler.outlier_sigma_factor", rc.doppler.outlier_sigma_factor);
  rc.doppler.elevation_mask_deg = rc.spp.elevation_mask_deg;
  rc.doppler_update.load(cfg);
  rc.doppler_update.elevation_mask_deg = rc.ppp.elevation_mask_deg;
  cfg.require_all_used();
  return rc;
}

InsEstimatorOptions ins_estimator_options(const RunConfig& cfg) {
  InsEstimatorOptions o;
  o.mode = cfg.run.mode;
  o.ins = cfg.ins;
  o.filter = cfg.filter;
  o.signals = cfg.signals;
  o.spp = cfg.spp;
  o.ppp = cfg.ppp;
  o.doppler = cfg.doppler;
  o.doppler_update = cfg.doppler_update;
  o.lc = cfg.lc;
  o.vehicle = cfg.vehicle;
  o.p_b_antenna_m = cfg.extrinsics.p_b_antenna_m;
  o.T_b_l.R_b_l = cfg.extrinsics.R_b_l;
  o.T_b_l.p_b_l = cfg.extrinsics.p_b_l_m;
  o.lidar_geometry = cfg.lidar.geometry;
  o.features = cfg.lidar.features;
  o.lidar_update = cfg.lidar.update;
  o.min_features = cfg.lidar.min_features;
  return o;
}

}  // namespace gilnav
