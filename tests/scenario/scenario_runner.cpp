#include "scenario_runner.hpp"

#include <random>

#include "pipeline/device_pipeline.hpp"
#include "sim/imu_simulator.hpp"

namespace imucal::test_support {

ScenarioResult run_scenario(const sim::SimConfig& config, const filter::FilterOptions& options) {
  sim::ImuSimulator simulator(config);
  DevicePipeline pipeline(options, 200.0);
  ImuSample sample;
  while (simulator.next(sample)) pipeline.push(sample);
  pipeline.finish();
  return {pipeline.calibration(), simulator.truth(), pipeline.calibrator().counters()};
}

sim::SimConfig random_truth(sim::Scenario scenario, std::uint64_t seed) {
  sim::SimConfig config;
  config.scenario = scenario;
  config.seed = seed;
  std::mt19937_64 rng(seed * 7919u + 17u);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int i = 0; i < 3; ++i) {
    config.scale[i] = 1.0 + 0.1 * unit(rng);
    config.bias_radps[i] = 0.05 * unit(rng);
  }
  return config;
}

sim::SimConfig random_uncalibrated_truth(sim::Scenario scenario, std::uint64_t seed) {
  sim::SimConfig config = random_truth(scenario, seed);
  std::mt19937_64 rng(seed * 104729u + 31u);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int i = 0; i < 3; ++i) {
    config.accel_bias_mps2[i] = 0.5 * unit(rng);
    config.accel_scale[i] = 1.0 + 0.03 * unit(rng);
    config.hard_iron_uT[i] = 60.0 * unit(rng);
  }
  return config;
}

}  // namespace imucal::test_support
