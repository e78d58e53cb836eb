// The zero-rate update: at rest the gyro reads its offset (docs/robust_filter.md eq. 6.1).
#include <gtest/gtest.h>

#include <cmath>

#include "filter/zero_rate_update.hpp"

using namespace imucal::filter;

namespace {

using ResterTrack = AttitudeTrack<6, 0>;

ResterTrack resting_track() {
  ResterTrack track;
  track.theta << 0.95, 1.04, 1.0, 0.0, 0.0, 0.0;
  track.P.diagonal() << 1e-6, 1e-6, 1e-6, 1e-2, 1e-2, 1e-2, 1e-4, 1e-4, 1e-4;  // b: σ 0.01 rad/s
  track.attitude_valid = true;
  return track;
}

}  // namespace

TEST(zero_rate_update, the_offset_becomes_the_resting_mean_with_the_variance_of_a_linear_update) {
  // GIVEN 100 resting samples of per-sample noise 1e-3 rad/s, averaging to the offset
  ResterTrack track = resting_track();
  const Eigen::Vector3d mean(0.003, -0.002, 0.001);
  const double noise_var = 1e-6;
  const ResterTrack::Params theta_before = track.theta;
  // WHEN the track is updated with their mean
  const UpdateOutcome outcome = zero_rate_update(track, mean, 100, noise_var, 64.0);
  // THEN the offset moves to the mean by the gain P/(P + R), R = σ²/N + floor²
  ASSERT_TRUE(outcome.applied);
  const double R = noise_var / 100 + robust::kZeroRateFloor_radps * robust::kZeroRateFloor_radps;
  const double gain = 1e-4 / (1e-4 + R);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(track.theta[3 + i], gain * mean[i], 1e-15);
    EXPECT_NEAR(track.P(6 + i, 6 + i), 1e-4 * R / (1e-4 + R), 1e-18);
  }
  // AND W, uncorrelated with b, is untouched: a resting gyro says nothing about its scale
  EXPECT_TRUE(track.theta.head<3>() == theta_before.head<3>());
  EXPECT_EQ(track.P(3, 3), 1e-2);
}

TEST(zero_rate_update, a_mean_that_is_no_rest_is_refused) {
  // GIVEN a "resting" mean of 0.1 rad/s against an offset known to 0.01 rad/s
  ResterTrack track = resting_track();
  const ResterTrack before = track;
  // WHEN it is offered with a gate of 64 (its NIS is 100)
  const UpdateOutcome outcome =
      zero_rate_update(track, Eigen::Vector3d(0.1, 0.0, 0.0), 100, 1e-6, 64.0);
  // THEN nothing changes
  EXPECT_FALSE(outcome.applied);
  EXPECT_GT(outcome.nis, 64.0);
  EXPECT_TRUE(track.theta == before.theta);
  EXPECT_TRUE(track.P == before.P);
}
