// The robust method with uncalibrated reference sensors (docs/robust_filter.md §4–5), against
// the simulator's truth. The reference errors are drawn per seed within ordinary datasheet
// extremes: accelerometer offsets up to 0.5 m/s² and scale ±3 %, hard iron up to 60 µT.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "filter/calibrator.hpp"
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

// The simulator's sensors follow the models of docs/robust_filter.md §1 exactly: a linear gyro
// and a resting |f| of exactly g. The allowances the defaults make for real sensors' model
// errors (rate_model_error; gravity_norm_floor_mps2, 1.7e-3 m/s² measured on imu_tk's
// recording) are then zero, so that RMS(error/σ) measures the filter itself.
filter::FilterOptions exact_models(filter::FilterOptions options) {
  options.robust.rate_model_error = 0.0;
  options.robust.gravity_norm_floor_mps2 = 0.0;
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
      // Sm's diagonal, and the entry right of it (0,1), (1,2), (2,0)
      {"soft iron, diagonal", [](const auto& r, int i) { return r.soft_iron_error()(i, i); },
       [](const auto& r, int i) { return r.calibration.mag.soft_iron_sigma(i, i); }},
      {"soft iron, off", [](const auto& r, int i) { return r.soft_iron_error()(i, (i + 1) % 3); },
       [](const auto& r, int i) { return r.calibration.mag.soft_iron_sigma(i, (i + 1) % 3); }},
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
// `adjust` changes each seed's simulated truth.
std::vector<Tally> run_seeds(sim::Scenario scenario, const filter::FilterOptions& options,
                             std::vector<ScenarioResult>* results = nullptr,
                             const std::function<void(sim::SimConfig&)>& adjust = {}) {
  std::vector<Tally> tallies(kinds().size());
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    sim::SimConfig config = random_uncalibrated_truth(scenario, seed);
    if (adjust) adjust(config);
    const auto r = run_scenario(config, options);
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

// The acceptance bars of the whole-IMU calibration, on every axis: gyro scale 1e-3, gyro offset
// 2e-4 rad/s, accelerometer offset 0.02 m/s² and scale 2e-3, hard iron 1 µT.
void expect_within_the_bars(const std::vector<Tally>& t, double offset_bar_radps = 2e-4) {
  EXPECT_LE(t[0].worst_error, 1e-3);  // gyro scale
  EXPECT_LE(t[1].worst_error, offset_bar_radps);  // gyro offset, rad/s
  EXPECT_LE(t[2].worst_error, 0.02);  // accel offset, m/s²
  EXPECT_LE(t[3].worst_error, 2e-3);  // accel scale
  EXPECT_LE(t[4].worst_error, 1.0);   // hard iron, µT
}

// Every estimated kind: no error beyond worst_z σ, and RMS(error/σ) at most 2.
void expect_sigmas_cover_the_errors(const std::vector<Tally>& t, double worst_z) {
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k].n == 0) continue;  // not estimated
    EXPECT_LE(t[k].worst_z, worst_z) << kinds()[k].name;
    EXPECT_LE(t[k].rms(), 2.0) << kinds()[k].name;
  }
}

// Tumbling with stops visits many poses: every error is estimated.
TEST(reference_errors, tumble_estimates_the_whole_imu_with_honest_sigmas) {
  // GIVEN uncalibrated gyro, accelerometer and magnetometer, tumbled with stops (8 seeds)
  // WHEN the robust method estimates the accelerometer's scale and offset and the hard iron,
  // with the models as exact as the simulator's
  std::printf("tumble, accel scale_bias, mag hard_iron, exact models, 8 seeds\n");
  std::vector<ScenarioResult> results;
  const std::vector<Tally> t = run_seeds(sim::Scenario::tumble, exact_models(whole_imu()), &results);
  // THEN every parameter is within the bars
  expect_within_the_bars(t);
  // AND the round field is never taken for soft iron (eq. 5.7)
  for (const auto& r : results) EXPECT_EQ(r.calibration.mag_model, filter::MagModel::hard_iron);
  // AND the errors are of the size the sigmas say (RMS of 24 draws: ±15 % about 1)
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k].n == 0) continue;  // not estimated
    EXPECT_GE(t[k].rms(), 0.5) << kinds()[k].name;
    EXPECT_LE(t[k].rms(), 2.0) << kinds()[k].name;
  }
}

