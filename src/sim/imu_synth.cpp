#include "gilnav/sim/imu_synth.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/ins/earth_model.hpp"

namespace gilnav {
namespace {

constexpr double kMgal = 1e-5;                           // m/s^2
constexpr double kDegPerH = kDegToRad / 3600.0;          // rad/s
constexpr double kDegPerSqrtH = kDegToRad / 60.0;        // rad/sqrt(s)
constexpr double kMPerSPerSqrtH = 1.0 / 60.0;            // m/s/sqrt(s)

}  // namespace

ImuGrade parse_imu_grade(const std::string& name) {
  if (name == "ideal") return ImuGrade::Ideal;
  if (name == "tactical") return ImuGrade::Tactical;
  if (name == "mems") return ImuGrade::Mems;
  throw Error("unknown IMU grade '" + name + "' (expected ideal, tactical or mems)");
}

ImuErrorOptions ImuErrorOptions::preset(ImuGrade grade) {
  ImuErrorOptions o;
  switch (grade) {
    case ImuGrade::Ideal:
      break;
    case ImuGrade::Tactical:
      o.gyro_bias_deg_per_h = 0.3;
      o.accel_bias_mgal = 100.0;
      o.arw_deg_per_sqrt_h = 0.01;
      o.vrw_m_per_s_per_sqrt_h = 0.03;
      o.gyro_bias_instability_deg_per_h = 0.1;
      o.accel_bias_instability_mgal = 30.0;
      o.bias_correlation_time_s = 3600.0;
      o.gyro_scale_factor_ppm = o.accel_scale_factor_ppm = 100.0;
      o.gyro_misalignment_mrad = o.accel_misalignment_mrad = 0.1;
      break;
    case ImuGrade::Mems:
      o.gyro_bias_deg_per_h = 8.0;
      o.accel_bias_mgal = 1500.0;
      o.arw_deg_per_sqrt_h = 0.34;
      o.vrw_m_per_s_per_sqrt_h = 0.18;
      o.gyro_bias_instability_deg_per_h = 3.0;
      o.accel_bias_instability_mgal = 500.0;
      o.bias_correlation_time_s = 1000.0;
      o.gyro_scale_factor_ppm = o.accel_scale_factor_ppm = 1000.0;
      o.gyro_misalignment_mrad = o.accel_misalignment_mrad = 1.0;
      break;
  }
  return o;
}

void ImuErrorOptions::load(Config& cfg) {
  std::string grade = "custom";
  cfg.get("imu.grade", grade, {"custom", "ideal", "tactical", "mems"});
  if (grade != "custom") *this = preset(parse_imu_grade(grade));
  cfg.get("imu.gyro_bias_deg_per_h", gyro_bias_deg_per_h, 0.0);
  cfg.get("imu.accel_bias_mgal", accel_bias_mgal, 0.0);
  cfg.get("imu.gyro_bias_instability_deg_per_h", gyro_bias_instability_deg_per_h, 0.0);
  cfg.get("imu.accel_bias_instability_mgal", accel_bias_instability_mgal, 0.0);
  cfg.get_positive("imu.bias_correlation_time_s", bias_correlation_time_s);
  cfg.get("imu.arw_deg_per_sqrt_h", arw_deg_per_sqrt_h, 0.0);
  cfg.get("imu.vrw_m_per_s_per_sqrt_h", vrw_m_per_s_per_sqrt_h, 0.0);
  cfg.get("imu.gyro_scale_factor_ppm", gyro_scale_factor_ppm, 0.0);
  cfg.get("imu.accel_scale_factor_ppm", accel_scale_factor_ppm, 0.0);
  cfg.get("imu.gyro_misalignment_mrad", gyro_misalignment_mrad, 0.0);
  cfg.get("imu.accel_misalignment_mrad", accel_misalignment_mrad, 0.0);
  cfg.get("imu.random_constants", random_constants);
  cfg.get("imu.seed", seed, 0);
}

void ideal_imu_rates(const Truth& tr, Eigen::Vector3d& w_ib_b, Eigen::Vector3d& f_b) {
  const Eigen::Vector3d w_ie = w_ie_ecef();
  const Eigen::Matrix3d R_b_e = tr.R_e_b.transpose();
  f_b = R_b_e * (tr.a_ecef + 2.0 * w_ie.cross(tr.v_ecef) - gravity_ecef(tr.p_ecef));
  w_ib_b = tr.w_eb_b + R_b_e * w_ie;
}

ImuMeasurement ideal_imu(const TrajectoryGenerator& traj, double t, double dt) {
  static constexpr double kX[2] = {0.3399810435848563, 0.8611363115940526};
  static constexpr double kW[2] = {0.6521451548625461, 0.3478548451374538};
  ImuMeasurement m;
  m.t = t;
  m.dt = dt;
  const Truth tr = traj.sample(t);
  m.time = tr.time;
  ideal_imu_rates(tr, m.w_ib_b, m.f_b);
  const double mid = t - 0.5 * dt, h = 0.5 * dt;
  for (int i = 0; i < 2; ++i)
    for (int sg = -1; sg <= 1; sg += 2) {
      Eigen::Vector3d w, f;
      ideal_imu_rates(traj.sample(mid + sg * h * kX[i]), w, f);
      m.dtheta_b += kW[i] * h * w;
      m.dv_b += kW[i] * h * f;
    }
  return m;
}

ImuSynthesizer::ImuSynthesizer(const ImuErrorOptions& o, double rate_hz) : rng_(static_cast<uint64_t>(o.seed)) {
  if (!(rate_hz > 0.0)) throw Error("IMU rate must be > 0");
  if (!(o.bias_correlation_time_s > 0.0)) throw Error("IMU bias correlation time must be > 0");
  dt_ = 1.0 / rate_hz;
  const double bg = o.gyro_bias_deg_per_h * kDegPerH, ba = o.accel_bias_mgal * kMgal;
  const double sfg = o.gyro_scale_factor_ppm * 1e-6, sfa = o.accel_scale_factor_ppm * 1e-6;
  const double mg = o.gyro_misalignment_mrad * 1e-3, ma = o.accel_misalignment_mrad * 1e-3;
  auto draw3 = [&](double v) -> Eigen::Vector3d { return o.random_constants ? Eigen::Vector3d(v * normal3()) : Eigen::Vector3d::Constant(v); };
  auto misalign = [&](double v) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (r != c) M(r, c) = o.random_constants ? v * normal() : v;
    return M;
  };
  bg_ = draw3(bg);
  ba_ = draw3(ba);
  const Eigen::Vector3d sg = draw3(sfg), sa = draw3(sfa);
  Kg_ = (Eigen::Matrix3d::Identity() + Eigen::Matrix3d(sg.asDiagonal())) * (Eigen::Matrix3d::Identity() + misalign(mg));
  Ka_ = (Eigen::Matrix3d::Identity() + Eigen::Matrix3d(sa.asDiagonal())) * (Eigen::Matrix3d::Identity() + misalign(ma));
  sg_gm_ = o.gyro_bias_instability_deg_per_h * kDegPerH;
  sa_gm_ = o.accel_bias_instability_mgal * kMgal;
  phi_gm_ = std::exp(-dt_ / o.bias_correlation_time_s);
  gm_g_ = sg_gm_ * normal3();
  gm_a_ = sa_gm_ * normal3();
  sg_white_ = o.arw_deg_per_sqrt_h * kDegPerSqrtH / std::sqrt(dt_);
  sa_white_ = o.vrw_m_per_s_per_sqrt_h * kMPerSPerSqrtH / std::sqrt(dt_);
}

