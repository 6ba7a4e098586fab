#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "gilnav/core/chi_square.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/filter/ekf_state.hpp"

using namespace gilnav;

TEST(ChiSquare, KnownQuantiles) {
  EXPECT_NEAR(chi_square_quantile(0.95, 1), 3.841459, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.99, 2), 9.210340, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.999, 1), 10.827566, 1e-5);
  ChiSquareGate g(0.95);
  EXPECT_NEAR(g.threshold(10), 18.307038, 1e-5);
  EXPECT_TRUE(g.pass(3.8, 1));
  EXPECT_FALSE(g.pass(3.9, 1));
  EXPECT_THROW(chi_square_quantile(1.0, 1), Error);
  EXPECT_THROW(chi_square_quantile(0.5, 0), Error);
}

TEST(EkfState, SequentialJosephUpdatesEqualTheBatchKalmanUpdate) {
  // Three states, two correlated priors, three scalar measurements.
  EkfState s(10);
  Eigen::Matrix2d P0;
  P0 << 4.0, 1.0, 1.0, 3.0;
  s.add_block({0, 0}, 2, P0);
  s.add_block({1, 7}, 2.0);
  Eigen::MatrixXd H(3, 3);
  H << 1, 0, 1, 0, 1, -1, 1, 1, 0;
  const Eigen::Vector3d z(0.5, -0.2, 1.0), r(0.1, 0.2, 0.3);
  const Eigen::MatrixXd P = s.P();
  // Batch: K = P H' (H P H' + R)^-1.
  const Eigen::MatrixXd S = H * P * H.transpose() + Eigen::Matrix3d(r.asDiagonal());
  const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
  const Eigen::VectorXd dx_batch = K * z;
  const Eigen::MatrixXd P_batch = (Eigen::MatrixXd::Identity(3, 3) - K * H) * P;
  for (int i = 0; i < 3; ++i) {
    ScalarMeasurement m;
    m.residual = z[i];
    m.variance = r[i];
    for (int j = 0; j < 3; ++j)
      if (H(i, j) != 0.0) m.h.push_back({j, H(i, j)});
    ASSERT_EQ(s.update(m, nullptr), UpdateOutcome::Applied);
  }
  EXPECT_LT((s.dx() - dx_batch).norm(), 1e-12);
  EXPECT_LT((s.P() - P_batch).norm(), 1e-12);
  EXPECT_TRUE(s.healthy());
}

TEST(EkfState, GateRejectsOutliersAndBadVariances) {
  EkfState s(4);
  s.add_block({0, 0}, 1.0);
  ChiSquareGate gate(0.999);
  ScalarMeasurement m;
  m.h = {{0, 1.0}};
  m.variance = 1.0;
  m.residual = 10.0;  // v^2/S = 50 > 10.8
  double nis = 0.0;
  EXPECT_EQ(s.update(m, &gate, &nis), UpdateOutcome::RejectedChiSquare);
  EXPECT_NEAR(nis, 50.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.P()(0, 0), 1.0);  // untouched
  m.variance = 0.0;
  EXPECT_EQ(s.update(m, &gate), UpdateOutcome::RejectedBadVariance);
  m.variance = -1.0;
  EXPECT_EQ(s.update(m, &gate), UpdateOutcome::RejectedBadVariance);
  m.variance = std::nan("");
  EXPECT_EQ(s.update(m, &gate), UpdateOutcome::RejectedBadVariance);
  m.variance = 1.0;
  m.residual = 1.0;
  EXPECT_EQ(s.update(m, &gate), UpdateOutcome::Applied);
  EXPECT_NEAR(s.P()(0, 0), 0.5, 1e-12);
}

TEST(EkfState, RemovingABlockKeepsTheOthersCovariance) {
  EkfState s(6);
  s.add_block({0, 0}, 1.0);
  s.add_block({1, 1}, 2.0);
  s.add_block({1, 2}, 3.0);
  // Correlate all three with one measurement of their sum.
  ScalarMeasurement m;
  m.residual = 1.0;
  m.variance = 0.5;
  m.h = {{0, 1.0}, {1, 1.0}, {2, 1.0}};
  ASSERT_EQ(s.update(m, nullptr), UpdateOutcome::Applied);
  const Eigen::MatrixXd before = s.P();
  const Eigen::VectorXd dx_before = s.dx();
  s.remove_block({1, 1});
  ASSERT_EQ(s.dim(), 2);
  EXPECT_EQ(s.column({1, 2}), 1);
  EXPECT_EQ(s.column({1, 1}), -1);
  EXPECT_DOUBLE_EQ(s.P()(0, 0), before(0, 0));
  EXPECT_DOUBLE_EQ(s.P()(0, 1), before(0, 2));
  EXPECT_DOUBLE_EQ(s.P()(1, 1), before(2, 2));
  EXPECT_DOUBLE_EQ(s.dx()(1), dx_before(2));
  // Re-adding starts uncorrelated.
  s.add_block({1, 1}, 9.0);
  EXPECT_DOUBLE_EQ(s.P()(2, 2), 9.0);
  EXPECT_DOUBLE_EQ(s.P()(0, 2), 0.0);
  s.reset_block({0, 0}, 100.0);
  EXPECT_DOUBLE_EQ(s.P()(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(s.P()(0, 0), 100.0);
  EXPECT_THROW(s.add_block({1, 1}, 1.0), Error);
  s.add_block({2, 0}, 1.0);
  s.add_block({2, 1}, 1.0);
  s.add_block({2, 2}, 1.0);
  EXPECT_THROW(s.add_block({2, 3}, 1.0), Error);  // capacity 6
}
