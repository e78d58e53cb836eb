// The paper's method (docs/paper_method.md) reproduced on the paper's experiment.
#include <gtest/gtest.h>

#include <cmath>

#include "scenario_runner.hpp"

using namespace imucal;
using imucal::test_support::run_scenario;

namespace {

filter::FilterOptions paper_options(filter::GyroModel model) {
  filter::FilterOptions options;
  options.method = filter::Method::paper;
  options.model = model;
  options.accel_model = filter::default_accel_model(filter::Method::paper);
  return options;
}

sim::SimConfig paper_experiment(std::uint64_t seed) {
  sim::SimConfig config;  // 200 Hz, 3 ± pairs per axis of 10 s, 400 s, the paper's noise
  config.seed = seed;
  config.scale = {1.05, 0.95, 1.10};
  config.bias_radps = {0.02, -0.03, 0.015};
  return config;
}

}  // namespace

// GIVEN the paper's experiment, WHEN calibrated with the published scale+bias filter,
// THEN every scale error is below 0.01 — the paper's reported result.
TEST(paper_method, scale_bias_model_reproduces_the_published_scale_accuracy) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const auto r = run_scenario(paper_experiment(seed), paper_options(filter::GyroModel::scale_bias));
    EXPECT_LT(r.scale_error().cwiseAbs().maxCoeff(), 0.01) << "seed " << seed;
  }
}

// The scale-only variant models no offset, so its experiment has none.
TEST(paper_method, scale_model_reproduces_the_published_scale_accuracy) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    auto config = paper_experiment(seed);
    config.bias_radps = {0.0, 0.0, 0.0};
    const auto r = run_scenario(config, paper_options(filter::GyroModel::scale));
    EXPECT_LT(r.scale_error().cwiseAbs().maxCoeff(), 0.01) << "seed " << seed;
  }
}

// Eq. 17 drops the products w1·w4 …, so what filter 2 calls the offset is really b/h. With a
// large bias and scales far from 1 the published bias estimate is therefore off by about
// b·(1 − 1/h); with the noise turned off that linearisation error is all that is left of it.
TEST(paper_method, linearised_eq17_misses_the_bias_by_b_times_one_minus_inverse_h) {
  sim::SimConfig config;
  config.scale = {1.3, 0.75, 1.25};
  config.bias_radps = {0.2, -0.3, 0.25};
  config.gyro_noise_radps = 0.0;
  config.accel_noise_mps2 = 0.0;
  config.mag_noise_uT = 0.0;
  const auto r = run_scenario(config, paper_options(filter::GyroModel::scale_bias));
  for (int i = 0; i < 3; ++i) {
    const double b = config.bias_radps[i];
    const double h = config.scale[i];
    const double predicted_error = b * (1.0 - 1.0 / h);
    const double estimate = r.calibration.bias_radps[i];
    // off in the predicted direction, and nearer b/h than b itself
    EXPECT_GT(-(estimate - b) * predicted_error, 0.0) << "axis " << i;
    EXPECT_LT(std::abs(estimate - b / h), std::abs(estimate - b)) << "axis " << i;
  }
}
