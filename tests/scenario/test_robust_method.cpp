// The robust method (the default) against the simulator's truth. Tolerances come from the
// injected noise: on the paper experiment the gyro white noise (0.005 rad/s per 200 Hz sample)
// integrated over a 10 s, 5 rad rotation leaves ~1.1e-3 rad, i.e. ~2e-4 in scale per rotation
// and ~1e-4 over the six rotations of an axis; the offset is averaged over ~220 s at rest,
// ~3e-5 rad/s. The bounds below are those of the acceptance bar, 2–5 σ above that.
#include <gtest/gtest.h>

#include <cmath>

#include "scenario_runner.hpp"

using namespace imucal;
using imucal::test_support::random_truth;
using imucal::test_support::run_scenario;

namespace {

filter::FilterOptions robust(filter::GyroModel model = filter::GyroModel::scale_bias) {
  filter::FilterOptions options;
  options.model = model;
  return options;
}

sim::SimConfig tumble_with_slow_mag_and_jitter(std::uint64_t seed) {
  auto config = random_truth(sim::Scenario::tumble, seed);
  config.mag_rate_hz = 50.0;  // a quarter of the gyro rate
  config.jitter_s = 0.0005;
  return config;  // the tumble scenario mounts the IMU off the rotation centre
}

}  // namespace

TEST(robust_method, paper_experiment_meets_the_acceptance_bar) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const auto r = run_scenario(random_truth(sim::Scenario::paper, seed), robust());
    EXPECT_LE(r.scale_error().cwiseAbs().maxCoeff(), 5e-4) << "seed " << seed;
    EXPECT_LE(r.bias_error_radps().cwiseAbs().maxCoeff(), 2e-4) << "seed " << seed;
    EXPECT_TRUE(r.calibration.converged) << "seed " << seed;
    for (bool o : r.calibration.observable) EXPECT_TRUE(o);
  }
}

TEST(robust_method, off_centre_tumble_with_quarter_rate_mag_and_jitter) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const auto r = run_scenario(tumble_with_slow_mag_and_jitter(seed), robust());
    EXPECT_LE(r.scale_error().cwiseAbs().maxCoeff(), 1e-3) << "seed " << seed;
    EXPECT_LE(r.bias_error_radps().cwiseAbs().maxCoeff(), 3e-4) << "seed " << seed;
  }
}

// Over repeated runs |error| ≤ 1σ about 68 % of the time: RMS(error/σ) near 1.
TEST(robust_method, reported_sigmas_match_the_real_errors) {
  double sum_z2 = 0.0;
  int n = 0;
  for (std::uint64_t seed = 11; seed <= 18; ++seed) {
    const auto r = run_scenario(random_truth(sim::Scenario::paper, seed), robust());
    for (int i = 0; i < 3; ++i) {
      sum_z2 += std::pow(r.scale_error()[i] / r.calibration.scale_sigma[i], 2);
      sum_z2 += std::pow(r.bias_error_radps()[i] / r.calibration.bias_sigma_radps[i], 2);
      n += 2;
    }
  }
  const double rms = std::sqrt(sum_z2 / n);
  EXPECT_GE(rms, 0.5);
  EXPECT_LE(rms, 2.0);
}

// ±10 % sensitivity and ±5 deg/s zero-rate offset, every corner sign
sim::SimConfig datasheet_corner(int corner) {
  sim::SimConfig config;
  config.seed = 40 + static_cast<std::uint64_t>(corner);
  const double s = corner == 0 ? 1.0 : -1.0;
  config.scale = {1.0 + 0.1 * s, 1.0 - 0.1 * s, 1.0 + 0.1 * s};
  config.bias_radps = {0.0873 * s, -0.0873 * s, -0.0873 * s};
  return config;
}