ImuMeasurement ImuSynthesizer::corrupt(const ImuMeasurement& ideal) {
  ImuMeasurement m = ideal;
  const double q = std::sqrt(1.0 - phi_gm_ * phi_gm_);
  gm_g_ = phi_gm_ * gm_g_ + sg_gm_ * q * normal3();
  gm_a_ = phi_gm_ * gm_a_ + sa_gm_ * q * normal3();
  const Eigen::Vector3d ng = sg_white_ * normal3(), na = sa_white_ * normal3();
  const Eigen::Vector3d eg = bg_ + gm_g_ + ng, ea = ba_ + gm_a_ + na;
  m.w_ib_b = Kg_ * ideal.w_ib_b + eg;
  m.f_b = Ka_ * ideal.f_b + ea;
  m.dtheta_b = Kg_ * ideal.dtheta_b + eg * ideal.dt;
  m.dv_b = Ka_ * ideal.dv_b + ea * ideal.dt;
  return m;
}

std::vector<ImuRecord> imu_records(const std::vector<ImuMeasurement>& m) {
  std::vector<ImuRecord> out;
  out.reserve(m.size());
  for (const auto& x : m) {
    ImuRecord r;
    r.t = x.time;
    r.dt = x.dt;
    r.dtheta_b = x.dtheta_b;
    r.dv_b = x.dv_b;
    out.push_back(r);
  }
  return out;
}

std::vector<ImuMeasurement> ImuSynthesizer::generate(const TrajectoryGenerator& traj, double t_begin, double t_end) {
  std::vector<ImuMeasurement> out;
  const long n = static_cast<long>(std::floor((t_end - t_begin) / dt_ + 1e-9));
  out.reserve(static_cast<size_t>(std::max(0L, n + 1)));
  for (long k = 0; k <= n; ++k) out.push_back(corrupt(ideal_imu(traj, t_begin + static_cast<double>(k) * dt_, dt_)));
  return out;
}

}  // namespace gilnav
