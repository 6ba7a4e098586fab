// IMU synthesis from a truth trajectory: ideal specific force and angular rate in the ECEF mechanization
// the INS uses (include/gilnav/ins/earth_model.hpp), then a per-axis error model.
//
// Ideal measurements (a_e = d2p_ecef/dt2 and v_e = dp_ecef/dt in the rotating ECEF frame):
//   inertial acceleration  a_i = a_e + 2 w_ie x v_e + w_ie x (w_ie x p_e) = f + G(p_e)
//   =>  f_b    = R_b_e (a_e + 2 w_ie x v_e - g_e(p_e)),  g_e = G - w_ie x (w_ie x p_e) (normal gravity)
//       w_ib_b = w_eb_b + R_b_e w_ie_e
// Increments over (t - dt, t]: dtheta_b = integral of w_ib_b, dv_b = integral of f_b (body-frame
// integrals, as a strapdown IMU outputs them: coning and sculling are left to the mechanization),
// computed by 4-point Gauss-Legendre quadrature of the analytic rates (exact to ~1e-15 relative).
//
// Error model, per axis, applied identically to rates and increments:
//   meas = (I + diag(scale)) (I + M) ideal + b_const + b_gm(t) + white
//   M: misalignment, off-diagonal small angles (6 independent, non-orthogonal axes), zero diagonal;
//   b_gm: first-order Gauss-Markov, b_{k+1} = exp(-dt/tau) b_k + sigma sqrt(1 - exp(-2dt/tau)) n_k,
//         started from its stationary distribution;
//   white: rate noise with sigma = ARW / sqrt(dt) (gyro) and VRW / sqrt(dt) (accel) per sample, i.e.
//         increment noise sigma = ARW sqrt(dt), VRW sqrt(dt).
// Constant bias, scale factor and misalignment are either drawn per axis from N(0, value^2) with the
// seed (random_constants = true) or set to +value on every axis / element (false). All draws use
// std::mt19937_64 with the seed (reproducible with the same standard library).
#pragma once

#include <Eigen/Core>
#include <random>
#include <string>
#include <vector>

#include "gilnav/core/time.hpp"
#include "gilnav/io/imu_file.hpp"
#include "gilnav/sim/trajectory_generator.hpp"

namespace gilnav {

class Config;

enum class ImuGrade { Ideal, Tactical, Mems };
// "ideal", "tactical", "mems"; throws Error otherwise.
ImuGrade parse_imu_grade(const std::string& name);

// Error figures in the units of their names (converted once, in ImuSynthesizer).
struct ImuErrorOptions {
  double gyro_bias_deg_per_h = 0.0;
  double accel_bias_mgal = 0.0;  // 1 mGal = 1e-5 m/s^2
  double gyro_bias_instability_deg_per_h = 0.0;  // sigma of the Gauss-Markov process
  double accel_bias_instability_mgal = 0.0;
  double bias_correlation_time_s = 3600.0;
  double arw_deg_per_sqrt_h = 0.0;
  double vrw_m_per_s_per_sqrt_h = 0.0;
  double gyro_scale_factor_ppm = 0.0;
  double accel_scale_factor_ppm = 0.0;
  double gyro_misalignment_mrad = 0.0;
  double accel_misalignment_mrad = 0.0;
  bool random_constants = true;
  int seed = 1;

  // GIL paper Table 3 (gyro bias, accel bias, ARW, VRW for MEMS); the rest are this project's choices:
  //   tactical: 0.3 deg/h, 100 mGal, ARW 0.01 deg/sqrt(h), VRW 0.03 m/s/sqrt(h) (chosen), bias
  //             instability 0.1 deg/h and 30 mGal over 3600 s, scale factor 100 ppm, misalignment 0.1 mrad;
  //   mems:     8 deg/h, 1500 mGal, ARW 0.34 deg/sqrt(h), VRW 0.18 m/s/sqrt(h), bias instability 3 deg/h
  //             and 500 mGal over 1000 s, scale factor 1000 ppm, misalignment 1 mrad;
  //   ideal:    all zero.
  static ImuErrorOptions preset(ImuGrade grade);

  // Keys imu.grade (preset applied first, then the others override it), imu.gyro_bias_deg_per_h,
  // imu.accel_bias_mgal, imu.gyro_bias_instability_deg_per_h, imu.accel_bias_instability_mgal,
  // imu.bias_correlation_time_s, imu.arw_deg_per_sqrt_h, imu.vrw_m_per_s_per_sqrt_h,
  // imu.gyro_scale_factor_ppm, imu.accel_scale_factor_ppm, imu.gyro_misalignment_mrad,
  // imu.accel_misalignment_mrad, imu.random_constants, imu.seed.
  void load(Config& cfg);
};

// One IMU sample at time t: instantaneous rates at t and increments over (t - dt, t].
struct ImuMeasurement {
  GpsTime time;
  double t = 0.0;   // s since the start of the drive
  double dt = 0.0;  // s, interval of the increments
  Eigen::Vector3d w_ib_b = Eigen::Vector3d::Zero();    // rad/s, FRD body
  Eigen::Vector3d f_b = Eigen::Vector3d::Zero();       // m/s^2, FRD body
  Eigen::Vector3d dtheta_b = Eigen::Vector3d::Zero();  // rad
  Eigen::Vector3d dv_b = Eigen::Vector3d::Zero();      // m/s
};

// Ideal rates from a truth sample.
void ideal_imu_rates(const Truth& truth, Eigen::Vector3d& w_ib_b, Eigen::Vector3d& f_b);
// Ideal (error-free) measurement at t with increments over (t - dt, t].
ImuMeasurement ideal_imu(const TrajectoryGenerator& traj, double t, double dt);

// Increments of measurements as records of the IMU text file.
std::vector<ImuRecord> imu_records(const std::vector<ImuMeasurement>& m);

class ImuSynthesizer {
 public:
  ImuSynthesizer(const ImuErrorOptions& opt, double rate_hz);

  // Samples at t_begin, t_begin + dt, ... up to t_end (inclusive within 1e-9 s); errors continue from
  // the previous call (the Gauss-Markov state and the noise sequence carry on).
  std::vector<ImuMeasurement> generate(const TrajectoryGenerator& traj, double t_begin, double t_end);
  // Applies the error model to one ideal measurement (advances the Gauss-Markov state by dt).
  ImuMeasurement corrupt(const ImuMeasurement& ideal);

  double dt() const { return dt_; }
  // The drawn constants, SI: rad/s, m/s^2, dimensionless.
  const Eigen::Vector3d& gyro_bias() const { return bg_; }
  const Eigen::Vector3d& accel_bias() const { return ba_; }
  const Eigen::Vector3d& gyro_gm_bias() const { return gm_g_; }  // current Gauss-Markov part
  const Eigen::Vector3d& accel_gm_bias() const { return gm_a_; }
  const Eigen::Matrix3d& gyro_error_matrix() const { return Kg_; }  // (I + diag(scale)) (I + M)
  const Eigen::Matrix3d& accel_error_matrix() const { return Ka_; }
  double gyro_white_sigma() const { return sg_white_; }   // rad/s per sample
  double accel_white_sigma() const { return sa_white_; }  // m/s^2 per sample

 private:
  double normal() { return nd_(rng_); }
  Eigen::Vector3d normal3() { return {normal(), normal(), normal()}; }

  double dt_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> nd_{0.0, 1.0};
  Eigen::Vector3d bg_, ba_, gm_g_, gm_a_;
  Eigen::Matrix3d Kg_, Ka_;
  double sg_gm_, sa_gm_, phi_gm_, sg_white_, sa_white_;
};

}  // namespace gilnav
