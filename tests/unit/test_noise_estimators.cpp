// The offset's random walk the robust filter learns from its rests (docs/robust_filter.md
// eq. 6.10).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "filter/offset_walk_estimator.hpp"

using namespace imucal::filter;

TEST(offset_walk_estimator, learns_the_walk_of_a_drifting_offset) {
  // GIVEN an offset walking at 5e-5 rad/s/√s, seen in rests 20 s apart, each mean known to 2e-5
  const double walk = 5e-5, spacing_s = 20.0, mean_sigma = 2e-5;
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  OffsetWalkEstimator estimator(1e-5);
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  for (int k = 0; k < 400; ++k) {
    for (int i = 0; i < 3; ++i) offset[i] += walk * std::sqrt(spacing_s) * normal(rng);
    OffsetWalkEstimator::Rest rest;
    for (int i = 0; i < 3; ++i) rest.mean_radps[i] = offset[i] + mean_sigma * normal(rng);
    rest.mean_var_radps2.setConstant(mean_sigma * mean_sigma);
    rest.time_s = k * spacing_s;
    estimator.add_rest(rest);
  }
  // THEN the estimate is within its sampling error: 1200 squared steps give q² to ±4 %
  EXPECT_NEAR(estimator.walk_radps_per_sqrt_s(), walk, 0.05 * walk);
  EXPECT_EQ(estimator.pairs(), 399);
}

TEST(offset_walk_estimator, a_steady_offset_keeps_the_configured_walk) {
  // GIVEN rests whose means differ by their noise only
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 2e-5);
  OffsetWalkEstimator estimator(1e-5);
  for (int k = 0; k < 50; ++k) {
    OffsetWalkEstimator::Rest rest;
    rest.mean_radps = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    rest.mean_var_radps2.setConstant(4e-10);
    rest.time_s = 10.0 * k;
    estimator.add_rest(rest);
  }
  // THEN the configured value is the floor
  EXPECT_EQ(estimator.walk_radps_per_sqrt_s(), 1e-5);
}

TEST(offset_walk_estimator, a_turn_between_rests_is_not_taken_for_drift) {
  // GIVEN two rests whose means differ by the Earth's rate turned through 180°: 1.46e-4 rad/s
  OffsetWalkEstimator turned(1e-5), unexplained(1e-5);
  OffsetWalkEstimator::Rest a, b;
  a.mean_radps = Eigen::Vector3d(7.29e-5, 0.0, 0.0);
  b.mean_radps = Eigen::Vector3d(-7.29e-5, 0.0, 0.0);
  b.time_s = 10.0;
  turned.add_rest(a);
  b.turned_since_previous_rad = 3.14159;
  turned.add_rest(b);
  unexplained.add_rest(a);
  b.turned_since_previous_rad = 0.0;
  unexplained.add_rest(b);
  // THEN the turn explains part of the difference, and the walk learnt is smaller for it
  EXPECT_LT(turned.walk_radps_per_sqrt_s(), unexplained.walk_radps_per_sqrt_s());
}

TEST(offset_walk_estimator, a_warming_the_thermal_slope_explains_is_not_taken_for_drift) {
  // GIVEN a steady offset that follows the temperature at 3e-4 rad/s/°C, rests 10 s and 1 °C apart
  const Eigen::Vector3d slope(3e-4, -2e-4, 1e-4);
  std::mt19937 rng(11);
  std::normal_distribution<double> normal(0.0, 2e-5);
  OffsetWalkEstimator estimator(1e-5);
  for (int k = 0; k < 30; ++k) {
    OffsetWalkEstimator::Rest rest;
    rest.temperature_degC = 20.0 + k;
    rest.mean_radps = slope * (rest.temperature_degC - 20.0) + Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    rest.mean_var_radps2.setConstant(4e-10);
    rest.time_s = 10.0 * k;
    estimator.add_rest(rest);
  }
  // WHEN asked with the slope the thermal fit learnt, THEN the configured walk stands
  EXPECT_EQ(estimator.walk_radps_per_sqrt_s(slope), 1e-5);
  // AND without it, the warming reads as a walk: (3.7e-4 rad/s)² per 10 s is about 1e-4/√s
  EXPECT_GT(estimator.walk_radps_per_sqrt_s(), 5e-5);
}
