// InsEstimator: alignment, the heading reset from a GNSS course, and the published solution.
#include <algorithm>
#include <cmath>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/filter/ins_estimator.hpp"
#include "gilnav/ins/alignment.hpp"
#include "imu_window.hpp"

namespace gilnav {
namespace {

// Velocity sigma after a reset that has no velocity measurement [m/s].
constexpr double kUnknownVelocitySigma = 0.5;

Eigen::Matrix3d R_ned_at(const Eigen::Vector3d& p_ecef) {
  const Geodetic g = geodetic_from_ecef(p_ecef);
  return R_ned_ecef(g.lat, g.lon);
}

}  // namespace

void InsEstimator::try_align(const GpsTime& t, const Eigen::Vector3d& p_ant, double p_sigma, const std::optional<Eigen::Vector3d>& v,
                             double v_sigma) {
  if (!have_last_imu_ || !window_->full()) {
    bump(epoch_failures_, "alignment: waiting for the IMU window (filter.align_window_s)");
    return;
  }
  if (std::abs(t - last_imu_t_) > 0.5) {
    bump(epoch_failures_, "alignment: no IMU data at the GNSS time");
    return;
  }
  const ImuWindowStats w = window_->stats();
  const Geodetic g = geodetic_from_ecef(p_ant);
  InsOptions io = opt_.ins;
  Eigen::Matrix3d R_e_b;
  Eigen::Vector3d v0 = Eigen::Vector3d::Zero();
  if (is_stationary(w, opt_.ins)) {
    StaticAlignment a;
    try {
      a = align_static(w, g, opt_.ins);
    } catch (const Error& e) {
      // A unit mistake (the gravity check): the run cannot align; say why once, keep trying.
      if (counted(epoch_failures_, "alignment refused: gravity check failed (see warnings)") == 0) warn(e.what());
      bump(epoch_failures_, "alignment refused: gravity check failed (see warnings)");
      return;
    }
    R_e_b = a.R_e_b;
    heading_unknown_ = !a.heading_known;
    io.init.roll_pitch = std::max(io.init.roll_pitch, a.roll_pitch_sigma);
    io.init.heading = heading_unknown_ ? opt_.filter.unknown_heading_sigma_deg * kDegToRad : std::max(io.init.heading, a.heading_sigma);
    io.init.velocity = opt_.vehicle.zupt_sigma_m_s;
    if (heading_unknown_) warn(to_string(t) + ": static alignment (roll " + std::to_string(a.euler.roll * kRadToDeg) + " deg, pitch " +
                               std::to_string(a.euler.pitch * kRadToDeg) + " deg); heading from the GNSS course once moving (" + a.note + ")");
  } else {
    if (!v) {
      bump(epoch_failures_, "alignment: moving, no GNSS velocity");
      return;
    }
    const auto m = align_from_velocity(*v, v_sigma, p_ant, opt_.ins);
    if (!m) {
      bump(epoch_failures_, "alignment: moving below ins.align_min_speed_m_s");
      return;
    }
    R_e_b = m->R_e_b;
    v0 = *v;
    heading_unknown_ = false;
    io.init.heading = std::max(io.init.heading, m->heading_sigma);
    io.init.roll_pitch = std::max({io.init.roll_pitch, m->pitch_sigma, m->roll_sigma});
    io.init.velocity = std::max(io.init.velocity, v_sigma);
  }
  io.init.position = std::max(io.init.position, p_sigma);
  nav_ = NavState{};
  nav_.t = last_imu_t_;
  nav_.R_e_b = R_e_b;
  nav_.v_ecef = v0;
  nav_.p_ecef = p_ant - R_e_b * opt_.p_b_antenna_m + v0 * (last_imu_t_ - t);
  state_.clear();
  state_.add_block({kBlockIns, 0}, n_, ins_initial_covariance(nav_, io));
  aligned_ = true;
  have_prev_ = false;
  have_course_ref_ = false;
  have_rest_anchor_ = false;
  ppp_started_ = false;
  next_zupt_t_ = next_nhc_t_ = next_zaru_t_ = 0.0;
  lc_rejected_in_a_row_ = 0;
}

bool InsEstimator::heading_from_velocity(const Eigen::Vector3d& v_ecef, double v_sigma, const Eigen::Vector3d& p_ant,
                                         const Eigen::Matrix3d& cov_p, bool instantaneous) {
  const auto m = align_from_velocity(v_ecef, v_sigma, nav_.p_ecef, opt_.ins);
  if (!m) return false;  // too slow yet
  if (instantaneous) {
    reset_from_gnss(p_ant, cov_p, v_ecef, Eigen::Matrix3d::Identity() * v_sigma * v_sigma, m->euler.heading, m->heading_sigma);
  } else {
    // A course from two positions is the mean velocity over their interval, not the velocity now: the
    // INS velocity is kept (turned with the heading), its uncertainty widened.
    const double sv = kUnknownVelocitySigma + v_ecef.norm() * m->heading_sigma;
    reset_from_gnss(p_ant, cov_p, std::nullopt, Eigen::Matrix3d::Identity() * sv * sv, m->euler.heading, m->heading_sigma);
  }
  heading_unknown_ = false;
  return true;
}

void InsEstimator::reset_from_gnss(const Eigen::Vector3d& p_ant, const Eigen::Matrix3d& cov_p, const std::optional<Eigen::Vector3d>& v,
                                   const Eigen::Matrix3d& cov_v, std::optional<double> heading, double heading_sigma) {
  // The pose jumps: clones and the de-skew history of the old pose would contradict the new one.
  if (lidar_) lidar_->drop_all(state_);
  history_size_ = 0;
  InsMatrix Phi = InsMatrix::Identity(n_, n_), Q = InsMatrix::Zero(n_, n_);
  double dpsi = 0.0;
  Eigen::Matrix3d Rz = Eigen::Matrix3d::Identity();
  if (heading) {
    // The heading component of the attitude error is replaced by the course's.
    const Eigen::Matrix3d R_n_e = R_ned_at(nav_.p_ecef);
    const Euler cur = euler_from_R_n_b(R_n_e * nav_.R_e_b);
    dpsi = wrap_pi(*heading - cur.heading);
    const Eigen::Vector3d d_e = R_n_e.transpose().col(2);  // local down in ECEF
    Rz = so3_exp(dpsi * d_e);
    nav_.R_e_b = Rz * nav_.R_e_b;
    Phi.block<3, 3>(ins_idx::kAtt, ins_idx::kAtt) = Eigen::Matrix3d::Identity() - d_e * d_e.transpose();
    Q.block<3, 3>(ins_idx::kAtt, ins_idx::kAtt) = heading_sigma * heading_sigma * d_e * d_e.transpose();
  }
  // Position: when the vehicle started from rest with the heading unknown, the INS path since the
  // last rest is right but for its rotation: turn it about the rest point by the heading change (the
  // position and ambiguities GNSS had estimated at rest stay valid), its uncertainty grown by the
  // path length times the heading's. Otherwise (a moving start, a reset after rejections) the GNSS
  // solution's, uncorrelated with the rest.
  std::string pos_from = "GNSS";
  if (heading && have_rest_anchor_) {
    const Eigen::Vector3d d = nav_.p_ecef - rest_anchor_p_;
    nav_.p_ecef = rest_anchor_p_ + Rz * d;
    const double s = d.norm() * (std::abs(dpsi) * 0.1 + heading_sigma);  // the turned path's error
    Q.block<3, 3>(ins_idx::kPos, ins_idx::kPos) = Eigen::Matrix3d::Identity() * s * s;
    pos_from = "the INS path since rest, turned";
  } else {
    nav_.p_ecef = p_ant - nav_.R_e_b * opt_.p_b_antenna_m;
    Phi.block<3, 3>(ins_idx::kPos, ins_idx::kPos).setZero();
    Q.block<3, 3>(ins_idx::kPos, ins_idx::kPos) = cov_p;
  }
  have_rest_anchor_ = false;
  nav_.v_ecef = v ? *v : Eigen::Vector3d(Rz * nav_.v_ecef);
  Phi.block<3, 3>(ins_idx::kVel, ins_idx::kVel).setZero();
  Q.block<3, 3>(ins_idx::kVel, ins_idx::kVel) = cov_v;
  state_.propagate_block({kBlockIns, 0}, Phi, Q);
  if (heading)
    warn(to_string(nav_.t) + ": heading from the GNSS course: " + std::to_string(*heading * kRadToDeg) + " deg (changed by " +
         std::to_string(dpsi * kRadToDeg) + " deg, sigma " + std::to_string(heading_sigma * kRadToDeg) + " deg); position from " +
         pos_from + (v ? ", velocity from GNSS" : ""));
}

void InsEstimator::publish_gnss_fix(const Eigen::Vector3d& p_ant, const Eigen::Matrix3d& cov_ecef,
                                    const std::optional<Eigen::Vector3d>& v_ecef, int num_sats) {
  if (!p_ant.allFinite() || !cov_ecef.allFinite()) return;
  TrajectoryEpoch e;
  e.t = nav_.t;
  e.p_ecef = p_ant - nav_.R_e_b * opt_.p_b_antenna_m;
  if (v_ecef && v_ecef->allFinite()) e.v_ecef = *v_ecef;
  set_sd_from_ecef(e, R_ned_at(e.p_ecef), &cov_ecef, nullptr, nullptr);
  e.status = SolutionStatus::Single;
  e.num_sats = num_sats;
  ++solutions_;
  publish(e);
}

void InsEstimator::output(const ImuRecord& raw) {
  const double t = raw.t.to_double();
  if (heading_unknown_ && !at_rest_ && opt_.mode != "ins_only") return;  // publish_gnss_fix instead
  if (opt_.filter.output_interval_s > 0.0 && last_output_t_ >= 0.0 && t - last_output_t_ < opt_.filter.output_interval_s - 1e-6) return;
  last_output_t_ = t;
  TrajectoryEpoch e;
  e.t = nav_.t;
  e.p_ecef = nav_.p_ecef;
  e.v_ecef = nav_.v_ecef;
  const Eigen::Matrix3d R_n_e = R_ned_at(nav_.p_ecef);
  const Euler eu = euler_from_R_n_b(R_n_e * nav_.R_e_b);
  e.attitude = eu;
  const int c = state_.column({kBlockIns, 0});
  const auto P = state_.P();
  const Eigen::Matrix3d Pp = P.block<3, 3>(c + ins_idx::kPos, c + ins_idx::kPos);
  const Eigen::Matrix3d Pv = P.block<3, 3>(c + ins_idx::kVel, c + ins_idx::kVel);
  const Eigen::Matrix3d Pa = P.block<3, 3>(c + ins_idx::kAtt, c + ins_idx::kAtt);
  set_sd_from_ecef(e, R_n_e, &Pp, &Pv, &Pa);
  if (heading_unknown_) {  // levelled, heading not yet known: no attitude rather than a made-up heading
    e.attitude.reset();
    e.sd_att.reset();
  }
  const bool aided = ever_aided_ && opt_.mode != "ins_only" && nav_.t - last_aided_t_ <= opt_.filter.status_hold_s;
  e.status = aided ? aided_status_ : SolutionStatus::DeadReckoning;
  e.num_sats = aided ? last_num_sats_ : 0;
  if (!e.p_ecef.allFinite() || !e.v_ecef->allFinite() || !e.sd_enu) {  // sd_enu: cleared when not finite
    restart("non-finite solution");
    return;
  }
  ++solutions_;
  publish(e);
}

}  // namespace gilnav
