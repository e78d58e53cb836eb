// The robust method on real hand-held recordings (BROAD, see ../shared/data/README.md), with a
// known scale/bias error injected into the gyro: g' = S·g + b. The recordings are not part of
// the repository; the tests are skipped when ../shared/data/broad (or $IMUCAL_SHARED_DATA/broad)
// is absent.
//
// Truth: the data README's batch fit of scale and bias to the optical orientation at the
// static intervals (static-to-static rotations, zero rate inside them), per trial; with the
// injection it becomes S·scale and S·bias + b. That fit itself is uncertain by ~3e-4 in scale
// (an independent refit with other interval limits moves it by up to 1e-3 on trial 05), so the
// bounds are the acceptance bars of the calibration core: 2e-3 in scale, 2e-4 rad/s in bias,
// and 5e-3 in scale with gravity alone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "imucal/filter/filter_options.hpp"
#include "io/sample_csv_reader.hpp"
#include "pipeline/device_pipeline.hpp"

using namespace imucal;

namespace {

struct Trial {
  const char* file;
  Eigen::Vector3d scale;      // the sensor's own, from the optical truth
  Eigen::Vector3d bias_radps;
};

const Trial kTrial05{"05_undisturbed_slow_rotation_with_breaks_B.csv", {1.0106, 0.9990, 1.0014},
                     {0.00347, 0.00206, -0.00395}};
const Trial kTrial09{"09_undisturbed_fast_rotation_with_breaks_B.csv", {0.9961, 0.9970, 1.0018},
                     {0.00363, 0.00209, -0.00409}};

// the injected error: within the datasheet range, different on every axis
const Eigen::Vector3d kInjectedScale{1.03, 0.98, 1.05};
const Eigen::Vector3d kInjectedBias_radps{0.01, -0.02, 0.015};

std::filesystem::path broad_dir() {
  if (const char* env = std::getenv("IMUCAL_SHARED_DATA")) return std::filesystem::path(env) / "broad";
  return std::filesystem::path(IMUCAL_SOURCE_DIR) / ".." / "shared" / "data" / "broad";
}

struct Outcome {
  filter::Calibration calibration;
  Eigen::Vector3d scale_error;
  Eigen::Vector3d bias_error_radps;
};

Outcome replay_with_injected_error(const Trial& trial, filter::Reference reference,
                                   filter::AccelModel accel_model = filter::default_accel_model(filter::Method::robust)) {
  filter::FilterOptions options;
  options.reference = reference;
  options.accel_model = accel_model;
  DevicePipeline pipeline(options, 200.0);
  io::SampleCsvReader reader((broad_dir() / trial.file).string());
  ImuSample sample;
  while (reader.next(sample)) {
    for (int i = 0; i < 3; ++i)
      sample.gyro_radps[i] = kInjectedScale[i] * sample.gyro_radps[i] + kInjectedBias_radps[i];
    pipeline.push(sample);
  }
  pipeline.finish();
  Outcome o;
  o.calibration = pipeline.calibration();
  o.scale_error = o.calibration.scale() - kInjectedScale.cwiseProduct(trial.scale);
  o.bias_error_radps =
      o.calibration.bias_radps - (kInjectedScale.cwiseProduct(trial.bias_radps) + kInjectedBias_radps);
  return o;
}

class BroadRecording : public ::testing::TestWithParam<Trial> {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(broad_dir() / GetParam().file))
      GTEST_SKIP() << "BROAD recording not found under " << broad_dir();
  }
};

}  // namespace

// GIVEN a real hand-held recording with a known error injected into its gyro,
// WHEN it is calibrated with accelerometer and magnetometer,
// THEN scale and offset match the optical truth within the acceptance bars.
TEST_P(BroadRecording, attitude_reference_recovers_the_injected_error) {
  const Outcome o = replay_with_injected_error(GetParam(), filter::Reference::attitude);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(o.scale_error[i]), 2e-3) << "axis " << i;
    EXPECT_LE(std::abs(o.bias_error_radps[i]), 2e-4) << "axis " << i;
    EXPECT_TRUE(o.calibration.observable[i]) << "axis " << i;
  }
}

std::string trial_name(const ::testing::TestParamInfo<Trial>& trial) {
  return std::string("trial_") + std::string(trial.param.file).substr(0, 2);
}
INSTANTIATE_TEST_SUITE_P(shared_trials, BroadRecording, ::testing::Values(kTrial05, kTrial09),
                         trial_name);

