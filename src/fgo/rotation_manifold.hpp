// The attitude manifold of the factor graph (private to src/fgo: it is a Ceres type).
//
// LeftQuaternionManifold: a rotation stored as the 4 coefficients of an Eigen quaternion in Eigen's memory
// order (x, y, z, w), perturbed on the left in the tangent space R^3, the INS's attitude-error convention
// R_true = so3_exp(dtheta) * R (ECEF, left):
//   Plus(q, d)  = quat_exp(d) * q                    (no re-normalisation: the product of a unit quaternion
//                                                     and q keeps |q|, and PlusJacobian stays its exact derivative)
//   Minus(y, x) = so3_log(R_y * R_x')                (Minus(Plus(x, d), x) = d for |d| < pi)
//   PlusJacobian(q) = d Plus(q, d) / d d at d = 0 = 1/2 [ w I - [v]x ; -v' ]   (4x3, q = (v, w))
//   MinusJacobian(q) = d Minus(y, q) / d y at y = q = 2 [ w I + [v]x , -v ]  (3x4; = 4 PlusJacobian' for a unit q,
//                                                     and MinusJacobian * PlusJacobian = I)
// For any q, PlusJacobian' PlusJacobian = |q|^2 / 4 I.
#pragma once

#include <ceres/manifold.h>

#include <Eigen/Core>

namespace gilnav::fgo {

class LeftQuaternionManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 4; }
  int TangentSize() const override { return 3; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

// The 4x3 PlusJacobian of LeftQuaternionManifold at q (x, y, z, w).
Eigen::Matrix<double, 4, 3> left_quaternion_plus_jacobian(const double* q);

// For cost functions over a LeftQuaternionManifold block: the residual's Jacobian with respect to the left
// tangent perturbation (J_tangent, Rows x 3) written as the ambient Jacobian Ceres asks for (Rows x 4,
// row-major), J_ambient = J_tangent * pinv(PlusJacobian(q)) = 4 / |q|^2 * J_tangent * PlusJacobian(q)', so that
// J_ambient * PlusJacobian(q) = J_tangent exactly (Ceres multiplies by PlusJacobian before it uses it).
template <int Rows>
void tangent_to_ambient_jacobian(const double* q, const Eigen::Matrix<double, Rows, 3>& J_tangent,
                                 double* J_ambient_rowmajor) {
  const double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  Eigen::Map<Eigen::Matrix<double, Rows, 4, Eigen::RowMajor>> J(J_ambient_rowmajor, J_tangent.rows(), 4);
  J = (4.0 / n2) * J_tangent * left_quaternion_plus_jacobian(q).transpose();
}

}  // namespace gilnav::fgo
