// The factors of the graph as Ceres cost functions with analytic Jacobians. Each one calls the model
// function the EKF's updater calls (PPP: predict_iono_free, gnss/ppp_prediction.hpp; LiDAR: the
// point-to-plane / point-to-line residuals, lidar/feature_residuals.hpp; IMU: the preintegration,
// ins/preintegration.hpp), and whitens it with the same noise. Parameter blocks: a keyframe's pose
// (7, PoseManifold: [dtheta, dp] tangent), its speed and biases (9: v_ecef, b_a, b_g), a receiver clock
// of one system [m] per GNSS keyframe, a zenith wet delay [m] per GNSS keyframe, one ionosphere-free
// ambiguity [m] per satellite arc.
#pragma once

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "gilnav/gnss/ppp_model.hpp"
#include "gilnav/gnss/ppp_observations.hpp"
#include "gilnav/gnss/ppp_prediction.hpp"
#include "ppp_factor_common.hpp"
#include "gilnav/ins/nav_state.hpp"
#include "gilnav/ins/preintegration.hpp"
#include "gilnav/lidar/feature_residuals.hpp"
#include "pose_manifold.hpp"

namespace gilnav::fgo {

// NavState of a keyframe from its two blocks (t not set).
NavState nav_from_blocks(const double* pose, const double* speed_bias);
void blocks_from_nav(const NavState& s, double* pose, double* speed_bias);

// The 15 residuals of ImuPreintegration between keyframes i and j (ins/preintegration.hpp), whitened
// with the preintegrated covariance. The preintegration is not owned (the graph keeps it beside the
// keyframe; refresh() after a re-integration).
class ImuFactor final : public ceres::SizedCostFunction<15, 7, 9, 7, 9> {
 public:
  explicit ImuFactor(const ImuPreintegration* pre);
  void refresh();  // the whitening after a re-integration
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  const ImuPreintegration* pre_;
  Eigen::Matrix<double, 15, 15> sqrt_info_;
};

// A Gaussian prior on one keyframe's pose and speed/biases about x0 (the initial state), residual in the
// INS error order [dtheta, dv, dp, db_a, db_g] whitened by sqrt_info (15x15, upper triangular).
class NavPriorFactor final : public ceres::SizedCostFunction<15, 7, 9> {
 public:
  NavPriorFactor(const NavState& x0, const Eigen::Matrix<double, 15, 15>& covariance);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  NavState x0_;
  Eigen::Matrix<double, 15, 15> sqrt_info_;
};

// The ionosphere-free code and phase of one satellite at one GNSS keyframe (GIL eq. 8-13): the
// antenna at p + R_e_b l_b; blocks pose (7), clock of the satellite's system (1), zenith wet delay (1),
// ambiguity of the arc (1); residuals [code, phase] / sigma.
class PppFactor final : public ceres::SizedCostFunction<2, 7, 1, 1, 1> {
 public:
  PppFactor(const PppModel* model, const PppEpochGeometry& geo, const IfObservation& obs, double prev_wind_up_cycles, bool have_prev_wind_up,
            const ZenithDelays& zenith_apriori, const Eigen::Vector3d& p_b_antenna, const IfWeights& w);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  // Unwhitened code / phase residuals at the given blocks [m] (for outlier tests); false when the model fails.
  bool raw_residuals(double const* const* parameters, double* code_m, double* phase_m) const;
  double sigma_code() const { return sigma_code_; }
  double sigma_phase() const { return sigma_phase_; }
  const SatId& sat() const { return obs_.sat; }