// GIVEN trial 09 and no magnetometer, WHEN calibrated from gravity alone,
// THEN every axis reported observable has its scale within 5e-3, and the offsets still match.
TEST(broad_recording, gravity_only_reference_on_trial_09) {
  if (!std::filesystem::exists(broad_dir() / kTrial09.file))
    GTEST_SKIP() << "BROAD recording not found under " << broad_dir();
  const Outcome o = replay_with_injected_error(kTrial09, filter::Reference::accel);
  int observable = 0;
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(o.bias_error_radps[i]), 2e-4) << "axis " << i;
    if (!o.calibration.observable[i]) continue;
    ++observable;
    EXPECT_LE(std::abs(o.scale_error[i]), 5e-3) << "axis " << i;
  }
  EXPECT_GE(observable, 1);
}

// GIVEN either trial with its known error, WHEN calibrated with the accelerometer taken as
// calibrated (every rest of these trials lies on one face, so the default model's offsets
// across gravity are not observable),
// THEN every scale and offset error is within 3 σ of the optical truth: the offset's σ covers
// the wander between rests (the learnt random walk, docs/robust_filter.md §6.2), and the
// offsets' errors are of its size, RMS(error/σ) at least 0.5 over both trials.
TEST(broad_recording, sigmas_cover_the_errors_against_the_optical_truth) {
  double sum_offset_z2 = 0.0;
  int n = 0;
  for (const Trial& trial : {kTrial05, kTrial09}) {
    if (!std::filesystem::exists(broad_dir() / trial.file))
      GTEST_SKIP() << "BROAD recording not found under " << broad_dir();
    const Outcome o = replay_with_injected_error(trial, filter::Reference::attitude, filter::AccelModel::none);
    const filter::Calibration& c = o.calibration;
    std::printf("%s\n", trial.file);
    for (int i = 0; i < 3; ++i) {
      std::printf("  axis %d: scale error %+.2e σ %.2e | offset error %+.2e σ %.2e rad/s\n", i, o.scale_error[i],
                  c.scale_sigma[i], o.bias_error_radps[i], c.bias_sigma_radps[i]);
      EXPECT_LE(std::abs(o.scale_error[i]), 3.0 * c.scale_sigma[i]) << trial.file << " axis " << i;
      EXPECT_LE(std::abs(o.bias_error_radps[i]), 3.0 * c.bias_sigma_radps[i]) << trial.file << " axis " << i;
      sum_offset_z2 += std::pow(o.bias_error_radps[i] / c.bias_sigma_radps[i], 2);
      ++n;
    }
  }
  EXPECT_GE(std::sqrt(sum_offset_z2 / n), 0.5);
}

// GIVEN both trials, one sensor moved slowly (05) and fast (09), with the same injected error,
// WHEN each is calibrated on its own,
// THEN their scales agree within 3 σ of their difference. Each trial's optical fit shares the
// gyro's residuals with the filter (tools/broad_stretch_residuals.py: 8e-3 rad per stretch at
// the fit's own parameters), so the error against it says little; the other trial does not
// share them. A σ as small as the error against the optical fit (1e-4 to 8e-4) would put the
// two x scales, 1.5e-2 apart, more than 10 σ apart (docs/robust_filter.md §7.1).
TEST(broad_recording, sigmas_cover_the_scale_of_the_same_sensor_in_the_other_trial) {
  for (const Trial& trial : {kTrial05, kTrial09})
    if (!std::filesystem::exists(broad_dir() / trial.file))
      GTEST_SKIP() << "BROAD recording not found under " << broad_dir();
  const filter::Calibration slow =
      replay_with_injected_error(kTrial05, filter::Reference::attitude, filter::AccelModel::none).calibration;
  const filter::Calibration fast =
      replay_with_injected_error(kTrial09, filter::Reference::attitude, filter::AccelModel::none).calibration;
  for (int i = 0; i < 3; ++i) {
    const double difference = slow.scale()[i] - fast.scale()[i];
    const double sigma = std::hypot(slow.scale_sigma[i], fast.scale_sigma[i]);
    std::printf("axis %d: scale 05 %.5f, 09 %.5f, difference %+.2e, σ of the difference %.2e\n", i,
                slow.scale()[i], fast.scale()[i], difference, sigma);
    EXPECT_LE(std::abs(difference), 3.0 * sigma) << "axis " << i;
  }
}
