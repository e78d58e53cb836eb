// Filter step per method × model, on ticks of the simulated paper experiment (motion, static
// intervals and their fixes in realistic proportion), and the preintegration step alone.
#include <benchmark/benchmark.h>

#include <vector>

#include "filter/calibrator.hpp"
#include "filter/gyro_preintegration.hpp"
#include "pipeline/resampler.hpp"
#include "sim/imu_simulator.hpp"

namespace {

std::vector<imucal::Tick> simulate_paper(const imucal::Vec3d& bias_radps) {
  imucal::sim::SimConfig config;
  config.scale = {1.05, 0.95, 1.10};
  config.bias_radps = bias_radps;
  imucal::sim::ImuSimulator simulator(config);
  imucal::Resampler resampler(200.0);
  std::vector<imucal::Tick> out;
  imucal::ImuSample sample;
  while (simulator.next(sample))
    if (auto tick = resampler.push(sample)) out.push_back(*tick);
  return out;
}

// The scale-only model is for a gyro whose offsets are already removed: its experiment has
// none (with them the model never sees a static interval, and the step does nothing).
const std::vector<imucal::Tick>& paper_ticks(imucal::filter::GyroModel model) {
  static const std::vector<imucal::Tick> with_offsets = simulate_paper({0.02, -0.03, 0.015});
  static const std::vector<imucal::Tick> without_offsets = simulate_paper({0.0, 0.0, 0.0});
  return model == imucal::filter::GyroModel::scale ? without_offsets : with_offsets;
}

void run_steps(benchmark::State& state, const imucal::filter::FilterOptions& options) {
  const auto& ticks = paper_ticks(options.model);
  auto calibrator = imucal::filter::make_calibrator(options);
  std::size_t i = 0;
  for (auto _ : state) {
    calibrator->step(ticks[i]);
    if (++i == ticks.size()) {
      state.PauseTiming();
      calibrator = imucal::filter::make_calibrator(options);
      i = 0;
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(state.iterations());
}

void filter_step(benchmark::State& state, imucal::filter::Method method,
                 imucal::filter::GyroModel model) {
  imucal::filter::FilterOptions options;
  options.method = method;
  options.model = model;
  options.accel_model = imucal::filter::AccelModel::none;  // the gyro alone
  run_steps(state, options);
}

// The robust method with the reference sensors' errors estimated too. The paper's experiment
// never hands the accelerometer over (three poses): its errors are carried all the way, the
// dearest case.
void whole_imu_step(benchmark::State& state, imucal::filter::GyroModel model,
                    imucal::filter::AccelModel accel, imucal::filter::MagModel mag) {
  imucal::filter::FilterOptions options;
  options.model = model;
  options.accel_model = accel;
  options.mag_model = mag;
  run_steps(state, options);
}

void preintegration_step(benchmark::State& state) {
  imucal::filter::GyroPreintegration<6> pre;
  imucal::filter::GyroErrorModel<6>::Params theta;
  theta << 0.95, 1.05, 0.9, 0.01, -0.02, 0.03;
  Eigen::Vector3d m(0.3, -0.2, 0.5);
  for (auto _ : state) {
    pre.integrate(theta, m, 0.005, 2.5e-5);
    benchmark::DoNotOptimize(pre);
  }
}

using imucal::filter::GyroModel;
using imucal::filter::Method;
BENCHMARK_CAPTURE(filter_step, paper_scale, Method::paper, GyroModel::scale);
BENCHMARK_CAPTURE(filter_step, paper_scale_bias, Method::paper, GyroModel::scale_bias);
BENCHMARK_CAPTURE(filter_step, robust_scale, Method::robust, GyroModel::scale);
BENCHMARK_CAPTURE(filter_step, robust_scale_bias, Method::robust, GyroModel::scale_bias);
BENCHMARK_CAPTURE(filter_step, robust_full, Method::robust, GyroModel::full);
BENCHMARK_CAPTURE(whole_imu_step, robust_scale_bias_accel_scale_bias_hard_iron,
                  GyroModel::scale_bias, imucal::filter::AccelModel::scale_bias,
                  imucal::filter::MagModel::hard_iron);
BENCHMARK_CAPTURE(whole_imu_step, robust_full_accel_full_hard_iron, GyroModel::full,
                  imucal::filter::AccelModel::full, imucal::filter::MagModel::hard_iron);
// the accelerometer's offsets alone
BENCHMARK_CAPTURE(whole_imu_step, robust_scale_bias_accel_bias, GyroModel::scale_bias,
                  imucal::filter::AccelModel::bias, imucal::filter::MagModel::none);
// the hard iron alone: its sphere fit, and the ellipsoid fit that judges it throughout
BENCHMARK_CAPTURE(whole_imu_step, robust_scale_bias_hard_iron, GyroModel::scale_bias,
                  imucal::filter::AccelModel::none, imucal::filter::MagModel::hard_iron);
// the soft iron's ellipsoid fit runs at every spread reading until it hands over
BENCHMARK_CAPTURE(whole_imu_step, robust_scale_bias_soft_iron, GyroModel::scale_bias,
                  imucal::filter::AccelModel::none, imucal::filter::MagModel::soft_iron);
BENCHMARK_CAPTURE(whole_imu_step, robust_full_accel_full_soft_iron, GyroModel::full,
                  imucal::filter::AccelModel::full, imucal::filter::MagModel::soft_iron);
BENCHMARK(preintegration_step);

}  // namespace

BENCHMARK_MAIN();