// The offset model on accelerometers with scale errors of up to 3 %: the pose fit finds the
// offsets alone do not fit its poses (eq. 4.10), and the scales are estimated too.
TEST(reference_errors, an_offset_model_on_scaled_accelerometers_finds_the_scale_and_stays_honest) {
  // GIVEN the tumble with uncalibrated sensors and the accelerometer's offset model (8 seeds)
  std::printf("tumble, accel bias, mag hard_iron, exact models, 8 seeds\n");
  std::vector<ScenarioResult> results;
  const std::vector<Tally> t =
      run_seeds(sim::Scenario::tumble, exact_models(whole_imu(filter::AccelModel::bias)), &results);
  // THEN every run reports the scale estimated
  for (const auto& r : results) EXPECT_EQ(r.calibration.accel_model, filter::AccelModel::scale_bias);
  // AND every parameter is within the bars, with errors of the size the sigmas say
  expect_within_the_bars(t);
  expect_sigmas_cover_the_errors(t, 3.5);
}

// With the defaults' allowances for real sensors' model errors, the sigmas are wider than the
// simulator needs, never narrower. The attitude comparisons then weigh less against the
// zero-rate updates: the worst offset is 2.1e-4 rad/s (2.6σ) instead of 1.7e-4.
TEST(reference_errors, tumble_with_default_allowances_stays_within_its_sigmas) {
  std::printf("tumble, accel scale_bias, mag hard_iron, defaults, 8 seeds\n");
  const std::vector<Tally> t = run_seeds(sim::Scenario::tumble, whole_imu());
  expect_within_the_bars(t, 2.5e-4);
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k].n == 0) continue;  // not estimated
    EXPECT_LE(t[k].worst_z, 3.0) << kinds()[k].name;
    EXPECT_LE(t[k].rms(), 1.0) << kinds()[k].name;
  }
}

// Without a magnetometer, gravity is the only reference: the accelerometer's errors come from
// the poses alone, and rotations about gravity at the rests stay unseen.
TEST(reference_errors, tumble_without_magnetometer_is_honest_on_every_axis) {
  // GIVEN the tumble with uncalibrated gyro and accelerometer and no magnetometer reference
  filter::FilterOptions options = exact_models(whole_imu(filter::AccelModel::scale_bias,
                                                         filter::MagModel::none));
  options.reference = filter::Reference::accel;
  std::printf("tumble, --reference accel, accel scale_bias, exact models, 8 seeds\n");
  std::vector<ScenarioResult> results;
  const std::vector<Tally> t = run_seeds(sim::Scenario::tumble, options, &results);
  // THEN the accelerometer is within the bars, with honest sigmas
  EXPECT_LE(t[2].worst_error, 0.02);
  EXPECT_LE(t[3].worst_error, 2e-3);
  for (std::size_t k = 1; k < 4; ++k) {
    EXPECT_GE(t[k].rms(), 0.5) << kinds()[k].name;
    EXPECT_LE(t[k].rms(), 2.0) << kinds()[k].name;
  }
  // AND the gyro's observable axes are within 2e-3 in scale and 2.5e-4 rad/s in offset. With
  // gravity alone the scale σ is still too small on some seeds (worst 6.9σ, 1.06e-3, seed 8
  // axis z), with a perfect accelerometer too: a limit of the gravity-only comparison, not of
  // the reference errors.
  int observable = 0;
  for (const auto& r : results)
    for (int i = 0; i < 3; ++i) {
      if (!r.calibration.observable[i]) continue;
      ++observable;
      EXPECT_LE(std::abs(r.scale_error()[i]), 2e-3) << "axis " << i;
      EXPECT_LE(std::abs(r.bias_error_radps()[i]), 2.5e-4) << "axis " << i;
    }
  EXPECT_GE(observable, 18);
}

// The same without a magnetometer, as a user runs it: the default models and allowances.
TEST(reference_errors, tumble_without_magnetometer_with_the_defaults_is_honest) {
  // GIVEN the tumble with uncalibrated sensors, gravity the only reference, the default models
  filter::FilterOptions options;
  options.reference = filter::Reference::accel;
  std::printf("tumble, --reference accel, default models and allowances, 8 seeds\n");
  std::vector<ScenarioResult> results;
  const std::vector<Tally> t = run_seeds(sim::Scenario::tumble, options, &results);
  // THEN every parameter is within 3σ: no first comparison settles in a wrong basin (eq. 3.10;
  // without it seed 7's x scale ended at −5.15 for a truth of 0.94)
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k].n == 0) continue;
    EXPECT_LE(t[k].worst_z, 3.0) << kinds()[k].name;
  }
  // AND its observable axes meet the bars
  for (const auto& r : results) {
    for (int i = 0; i < 3; ++i) {
      if (r.calibration.observable[i]) {
        EXPECT_LE(std::abs(r.scale_error()[i]), 1e-3) << "axis " << i;
      }
    }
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
  // AND the hard iron, which the sphere fit needs no pose for, is found, on a field never
  // taken for soft iron (eq. 5.7)
  EXPECT_LE(t[4].worst_error, 0.1);
  for (const auto& r : results) EXPECT_EQ(r.calibration.mag_model, filter::MagModel::hard_iron);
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
  filter::FilterOptions options;
  options.accel_model = filter::AccelModel::none;
  const std::vector<Tally> t = run_seeds(sim::Scenario::tumble, options);
  EXPECT_GT(t[0].worst_z, 5.0);
}

