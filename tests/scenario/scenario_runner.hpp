// Runs a simulated experiment through the same pipeline as `imucal replay` and compares the
// calibration with the simulator's truth.
#pragma once

#include <Eigen/LU>
#include <cmath>
#include <cstdint>

#include "imucal/filter/calibration.hpp"
#include "filter/calibrator.hpp"
#include "imucal/filter/filter_options.hpp"
#include "sim/sim_config.hpp"
#include "sim/sim_truth.hpp"

namespace imucal::test_support {

struct ScenarioResult {
  filter::Calibration calibration;
  sim::SimTruth truth;
  filter::FilterCounters counters;  // what the calibrator counted and learnt on the way
  Eigen::Vector3d scale_error() const { return calibration.scale() - truth.scale; }
  Eigen::Vector3d bias_error_radps() const { return calibration.bias_radps - truth.bias_radps; }
  Eigen::Vector3d accel_bias_error_mps2() const {
    return calibration.accel.bias_mps2 - truth.accel_bias_mps2;
  }
  Eigen::Vector3d accel_scale_error() const {
    return calibration.accel.scale() - truth.accel_scale;
  }
  Eigen::Vector3d hard_iron_error_uT() const {
    return calibration.mag.hard_iron_uT - truth.hard_iron_uT;
  }
  // against the simulated Sm normalised to determinant 1, as the calibration reports it
  Eigen::Matrix3d soft_iron_error() const {
    return calibration.mag.soft_iron - truth.soft_iron / std::cbrt(truth.soft_iron.determinant());
  }
};

ScenarioResult run_scenario(const sim::SimConfig& config, const filter::FilterOptions& options);

// Scale within ±10 % and bias within ±0.05 rad/s, drawn from the seed (the ranges).
sim::SimConfig random_truth(sim::Scenario scenario, std::uint64_t seed);

// random_truth, plus uncalibrated reference sensors drawn from the seed: accelerometer offsets
// within ±0.5 m/s² and scale within ±3 %, hard iron within ±60 µT per axis.
sim::SimConfig random_uncalibrated_truth(sim::Scenario scenario, std::uint64_t seed);

}  // namespace imucal::test_support
