// imu_tk's own multi-position recording of an Xsens unit (../shared/data/imu_tk, BSD licence,
// see the data README there): raw counts converted with nominal datasheet sensitivities by
// tools/imu_tk_to_csv.sh, so that the accelerometer is off by about 1 m/s² and 7 %. Calibrated
// with gravity as the only reference, the full gyro model and the full accelerometer model, it
// is compared with imu_tk's batch calibration of the same recording. Skipped when the recording
// (or $IMUCAL_SHARED_DATA/imu_tk) is absent.
//
// imu_tk's model is calibrated = T·K·(raw − B); with nominal readings m = k·(raw − 32768) this
// is measured = S·true + offset with S = k·(T·K)⁻¹ and offset = k·(B − 32768), S upper
// triangular for the accelerometer, as ours (docs/robust_filter.md eq. 4.6). imu_tk assumes
// g = 9.81744 m/s², which the comparison uses too. Its result is an estimate, not a truth: it
// holds the gyro offset at the mean of the first 50 s, while the rests later in the recording
// show the x offset move by up to 2e-3 rad/s.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "imucal/filter/filter_options.hpp"
#include "io/sample_csv_reader.hpp"
#include "pipeline/device_pipeline.hpp"

using namespace imucal;

namespace {

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("IMUCAL_SHARED_DATA")) return std::filesystem::path(env) / "imu_tk";
  return std::filesystem::path(IMUCAL_SOURCE_DIR) / ".." / "shared" / "data" / "imu_tk";
}

constexpr double kZero_counts = 32768.0;
constexpr double kNominalGyro_radps = 2.1e-4;  // per count, as tools/imu_tk_to_csv.sh
constexpr double kNominalAccel_mps2 = 2.6e-3;
constexpr double kImuTkGravity_mps2 = 9.81744;

struct ImuTkResult {  // as the data README gives it
  Eigen::Matrix3d T;
  Eigen::Vector3d K;
  Eigen::Vector3d B_counts;
  Eigen::Matrix3d matrix(double nominal) const {
    return nominal * (T * K.asDiagonal().toDenseMatrix()).inverse();
  }
  Eigen::Vector3d offset(double nominal) const {
    return nominal * (B_counts - Eigen::Vector3d::Constant(kZero_counts));
  }
};

ImuTkResult imu_tk_accel() {
  ImuTkResult r;
  r.T << 1, -0.003359, -0.008906, 0, 1, -0.021334, 0, 0, 1;
  r.K << 2.41278e-3, 2.42712e-3, 2.41168e-3;
  r.B_counts << 33124.18, 33275.18, 32364.42;
  return r;
}

ImuTkResult imu_tk_gyro() {
  ImuTkResult r;
  r.T << 1, 0.005936, 0.001111, 0.008088, 1, -0.053557, 0.025307, -0.002551, 1;
  r.K << 2.092945e-4, 2.098985e-4, 2.094830e-4;
  r.B_counts << 32777.140, 32459.803, 32511.847;
  return r;
}

class ImuTkRecording : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(data_dir() / "xsens_acc.mat"))
      GTEST_SKIP() << "imu_tk recording not found under " << data_dir();
  }
};

}  // namespace

TEST_F(ImuTkRecording, whole_imu_calibration_agrees_with_imu_tk) {
  // GIVEN the recording, converted with nominal sensitivities by the documented converter
  const std::filesystem::path csv =
      std::filesystem::temp_directory_path() / ("imucal_imu_tk_" + std::to_string(::getpid()) + ".csv");
  const std::string command = std::string("\"") + IMUCAL_SOURCE_DIR + "/tools/imu_tk_to_csv.sh\" \"" +
                              (data_dir() / "xsens_acc.mat").string() + "\" \"" +
                              (data_dir() / "xsens_gyro.mat").string() + "\" > \"" + csv.string() + "\"";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;

  // WHEN it is calibrated with gravity alone, the full gyro and accelerometer models, imu_tk's
  // gravity, and the offset wander this unit shows between its rests (~1e-3 rad/s in 100 s)
  filter::FilterOptions options;
  options.reference = filter::Reference::accel;
  options.model = filter::GyroModel::full;
  options.accel_model = filter::AccelModel::full;
  options.robust.gravity_mps2 = kImuTkGravity_mps2;
  options.robust.bias_instability_radps_per_sqrt_s = 1e-4;
  DevicePipeline pipeline(options, 200.0);
  {
    io::SampleCsvReader reader(csv.string());
    ImuSample sample;
    while (reader.next(sample)) pipeline.push(sample);
  }
  pipeline.finish();
  std::filesystem::remove(csv);
  const filter::Calibration c = pipeline.calibration();
  // (what the filter did: the accelerometer's fit found its poses and handed over, the
  // comparisons used gravity only, and nothing went non-finite)
  const filter::FilterCounters counters = pipeline.calibrator().counters();
  EXPECT_TRUE(counters.accel_handed_over);
  EXPECT_GE(counters.accel_poses, 9u);
  EXPECT_GT(counters.gravity_fixes, 30u);
  EXPECT_EQ(counters.mag_fixes, 0u);
  EXPECT_GT(counters.zero_rate_updates, 0u);
  EXPECT_EQ(counters.numerical_resets, 0u);

  // THEN the accelerometer agrees with imu_tk's to 2e-3 m/s² in offset and 1e-3 in every
  // entry of its matrix (measured: 5e-4 m/s², and 6e-4 on Sa(0,2), 1e-4 elsewhere)
  ASSERT_EQ(c.accel_model, filter::AccelModel::full);
  const Eigen::Matrix3d accel_error = c.accel.matrix - imu_tk_accel().matrix(kNominalAccel_mps2);
  const Eigen::Vector3d accel_offset_error = c.accel.bias_mps2 - imu_tk_accel().offset(kNominalAccel_mps2);
  EXPECT_LE(accel_error.cwiseAbs().maxCoeff(), 1e-3) << accel_error;
  EXPECT_LE(accel_offset_error.cwiseAbs().maxCoeff(), 2e-3) << accel_offset_error.transpose();
  for (bool o : c.accel.observable) EXPECT_TRUE(o);

  // AND the gyro's scale within 3e-3 and its misalignment within 6e-3 of imu_tk's (measured:
  // 1.4e-3 and 5.0e-3 on H(0,2), the entry imu_tk's fixed x offset affects most), every axis
  // observable, and no entry further than 3.5σ from imu_tk's
  const Eigen::Matrix3d gyro_error = c.matrix - imu_tk_gyro().matrix(kNominalGyro_radps);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(c.observable[i]) << "axis " << i;
    for (int j = 0; j < 3; ++j) {
      EXPECT_LE(std::abs(gyro_error(i, j)), i == j ? 3e-3 : 6e-3) << "H(" << i << "," << j << ")";
      EXPECT_LE(std::abs(gyro_error(i, j)), 3.5 * c.matrix_sigma(i, j)) << "H(" << i << "," << j << ")";
    }
  }
}