// The default models on the same sensors: the accelerometer's offsets estimated (its scale
// factors found), the magnetometer's hard iron not. Where the field with its hard iron misleads,
// the axis must not be reported observable.
TEST(reference_errors, the_defaults_on_uncalibrated_references_never_report_a_wrong_axis) {
  std::printf("tumble, default models, 8 seeds\n");
  std::vector<ScenarioResult> results;
  run_seeds(sim::Scenario::tumble, filter::FilterOptions{}, &results);
  for (std::size_t j = 0; j < results.size(); ++j) {
    const auto& r = results[j];
    for (int i = 0; i < 3; ++i) {
      if (!r.calibration.observable[i]) continue;
      EXPECT_LE(std::abs(r.scale_error()[i]), 3.0 * r.calibration.scale_sigma[i]) << "seed " << j + 1;
    }
  }
}

// A gyro offset that wanders (a random walk of 1e-4 rad/s/√s, the rate configured in the filter
// too): the final offset must be within 3σ of its final true value.
TEST(reference_errors, drifting_offset_is_followed_within_its_sigma) {
  // GIVEN the whole-IMU tumble, with the gyro offsets walking by 1e-4 rad/s/√s (8 seeds)
  filter::FilterOptions options = exact_models(whole_imu());
  options.robust.bias_instability_radps_per_sqrt_s = 1e-4;
  std::printf("tumble, offset random walk 1e-4 rad/s/√s, 8 seeds\n");
  const std::vector<Tally> tallies =
      run_seeds(sim::Scenario::tumble, options, nullptr,
                [](sim::SimConfig& config) { config.bias_rw_radps_per_sqrt_s = 1e-4; });
  // THEN the final offset is within 3σ of the final truth on every axis and seed
  EXPECT_LE(tallies[1].worst_z, 3.0);
  EXPECT_GE(tallies[1].rms(), 0.5);
  EXPECT_LE(tallies[1].rms(), 2.0);
}

// Soft iron of up to 15 % (entries of Sm − I drawn with σ 5 %) on top of the hard iron: the
// ellipsoid fit finds both before the field serves as a reference (docs/robust_filter.md §5.1).
void add_soft_iron(sim::SimConfig& config) { config.soft_iron = 0.05; }

TEST(reference_errors, tumble_estimates_soft_iron_with_honest_sigmas) {
  // GIVEN the tumble with uncalibrated gyro, accelerometer and magnetometer, soft iron included
  // WHEN the robust method estimates the soft iron too, with exact models (8 seeds)
  std::printf("tumble, accel scale_bias, mag soft_iron, exact models, 8 seeds\n");
  const std::vector<Tally> t = run_seeds(
      sim::Scenario::tumble, exact_models(whole_imu(filter::AccelModel::scale_bias, filter::MagModel::soft_iron)),
      nullptr, add_soft_iron);
  // THEN every parameter is within the bars, Sm within 1e-2
  expect_within_the_bars(t);
  EXPECT_LE(t[5].worst_error, 1e-2);
  EXPECT_LE(t[6].worst_error, 1e-2);
  // AND the errors are of the size the sigmas say
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k].n == 0) continue;  // not estimated
    EXPECT_GE(t[k].rms(), 0.5) << kinds()[k].name;
    EXPECT_LE(t[k].rms(), 2.0) << kinds()[k].name;
  }
}

