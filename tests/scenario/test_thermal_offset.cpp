// A gyro whose offset follows its temperature, as a board warms up after power-on
// (docs/robust_filter.md §6.1). The simulated sensor warms by 25 °C with a time constant of
// 100 s and its offsets change by up to 5e-4 rad/s per °C (0.03 °/s/°C, an ordinary MEMS
// datasheet's figure): by up to 1.2e-2 rad/s over the run, 60 times the offset's bar.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>

#include "pipeline/device_pipeline.hpp"
#include "sim/imu_simulator.hpp"
#include "scenario_runner.hpp"

using namespace imucal;
using imucal::test_support::random_truth;
using imucal::test_support::run_scenario;
using imucal::test_support::ScenarioResult;

namespace {

sim::SimConfig warming(sim::Scenario scenario, std::uint64_t seed) {
  sim::SimConfig config = random_truth(scenario, seed);
  std::mt19937_64 rng(seed + 1000);
  std::uniform_real_distribution<double> slope(-5e-4, 5e-4);
  config.temperature_degC = 20.0;
  config.temperature_rise_degC = 25.0;
  config.temperature_time_constant_s = 100.0;
  config.bias_per_degC_radps = {slope(rng), slope(rng), slope(rng)};
  return config;
}

struct ThermalTally {
  double worst_offset_z = 0.0, worst_offset_radps = 0.0, worst_scale = 0.0, worst_slope_z = 0.0;
  double sum_offset_z2 = 0.0, sum_slope_z2 = 0.0;
  int n = 0;
  void add(const ScenarioResult& r) {
    const filter::Calibration& c = r.calibration;
    for (int i = 0; i < 3; ++i) {
      const double offset_z = r.bias_error_radps()[i] / c.bias_sigma_radps[i];
      const double slope_z = (c.thermal.offset_slope_radps_per_degC[i] - r.truth.bias_per_degC_radps[i]) /
                             c.thermal.offset_slope_sigma_radps_per_degC[i];
      worst_offset_z = std::max(worst_offset_z, std::abs(offset_z));
      worst_offset_radps = std::max(worst_offset_radps, std::abs(r.bias_error_radps()[i]));
      worst_scale = std::max(worst_scale, std::abs(r.scale_error()[i]));
      worst_slope_z = std::max(worst_slope_z, std::abs(slope_z));
      sum_offset_z2 += offset_z * offset_z;
      sum_slope_z2 += slope_z * slope_z;
      ++n;
    }
  }
  void add_offsets(const ScenarioResult& r) {  // for a calibration without the thermal member
    for (int i = 0; i < 3; ++i) {
      const double offset_z = r.bias_error_radps()[i] / r.calibration.bias_sigma_radps[i];
      worst_offset_z = std::max(worst_offset_z, std::abs(offset_z));
      worst_offset_radps = std::max(worst_offset_radps, std::abs(r.bias_error_radps()[i]));
    }
  }
  void print_offsets(const char* what) const {
    std::printf("%s: offset ≤ %.2g rad/s (≤ %.1f σ)\n", what, worst_offset_radps, worst_offset_z);
  }
  double offset_rms() const { return std::sqrt(sum_offset_z2 / n); }
  double slope_rms() const { return std::sqrt(sum_slope_z2 / n); }
  void print(const char* what) const {
    std::printf("%s: scale ≤ %.2g, offset ≤ %.2g rad/s (≤ %.1f σ, RMS %.2f), slope ≤ %.1f σ (RMS %.2f)\n", what,
                worst_scale, worst_offset_radps, worst_offset_z, offset_rms(), worst_slope_z, slope_rms());
  }
};

// Every seed calibrated by the default robust method: the thermal member is reported, at the
// last temperature, with every slope observable.
ThermalTally run_warming(sim::Scenario scenario, std::uint64_t seeds, const char* what) {
  ThermalTally tally;
  for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
    const ScenarioResult r = run_scenario(warming(scenario, seed), filter::FilterOptions{});
    EXPECT_TRUE(r.calibration.has_thermal) << what << ", seed " << seed;
    if (!r.calibration.has_thermal) continue;
    EXPECT_DOUBLE_EQ(r.calibration.thermal.temperature_degC, r.truth.temperature_degC);
    for (bool o : r.calibration.thermal.observable) EXPECT_TRUE(o) << what << ", seed " << seed;
    tally.add(r);
  }
  tally.print(what);
  return tally;
}

// the offset at the last temperature within its bar and 3σ of its final truth, the scale
// factors within theirs, the slope within 3σ of the truth
void expect_within_the_bars(const ThermalTally& tally, double offset_bar_radps) {
  EXPECT_LE(tally.worst_offset_radps, offset_bar_radps);
  EXPECT_LE(tally.worst_offset_z, 3.0);
  EXPECT_LE(tally.worst_scale, 1e-3);
  EXPECT_LE(tally.worst_slope_z, 3.0);
}

}  // namespace

