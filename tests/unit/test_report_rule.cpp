// The published gyro calibration and its claims (docs/robust_filter.md §7).
#include <gtest/gtest.h>

#include <cmath>

#include "filter/gyro_report.hpp"
#include "filter/settle_rule.hpp"

using namespace imucal::filter;

TEST(gyro_report, the_scale_sigma_is_the_sigma_of_w_times_h_squared) {
  // GIVEN θ for H = diag(1.05, 0.96, 1.10), b = (0.01, -0.02, 0.03), with σ(w) = 1e-3 and
  // σ(b) = 2e-4
  using Model = GyroErrorModel<6>;
  const Eigen::Vector3d h(1.05, 0.96, 1.10);
  const Model::Params theta = Model::from_physical(h.asDiagonal(), Eigen::Vector3d(0.01, -0.02, 0.03));
  Covariance<6> P = Covariance<6>::Zero();
  P.diagonal() << 1e-6, 1e-6, 1e-6, 4e-8, 4e-8, 4e-8;
  // WHEN it is reported
  Calibration c;
  report_gyro<6>(theta, P, c);
  // THEN H and b are the physical ones and σ(h) = σ(w)·h² (dh = −h² dw)
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(c.matrix(i, i), h[i], 1e-15);
    EXPECT_NEAR(c.scale_sigma[i], 1e-3 * h[i] * h[i], 1e-15);
    EXPECT_NEAR(c.bias_sigma_radps[i], 2e-4, 1e-18);
  }
  EXPECT_NEAR(c.bias_radps[1], -0.02, 1e-15);
  // AND the off-diagonal entries, not estimated by this model, have no σ
  EXPECT_EQ(c.matrix_sigma(0, 1), 0.0);
}

TEST(gyro_report, a_full_matrix_maps_its_covariance_through_dH_equals_minus_H_dW_H) {
  // GIVEN a full W with σ 1e-3 on W(0,1) alone
  using Model = GyroErrorModel<12>;
  Eigen::Matrix3d H;
  H << 1.02, 0.01, -0.02, 0.0, 0.97, 0.015, 0.005, -0.01, 1.03;
  const Model::Params theta = Model::from_physical(H, Eigen::Vector3d::Zero());
  Covariance<12> P = Covariance<12>::Zero();
  P(1, 1) = 1e-6;  // W(0,1), row-major
  Calibration c;
  // WHEN it is reported
  report_gyro<12>(theta, P, c);
  // THEN σ of H(r,c) is 1e-3·|H(r,0)·H(1,c)|, the entry of −H·E01·H
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col)
      EXPECT_NEAR(c.matrix_sigma(r, col), 1e-3 * std::abs(c.matrix(r, 0) * c.matrix(1, col)), 1e-15);
  EXPECT_LT((c.matrix - H).norm(), 1e-14);
}

TEST(settle_rule, an_axis_is_observable_below_its_share_of_the_prior_sigma) {
  const SettleRule rule{0.25};
  EXPECT_TRUE(rule.observable(0.0249, 0.1));
  EXPECT_FALSE(rule.observable(0.025, 0.1));
}