 private:
  bool predict(double const* const* parameters, IfPrediction* pred, Eigen::Matrix3d* R, Eigen::Vector3d* lever) const;
  const PppModel* model_;
  PppEpochGeometry geo_;
  IfObservation obs_;
  PppSatelliteInput in_;
  ZenithDelays zenith_;
  Eigen::Vector3d p_b_antenna_;
  double sigma_code_, sigma_phase_;
};

// A GNSS position of the antenna (another solution's fix): blocks pose (7); residual (p + R l_b - z)
// whitened by the fix's covariance.
class PositionFactor final : public ceres::SizedCostFunction<3, 7> {
 public:
  PositionFactor(const Eigen::Vector3d& p_antenna_ecef, const Eigen::Matrix3d& cov, const Eigen::Vector3d& p_b_antenna);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d z_, l_b_;
  Eigen::Matrix3d sqrt_info_;
};

// Vehicle constraints at a keyframe, the EKF's models (ins/ins_measurements.hpp): the non-holonomic
// constraint (body-frame lateral and vertical velocity about zero while moving; blocks pose, speed/bias)
// and the zero-velocity update at rest (velocity about zero; block speed/bias).
class NhcFactor final : public ceres::SizedCostFunction<2, 7, 9> {
 public:
  NhcFactor(double sigma_lateral_m_s, double sigma_vertical_m_s) : inv_lat_(1.0 / sigma_lateral_m_s), inv_vert_(1.0 / sigma_vertical_m_s) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  double inv_lat_, inv_vert_;
};
class ZeroVelocityFactor final : public ceres::SizedCostFunction<3, 9> {
 public:
  explicit ZeroVelocityFactor(double sigma_m_s) : inv_sigma_(1.0 / sigma_m_s) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  double inv_sigma_;
};

// Random walk of a scalar between two keyframes (the zenith wet delay): (x_j - x_i) / sigma.
class RandomWalkFactor final : public ceres::SizedCostFunction<1, 1, 1> {
 public:
  explicit RandomWalkFactor(double sigma) : inv_sigma_(1.0 / sigma) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  double inv_sigma_;
};

// One scalar's Gaussian prior (x - x0) / sigma (a new wet delay from the a priori model).
class ScalarPriorFactor final : public ceres::SizedCostFunction<1, 1> {
 public:
  ScalarPriorFactor(double x0, double sigma) : x0_(x0), inv_sigma_(1.0 / sigma) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  double x0_, inv_sigma_;
};

// The correspondences of one keyframe pair (features of the newer keyframe j against lines and planes of
// the older i, matched once when j was added), one residual block: blocks pose_i (7), pose_j (7). Each
// correspondence's residual is robustified inside (Huber at huber_k sigmas, as an exact square-root
// transform, so that the pair stays one block); rows: 2 per line, 1 per plane.
struct LidarCorrespondence {
  Eigen::Vector3d x_l;  // the feature of j in j's LiDAR frame
  bool is_line = false;
  LineFeature line;
  PlaneFeature plane;
};
// Compression and degeneracy (as the EKF's LiDAR updater, lidar.update.degeneracy_*): with compress(),
// the pair's rows are replaced by at most 6 along the eigenvectors of the relative pose's information
// (attitude scaled by degeneracy_length_m), directions with a sigma above degeneracy_sigma_m or less than
// degeneracy_ratio of the best one's information dropped: r_c = W' H_j' r, J_c = W' H_j' [H_i, H_j] with
// W fixed at the poses given (the derivative of H_j itself is left out: a Gauss-Newton Jacobian). On open
// ground or along a corridor the noise of fitted normals would otherwise lend the unobservable directions
// centimetres of false information.
// At most n correspondences, evenly spread over the given ones (in place).
void keep_evenly(std::vector<LidarCorrespondence>* corr, int n);

class LidarPairFactor final : public ceres::CostFunction {
 public:
  LidarPairFactor(std::vector<LidarCorrespondence> corr, const Extrinsic& ext, double sigma_line_m, double sigma_plane_m, double huber_k);
  // Switches to the compressed form at the poses given; returns the directions kept (0: nothing constrained).
  int compress(const double* pose_i, const double* pose_j, double degeneracy_length_m, double degeneracy_sigma_m, double degeneracy_ratio);
  bool compressed() const { return compressed_; }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  int size() const { return static_cast<int>(corr_.size()); }
  // The whitened, unrobustified residual norm of correspondence i at the given poses [sigma].
  double normalized_residual(std::size_t i, double const* const* parameters) const;
  // An excluded correspondence contributes zero rows (the outlier rounds of the batch stage).
  void set_active(std::size_t i, bool active) { active_[i] = active ? 1 : 0; }
  bool active(std::size_t i) const { return active_[i] != 0; }

 private:
  // Whitened, robustified rows and their tangent Jacobians at x (n rows).
  int rows_at(double const* const* x, bool want, Eigen::VectorXd* r, Eigen::MatrixXd* Hi, Eigen::MatrixXd* Hj) const;
  std::vector<LidarCorrespondence> corr_;
  std::vector<char> active_;
  int full_rows_ = 0;
  bool compressed_ = false;
  Eigen::Matrix<double, 6, Eigen::Dynamic> W_;
  Extrinsic ext_;
  double inv_sigma_line_, inv_sigma_plane_, huber_k_;
};

// The robust loss of the GNSS factors (fgo.loss: huber | cauchy | none) at k sigmas; null for none.
std::unique_ptr<ceres::LossFunction> make_loss(const std::string& kind, double k);

}  // namespace gilnav::fgo
