// The robust method with uncalibrated reference sensors (docs/robust_filter.md §4–5), against
// the simulator's truth. The reference errors are drawn per seed within ordinary datasheet
// extremes: accelerometer offsets up to 0.5 m/s² and scale ±3 %, hard iron up to 60 µT.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "scenario_runner.hpp"

using namespace imucal;
using imucal::test_support::random_uncalibrated_truth;
using imucal::test_support::run_scenario;
using imucal::test_support::ScenarioResult;

namespace {

filter::FilterOptions whole_imu(filter::AccelModel accel = filter::AccelModel::scale_bias,
                                filter::MagModel mag = filter::MagModel::hard_iron) {
  filter::FilterOptions options;
  options.accel_model = accel;
  options.mag_model = mag;
  return options;
}

// One kind of parameter: its error and σ on axis i of a result.
struct Kind {
  const char* name;
  std::function<double(const ScenarioResult&, int)> error;
  std::function<double(const ScenarioResult&, int)> sigma;
};

const std::vector<Kind>& kinds() {
  static const std::vector<Kind> all{
      {"gyro scale", [](const auto& r, int i) { return r.scale_error()[i]; },
       [](const auto& r, int i) { return r.calibration.scale_sigma[i]; }},
      {"gyro offset", [](const auto& r, int i) { return r.bias_error_radps()[i]; },
       [](const auto& r, int i) { return r.calibration.bias_sigma_radps[i]; }},
      {"accel offset", [](const auto& r, int i) { return r.accel_bias_error_mps2()[i]; },
       [](const auto& r, int i) { return r.calibration.accel.bias_sigma_mps2[i]; }},
      {"accel scale", [](const auto& r, int i) { return r.accel_scale_error()[i]; },
       [](const auto& r, int i) { return r.calibration.accel.scale_sigma[i]; }},
      {"hard iron", [](const auto& r, int i) { return r.hard_iron_error_uT()[i]; },
       [](const auto& r, int i) { return r.calibration.mag.hard_iron_sigma_uT[i]; }},
  };
  return all;
}

struct Tally {
  double worst_error = 0.0;
  double worst_z = 0.0;
  double sum_z2 = 0.0;
  int n = 0;
  double rms() const { return n ? std::sqrt(sum_z2 / n) : 0.0; }
};

// Runs seeds 1..8 and tallies |error|, |error|/σ and RMS(error/σ) per kind of parameter.
std::vector<Tally> run_seeds(sim::Scenario scenario, const filter::FilterOptions& options,
                             std::vector<ScenarioResult>* results = nullptr) {
  std::vector<Tally> tallies(kinds().size());
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const auto r = run_scenario(random_uncalibrated_truth(scenario, seed), options);
    if (results) results->push_back(r);
    for (std::size_t k = 0; k < kinds().size(); ++k) {
      for (int i = 0; i < 3; ++i) {
        const double e = kinds()[k].error(r, i);
        const double s = kinds()[k].sigma(r, i);
        if (!(s > 0.0)) continue;  // not estimated
        Tally& t = tallies[k];
        t.worst_error = std::max(t.worst_error, std::abs(e));
        t.worst_z = std::max(t.worst_z, std::abs(e) / s);
        t.sum_z2 += (e / s) * (e / s);
        ++t.n;
      }
    }
  }
  for (std::size_t k = 0; k < kinds().size(); ++k)
    if (tallies[k].n)
      std::printf("  %-12s worst |error| %.2e, worst |error|/σ %.1f, RMS(error/σ) %.2f\n",
                  kinds()[k].name, tallies[k].worst_error, tallies[k].worst_z, tallies[k].rms());
  return tallies;
}

}  // namespace