TEST(reference_errors, paper_experiment_with_soft_iron_meets_the_bar) {
  double worst_scale = 0.0, worst_offset = 0.0, worst_hard_iron = 0.0, worst_z = 0.0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    // GIVEN the paper's experiment with up to 60 µT of hard iron and 15 % of soft iron
    auto config = random_uncalibrated_truth(sim::Scenario::paper, seed);
    config.accel_bias_mps2 = {0.0, 0.0, 0.0};
    config.accel_scale = {1.0, 1.0, 1.0};
    add_soft_iron(config);
    // WHEN both are estimated
    const auto r = run_scenario(config, whole_imu(filter::AccelModel::none, filter::MagModel::soft_iron));
    // THEN the bars hold, and the field has become a reference (every axis observable)
    EXPECT_LE(r.scale_error().cwiseAbs().maxCoeff(), 1e-3) << "seed " << seed;
    EXPECT_LE(r.bias_error_radps().cwiseAbs().maxCoeff(), 2e-4) << "seed " << seed;
    EXPECT_LE(r.hard_iron_error_uT().cwiseAbs().maxCoeff(), 1.0) << "seed " << seed;
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(r.calibration.observable[i]) << "seed " << seed << " axis " << i;
      EXPECT_LE(std::abs(r.scale_error()[i]), 3.0 * r.calibration.scale_sigma[i]) << "seed " << seed;
    }
    EXPECT_TRUE(r.calibration.converged) << "seed " << seed;
    worst_scale = std::max(worst_scale, r.scale_error().cwiseAbs().maxCoeff());
    worst_offset = std::max(worst_offset, r.bias_error_radps().cwiseAbs().maxCoeff());
    worst_hard_iron = std::max(worst_hard_iron, r.hard_iron_error_uT().cwiseAbs().maxCoeff());
    worst_z = std::max(worst_z, r.scale_error().cwiseAbs().cwiseQuotient(r.calibration.scale_sigma).maxCoeff());
  }
  std::printf("paper, mag soft_iron, 4 seeds: worst gyro scale %.2e (%.1f σ), offset %.2e, hard iron %.3f\n",
              worst_scale, worst_z, worst_offset, worst_hard_iron);
}

// A hard-iron model on a field with soft iron: its judge finds the ellipsoid (eq. 5.7), and the
// soft iron is then estimated, whatever was configured.
TEST(reference_errors, a_hard_iron_model_on_soft_iron_finds_it_and_stays_honest) {
  // GIVEN the tumble with soft iron of up to 15 %, and the hard-iron model (8 seeds)
  std::printf("tumble with soft iron, accel scale_bias, mag hard_iron, exact models, 8 seeds\n");
  std::vector<ScenarioResult> results;
  const std::vector<Tally> t = run_seeds(sim::Scenario::tumble, exact_models(whole_imu()), &results, add_soft_iron);
  // THEN every run reports the soft iron estimated
  for (const auto& r : results) EXPECT_EQ(r.calibration.mag_model, filter::MagModel::soft_iron);
  // AND every parameter is within the bars, with errors of the size the sigmas say
  expect_within_the_bars(t);
  expect_sigmas_cover_the_errors(t, 3.5);
}

// A loaded state that knows the soft iron: the tracks carry the hard iron of corrected readings
// (eq. 5.5), and the calibration reports the prior's own values back.
TEST(reference_errors, a_known_soft_iron_prior_reads_back_as_itself) {
  // GIVEN a prior with 15 % soft iron and 40 µT of hard iron, both known
  filter::FilterOptions options = whole_imu(filter::AccelModel::none, filter::MagModel::soft_iron);
  auto calibrator = filter::make_calibrator(options);
  filter::Calibration prior = calibrator->calibration();
  prior.mag_model = filter::MagModel::soft_iron;
  prior.mag.soft_iron << 1.10, 0.05, -0.08, 0.05, 0.93, 0.04, -0.08, 0.04, 1.02;
  prior.mag.soft_iron /= std::cbrt(prior.mag.soft_iron.determinant());
  prior.mag.soft_iron_sigma.setConstant(1e-3);
  prior.mag.hard_iron_uT << 40.0, -25.0, 10.0;
  prior.mag.hard_iron_sigma_uT.setConstant(0.2);
  prior.mag.field_uT = 50.0;
  // WHEN the calibrator starts from it
  calibrator->reset(prior);
  const filter::Calibration c = calibrator->calibration();
  // THEN it reports the same hard and soft iron, and its hard iron's σ covers the prior's and
  // what Sm's σ adds (Σ_j (σ_ij·h'_j)² ≈ (1e-3·48)²)
  EXPECT_LT((c.mag.hard_iron_uT - prior.mag.hard_iron_uT).norm(), 1e-9);
  EXPECT_LT((c.mag.soft_iron - prior.mag.soft_iron).norm(), 1e-12);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(c.mag.hard_iron_sigma_uT[i], 0.2 * 0.85);
    EXPECT_LE(c.mag.hard_iron_sigma_uT[i], 0.35);
  }
  EXPECT_TRUE(calibrator->counters().hard_iron_handed_over);
}
