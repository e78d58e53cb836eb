#include <gtest/gtest.h>

#include "filter/kalman.hpp"

using namespace imucal::filter;

TEST(kalman, scalar_update_matches_hand_computation) {
  // GIVEN x = 1, P = 4, a measurement y = 3 with R = 1 and C = 1
  StateVector<1> x;
  x << 1.0;
  Covariance<1> P;
  P << 4.0;
  MeasurementMatrix<1, 1> C;
  C << 1.0;
  Covariance<1> R;
  R << 1.0;
  StateVector<1> z;
  z << 3.0 - 1.0;
  // WHEN the Joseph-form update runs
  const auto outcome = joseph_update<1, 1>(x, P, z, C, R);
  // THEN K = 4/5, x = 1 + 0.8·2 = 2.6, P = 0.2²·4 + 0.8²·1 = 0.8, NIS = 2²/5
  ASSERT_TRUE(outcome.applied);
  EXPECT_NEAR(x[0], 2.6, 1e-15);
  EXPECT_NEAR(P(0, 0), 0.8, 1e-15);
  EXPECT_NEAR(outcome.nis, 0.8, 1e-15);
}

TEST(kalman, two_state_update_matches_hand_computation) {
  // x = [0, 0], P = diag(1, 2), measure x0 + x1 = 3 with R = 1:
  // S = 1 + 2 + 1 = 4, K = [1/4, 2/4], x = [0.75, 1.5]
  StateVector<2> x = StateVector<2>::Zero();
  Covariance<2> P = Covariance<2>::Zero();
  P.diagonal() << 1.0, 2.0;
  MeasurementMatrix<1, 2> C;
  C << 1.0, 1.0;
  Covariance<1> R;
  R << 1.0;
  StateVector<1> z;
  z << 3.0;
  ASSERT_TRUE((joseph_update<2, 1>(x, P, z, C, R).applied));
  EXPECT_NEAR(x[0], 0.75, 1e-15);
  EXPECT_NEAR(x[1], 1.5, 1e-15);
  // P = (I − KC) P (I − KC)ᵀ + K R Kᵀ
  EXPECT_NEAR(P(0, 0), 0.75, 1e-15);
  EXPECT_NEAR(P(1, 1), 1.0, 1e-15);
  EXPECT_NEAR(P(0, 1), -0.5, 1e-15);
  EXPECT_NEAR(P(1, 0), P(0, 1), 1e-15);
}

TEST(kalman, gate_refuses_outliers_and_leaves_state_alone) {
  StateVector<1> x = StateVector<1>::Zero();
  Covariance<1> P = Covariance<1>::Identity();
  MeasurementMatrix<1, 1> C = MeasurementMatrix<1, 1>::Identity();
  Covariance<1> R = Covariance<1>::Identity();
  StateVector<1> z;
  z << 10.0;  // NIS = 100/2 = 50
  const auto outcome = joseph_update<1, 1>(x, P, z, C, R, 25.0);
  EXPECT_FALSE(outcome.applied);
  EXPECT_NEAR(outcome.nis, 50.0, 1e-12);
  EXPECT_EQ(x[0], 0.0);
  EXPECT_EQ(P(0, 0), 1.0);
}

TEST(kalman, non_positive_innovation_covariance_is_refused) {
  StateVector<1> x = StateVector<1>::Zero();
  Covariance<1> P = Covariance<1>::Zero();
  MeasurementMatrix<1, 1> C = MeasurementMatrix<1, 1>::Identity();
  Covariance<1> R = Covariance<1>::Zero();
  StateVector<1> z;
  z << 1.0;
  EXPECT_FALSE((joseph_update<1, 1>(x, P, z, C, R).applied));
}