// Tumbling with stops visits many poses: every error is estimated. The bounds are about 4σ of
// the σ these runs report (gyro scale ~5e-4, offset ~7e-5 rad/s, accel offset ~8e-4 m/s²,
// accel scale ~1.3e-4, hard iron ~0.02 µT), so that they hold for every seed.
TEST(reference_errors, tumble_estimates_the_whole_imu_with_honest_sigmas) {
  // GIVEN uncalibrated gyro, accelerometer and magnetometer, tumbled with stops (8 seeds)
  // WHEN the robust method estimates the accelerometer's scale and offset and the hard iron
  std::printf("tumble, accel scale_bias, mag hard_iron, 8 seeds\n");
  const std::vector<Tally> t = run_seeds(sim::Scenario::tumble, whole_imu());
  // THEN every parameter is close to the truth
  EXPECT_LE(t[0].worst_error, 3e-3);   // gyro scale
  EXPECT_LE(t[1].worst_error, 3e-4);   // gyro offset, rad/s
  EXPECT_LE(t[2].worst_error, 5e-3);   // accel offset, m/s²
  EXPECT_LE(t[3].worst_error, 6e-4);   // accel scale
  EXPECT_LE(t[4].worst_error, 0.1);    // hard iron, µT
  // AND the errors are of the size the sigmas say
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_GE(t[k].rms(), 0.5) << kinds()[k].name;
    EXPECT_LE(t[k].rms(), 2.0) << kinds()[k].name;
  }
}

// The paper's experiment rests in three orientations only: three gravity directions cannot
// separate six accelerometer parameters. The filter must say so, and keep every σ honest.
TEST(reference_errors, paper_experiment_reports_the_accelerometer_unobservable) {
  // GIVEN the paper's experiment with uncalibrated sensors (8 seeds)
  std::vector<ScenarioResult> results;
  std::printf("paper, accel scale_bias, mag hard_iron, 8 seeds\n");
  const std::vector<Tally> t = run_seeds(sim::Scenario::paper, whole_imu(), &results);
  // THEN no error exceeds 3σ, and the accelerometer is reported unobservable
  for (std::size_t k = 0; k < t.size(); ++k) EXPECT_LE(t[k].worst_z, 3.0) << kinds()[k].name;
  for (const auto& r : results)
    for (bool o : r.calibration.accel.observable) EXPECT_FALSE(o);
  // AND the hard iron, which the sphere fit needs no pose for, is found
  EXPECT_LE(t[4].worst_error, 0.1);
}

// With a calibrated accelerometer, the hard iron is no obstacle on the paper's experiment:
// the acceptance bar of the issue holds (gyro scale 1e-3, offset 2e-4 rad/s, hard iron 1 µT).
TEST(reference_errors, paper_experiment_with_hard_iron_meets_the_bar) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    // GIVEN the paper's experiment with up to 60 µT of hard iron
    auto config = random_uncalibrated_truth(sim::Scenario::paper, seed);
    config.accel_bias_mps2 = {0.0, 0.0, 0.0};
    config.accel_scale = {1.0, 1.0, 1.0};
    // WHEN the hard iron is estimated
    const auto r = run_scenario(config, whole_imu(filter::AccelModel::none));
    // THEN
    EXPECT_LE(r.scale_error().cwiseAbs().maxCoeff(), 1e-3) << "seed " << seed;
    EXPECT_LE(r.bias_error_radps().cwiseAbs().maxCoeff(), 2e-4) << "seed " << seed;
    EXPECT_LE(r.hard_iron_error_uT().cwiseAbs().maxCoeff(), 1.0) << "seed " << seed;
    EXPECT_TRUE(r.calibration.converged) << "seed " << seed;
    for (bool o : r.calibration.mag.observable) EXPECT_TRUE(o);
  }
}

// Taken as perfect, the same uncalibrated references give wrong gyro calibrations with small
// sigmas: the reason the reference errors are estimated.
TEST(reference_errors, taken_as_perfect_they_would_mislead) {
  std::printf("tumble, references taken as perfect, 8 seeds\n");
  const std::vector<Tally> t = run_seeds(sim::Scenario::tumble, filter::FilterOptions{});
  EXPECT_GT(t[0].worst_z, 5.0);
}