TEST(thermal_offset, a_warming_tumble_is_followed_through_the_learnt_slope) {
  // GIVEN tumbles with stops on a warming sensor that reports its temperature (8 seeds)
  // WHEN the default robust method calibrates them
  const ThermalTally tally = run_warming(sim::Scenario::tumble, 8, "warming tumble");
  // THEN they meet the tumble's bars (the offset's is 3e-4 rad/s, as in
  // robust_method.off_centre_tumble_with_quarter_rate_mag_and_jitter)
  expect_within_the_bars(tally, 3e-4);
  // AND the offsets' errors are of the size their sigmas say. The slope's σ allows for the
  // Earth's rate in every rest's mean (eq. 6.6), which the simulator leaves out: its errors
  // are smaller than its σ here (RMS 0.56 when written), and only their upper side is a test.
  EXPECT_GE(tally.offset_rms(), 0.5);
  EXPECT_LE(tally.offset_rms(), 2.0);
  EXPECT_LE(tally.slope_rms(), 2.0);
}

TEST(thermal_offset, the_paper_experiment_on_a_warming_sensor_meets_the_bar) {
  expect_within_the_bars(run_warming(sim::Scenario::paper, 4, "warming paper experiment"), 2e-4);
}

// The reason for the thermal model. With the temperature ignored, the warming reaches the
// filter as a drifting offset: the random walk learnt from the rests (docs/robust_filter.md
// eq. 6.10) grows to cover it, so the offsets stay within their sigmas, but they follow the
// warming late and end further off than through the learnt slope.
TEST(thermal_offset, ignored_the_warming_is_covered_by_the_learnt_walk_but_less_accurate) {
  filter::FilterOptions options;
  options.robust.initial_offset_thermal_slope_sigma_radps_per_degC = 0.0;  // temperature not used
  ThermalTally ignored;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const ScenarioResult r = run_scenario(warming(sim::Scenario::tumble, seed), options);
    EXPECT_FALSE(r.calibration.has_thermal);
    EXPECT_GT(r.counters.offset_walk_radps_per_sqrt_s, options.robust.bias_instability_radps_per_sqrt_s)
        << "seed " << seed;
    ignored.add_offsets(r);
  }
  ignored.print_offsets("warming tumble, temperature ignored");
  const ThermalTally followed = run_warming(sim::Scenario::tumble, 8, "warming tumble");
  EXPECT_LE(ignored.worst_offset_z, 3.0);
  EXPECT_GT(ignored.worst_offset_radps, followed.worst_offset_radps);
}

// A state saved warm and loaded cold: the offset is carried to the new temperature by the
// slope saved with it, not taken as it was.
TEST(thermal_offset, a_prior_saved_warm_is_carried_to_the_next_start_s_temperature) {
  // GIVEN the calibration of a warming tumble, saved at ~44 °C, through its JSON
  const sim::SimConfig warm = warming(sim::Scenario::tumble, 3);
  const ScenarioResult first = run_scenario(warm, filter::FilterOptions{});
  ASSERT_TRUE(first.calibration.has_thermal);
  const filter::Calibration saved = filter::calibration_from_json(filter::to_json(first.calibration));
  ASSERT_TRUE(saved.has_thermal);
  EXPECT_EQ(saved.thermal.offset_slope_radps_per_degC, first.calibration.thermal.offset_slope_radps_per_degC);
  // WHEN the same sensor starts again at 20 °C, resting, with the saved state as the prior
  sim::SimConfig cold = warm;
  cold.scenario = sim::Scenario::stationary;
  cold.duration_s = 2.0;  // too short to learn much by itself
  cold.temperature_rise_degC = 0.0;
  cold.bias_radps = {first.truth.bias_initial_radps.x(), first.truth.bias_initial_radps.y(),
                     first.truth.bias_initial_radps.z()};  // the offsets at 20 °C
  sim::ImuSimulator simulator(cold);
  DevicePipeline pipeline(filter::FilterOptions{}, 200.0);
  pipeline.calibrator().reset(saved);
  ImuSample sample;
  while (simulator.next(sample)) pipeline.push(sample);
  pipeline.finish();
  const filter::Calibration c = pipeline.calibration();
  // THEN the offsets it reports at 20 °C are the truth there within 3σ, where the saved ones
  // were 24 °C of slope away
  ASSERT_TRUE(c.has_thermal);
  EXPECT_DOUBLE_EQ(c.thermal.temperature_degC, 20.0);
  const Eigen::Vector3d truth = simulator.truth().bias_radps;
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(c.bias_radps[i] - truth[i]), 3.0 * c.bias_sigma_radps[i]) << "axis " << i;
    EXPECT_GT(std::abs(saved.bias_radps[i] - truth[i]), 10.0 * c.bias_sigma_radps[i]) << "axis " << i;
  }
}