TEST(robust_method, converges_from_the_extremes_of_the_datasheet_range) {
  // GIVEN an accelerometer known to be calibrated (the gyro alone estimated)
  filter::FilterOptions options = robust();
  options.accel_model = filter::AccelModel::none;
  for (int corner = 0; corner < 2; ++corner) {
    const auto r = run_scenario(datasheet_corner(corner), options);
    EXPECT_LE(r.scale_error().cwiseAbs().maxCoeff(), 5e-4) << "corner " << corner;
    EXPECT_LE(r.bias_error_radps().cwiseAbs().maxCoeff(), 2e-4) << "corner " << corner;
  }
}

TEST(robust_method, the_default_models_converge_from_the_extremes_within_their_sigmas) {
  // GIVEN the default models: the accelerometer's offsets estimated too. The paper's
  // experiment rests in three orientations: the pose fit solves the offsets, but has no pose
  // left to test its model, so it never hands them over. The gyro's comparisons consider them,
  // and its σ carry them: 1.25–1.6× those of the gyro alone on the paper experiment, seed 1.
  for (int corner = 0; corner < 2; ++corner) {
    const auto r = run_scenario(datasheet_corner(corner), robust());
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(std::abs(r.scale_error()[i]), std::min(1e-3, 3.0 * r.calibration.scale_sigma[i]))
          << "corner " << corner << " axis " << i;
      EXPECT_LE(std::abs(r.bias_error_radps()[i]), std::min(2e-4, 3.0 * r.calibration.bias_sigma_radps[i]))
          << "corner " << corner << " axis " << i;
    }
    EXPECT_EQ(r.calibration.accel_model, filter::AccelModel::bias) << "corner " << corner;
  }
}

TEST(robust_method, full_model_recovers_one_percent_misalignment) {
  auto config = tumble_with_slow_mag_and_jitter(5);
  config.misalignment_rad = 0.01;
  const auto r = run_scenario(config, robust(filter::GyroModel::full));
  EXPECT_LE((r.calibration.matrix - r.truth.matrix).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LE(r.bias_error_radps().cwiseAbs().maxCoeff(), 3e-4);
}

TEST(robust_method, scale_model_without_offsets) {
  auto config = random_truth(sim::Scenario::paper, 3);
  config.bias_radps = {0.0, 0.0, 0.0};
  const auto r = run_scenario(config, robust(filter::GyroModel::scale));
  EXPECT_LE(r.scale_error().cwiseAbs().maxCoeff(), 5e-4);
}

// Without a magnetometer, rotation about the vertical between two static fixes is invisible;
// over a tumble that turns every axis away from the vertical the scales are still estimable.
TEST(robust_method, gravity_only_reference_on_a_tumble) {
  auto config = tumble_with_slow_mag_and_jitter(6);
  config.scale = {1.01, 0.99, 1.005};
  auto options = robust();
  options.reference = filter::Reference::accel;
  const auto r = run_scenario(config, options);
  EXPECT_LE(r.scale_error().cwiseAbs().maxCoeff(), 5e-3);
  EXPECT_LE(r.bias_error_radps().cwiseAbs().maxCoeff(), 3e-4);
}

// A device that never moves says nothing about its scale: the axes are reported unobservable
// and not converged, while the offsets are still measured.
TEST(robust_method, a_resting_device_reports_scales_unobservable) {
  sim::SimConfig config;
  config.scenario = sim::Scenario::stationary;
  config.duration_s = 30.0;
  config.bias_radps = {0.01, -0.02, 0.03};
  const auto r = run_scenario(config, robust());
  for (bool o : r.calibration.observable) EXPECT_FALSE(o);
  EXPECT_FALSE(r.calibration.converged);
  EXPECT_LE(r.bias_error_radps().cwiseAbs().maxCoeff(), 2e-4);
}

TEST(robust_method, magnetic_disturbances_are_gated) {
  auto config = tumble_with_slow_mag_and_jitter(7);
  config.disturbances = 6;
  const auto r = run_scenario(config, robust());
  EXPECT_LE(r.scale_error().cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LE(r.bias_error_radps().cwiseAbs().maxCoeff(), 3e-4);
}
