// GIVEN a device's calibration WHEN saved and loaded THEN it comes back as the prior with its
// covariance inflated; a corrupt, truncated or foreign file is set aside, never fatal.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "daemon/state_file.hpp"
#include "support/device_configs.hpp"
#include "support/temp_dir.hpp"

namespace imucal::daemon {
namespace {

DeviceConfig device() { return test_support::serial_witmotion_device(); }

filter::Calibration calibration() {
  filter::Calibration c;
  c.device = "imu0";
  c.matrix.diagonal() << 1.02, 0.97, 1.05;
  c.bias_radps << 0.01, -0.02, 0.003;
  c.scale_sigma << 1e-3, 2e-3, 3e-3;
  c.bias_sigma_radps << 1e-4, 2e-4, 3e-4;
  c.observable = {true, true, false};
  c.accel_model = device().filter.accel_model;  // as the device's filter reports it
  c.samples = 1000;
  return c;
}

TEST(StateFile, RoundTripInflatesTheCovariance) {
  test_support::TempDir dir;
  const auto path = state_file_path(dir.file(""), "imu0");
  save_state_file(path, device(), calibration());
  const LoadedState loaded = load_state_file(path, device(), 4.0);
  ASSERT_EQ(loaded.outcome, LoadedState::Outcome::loaded) << loaded.message;
  ASSERT_TRUE(loaded.prior);
  EXPECT_NEAR(loaded.prior->matrix(1, 1), 0.97, 1e-15);
  EXPECT_NEAR(loaded.prior->bias_radps.y(), -0.02, 1e-15);
  // covariance ×4 = sigma ×2
  EXPECT_NEAR(loaded.prior->scale_sigma.z(), 6e-3, 1e-15);
  EXPECT_NEAR(loaded.prior->bias_sigma_radps.x(), 2e-4, 1e-15);
  // only the final file remains: no temporary left beside it
  EXPECT_EQ(dir.entry_count(), 1u);
}

TEST(StateFile, AccelAndMagRoundTripWithTheirCovarianceInflated) {
  // GIVEN a device that estimates its accelerometer and magnetometer errors, and its calibration
  test_support::TempDir dir;
  const auto path = state_file_path(dir.file(""), "imu0");
  DeviceConfig sensors = device();
  sensors.filter.accel_model = filter::AccelModel::scale_bias;
  sensors.filter.mag_model = filter::MagModel::hard_iron;
  filter::Calibration c = calibration();
  c.accel_model = sensors.filter.accel_model;
  c.mag_model = sensors.filter.mag_model;
  c.accel.matrix.diagonal() << 1.002, 0.997, 1.001;
  c.accel.bias_mps2 << 0.1, -0.05, 0.2;
  c.accel.bias_sigma_mps2 << 0.01, 0.02, 0.03;
  c.accel.scale_sigma << 1e-3, 2e-3, 3e-3;
  c.accel.observable = {true, true, false};
  c.mag.hard_iron_uT << 15.0, -8.0, 3.5;
  c.mag.hard_iron_sigma_uT << 0.5, 1.0, 1.5;
  c.mag.field_uT = 49.5;
  c.mag.observable = {true, false, true};

  // WHEN saved and loaded with inflation 4
  save_state_file(path, sensors, c);
  const LoadedState loaded = load_state_file(path, sensors, 4.0);

  // THEN both come back as the prior, their sigmas doubled like the gyro's
  ASSERT_EQ(loaded.outcome, LoadedState::Outcome::loaded) << loaded.message;
  const filter::Calibration& prior = *loaded.prior;
  EXPECT_EQ(prior.accel_model, filter::AccelModel::scale_bias);
  EXPECT_EQ(prior.mag_model, filter::MagModel::hard_iron);
  EXPECT_EQ(prior.accel.matrix, c.accel.matrix);
  EXPECT_EQ(prior.accel.bias_mps2, c.accel.bias_mps2);
  EXPECT_NEAR(prior.accel.bias_sigma_mps2.z(), 0.06, 1e-15);
  EXPECT_NEAR(prior.accel.scale_sigma.x(), 2e-3, 1e-15);
  EXPECT_EQ(prior.accel.observable, c.accel.observable);
  EXPECT_EQ(prior.mag.hard_iron_uT, c.mag.hard_iron_uT);
  EXPECT_NEAR(prior.mag.hard_iron_sigma_uT.y(), 2.0, 1e-15);
  EXPECT_EQ(prior.mag.field_uT, 49.5);
  EXPECT_EQ(prior.mag.observable, c.mag.observable);

  // AND a device configured with other sensor models sets the file aside
  save_state_file(path, sensors, c);
  DeviceConfig gyro_only = device();
  gyro_only.filter.accel_model = filter::AccelModel::none;
  EXPECT_EQ(load_state_file(path, gyro_only, 4.0).outcome, LoadedState::Outcome::set_aside);
  save_state_file(path, sensors, c);
  DeviceConfig soft = sensors;
  soft.filter.mag_model = filter::MagModel::soft_iron;
  EXPECT_EQ(load_state_file(path, soft, 4.0).outcome, LoadedState::Outcome::set_aside);
}

TEST(StateFile, AModelTheFilterGrewItselfIsKept) {
  // GIVEN a device configured with the accelerometer's offsets and the hard iron, whose fits
  // found the accelerometer's scale factors and the soft iron too
  test_support::TempDir dir;
  const auto path = state_file_path(dir.file(""), "imu0");
  DeviceConfig sensors = device();
  sensors.filter.accel_model = filter::AccelModel::bias;
  sensors.filter.mag_model = filter::MagModel::hard_iron;
  filter::Calibration c = calibration();
  c.accel_model = filter::AccelModel::scale_bias;
  c.accel.matrix.diagonal() << 1.02, 0.99, 1.015;
  c.accel.scale_sigma << 1e-3, 1e-3, 1e-3;
  c.mag_model = filter::MagModel::soft_iron;
  c.mag.soft_iron << 1.05, 0.02, 0.0, 0.02, 0.97, 0.01, 0.0, 0.01, 0.98;
  c.mag.soft_iron_sigma.setConstant(2e-3);
  c.mag.field_uT = 50.0;

  // WHEN saved and loaded under the same configuration
  save_state_file(path, sensors, c);
  const LoadedState loaded = load_state_file(path, sensors, 4.0);

  // THEN the grown models come back with it
  ASSERT_EQ(loaded.outcome, LoadedState::Outcome::loaded) << loaded.message;
  EXPECT_EQ(loaded.prior->accel_model, filter::AccelModel::scale_bias);
  EXPECT_EQ(loaded.prior->mag_model, filter::MagModel::soft_iron);
  EXPECT_NEAR(loaded.prior->accel.matrix(0, 0), 1.02, 1e-15);
  EXPECT_NEAR(loaded.prior->mag.soft_iron(0, 1), 0.02, 1e-15);

  // AND a configuration that asks for less than the state holds still sets it aside
  save_state_file(path, sensors, c);
  DeviceConfig less = sensors;
  less.filter.mag_model = filter::MagModel::none;
  EXPECT_EQ(load_state_file(path, less, 4.0).outcome, LoadedState::Outcome::set_aside);
}

TEST(StateFile, AbsentFileIsNoPrior) {
  test_support::TempDir dir;
  const LoadedState loaded = load_state_file(dir.file("imu0.json"), device(), 4.0);
  EXPECT_EQ(loaded.outcome, LoadedState::Outcome::absent);
  EXPECT_FALSE(loaded.prior);
}

class StateFileSetAside : public ::testing::TestWithParam<std::string> {};

TEST_P(StateFileSetAside, IsRenamedAndIgnored) {
  test_support::TempDir dir;
  const std::string path = dir.write("imu0.json", GetParam());
  const LoadedState loaded = load_state_file(path, device(), 4.0);
  EXPECT_EQ(loaded.outcome, LoadedState::Outcome::set_aside);
  EXPECT_FALSE(loaded.prior);
  EXPECT_NE(loaded.message.find(path), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::exists(path + ".corrupt"));
}

INSTANTIATE_TEST_SUITE_P(Corrupt, StateFileSetAside,
                         ::testing::Values("", "{", "not json", "[1,2,3]",
                                           R"({"format":"imucald-state","format_version":1})",
                                           R"({"format":"other","format_version":1})",
                                           R"({"format":"imucald-state","format_version":99})"));

TEST(StateFile, TruncatedFileIsSetAside) {
  test_support::TempDir dir;
  const auto path = state_file_path(dir.file(""), "imu0");
  save_state_file(path, device(), calibration());
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size / 2);
  EXPECT_EQ(load_state_file(path, device(), 4.0).outcome, LoadedState::Outcome::set_aside);
}

TEST(StateFile, ForeignDeviceOrModelIsSetAside) {
  test_support::TempDir dir;
  const auto path = state_file_path(dir.file(""), "imu0");
  save_state_file(path, device(), calibration());
  DeviceConfig other = device();
  other.path = "/dev/ttyUSB1";
  EXPECT_EQ(load_state_file(path, other, 4.0).outcome, LoadedState::Outcome::set_aside);

  save_state_file(path, device(), calibration());
  DeviceConfig full = device();
  full.filter.model = filter::GyroModel::full;
  EXPECT_EQ(load_state_file(path, full, 4.0).outcome, LoadedState::Outcome::set_aside);
}

// GIVEN state files that are not regular files, or far too large, WHEN loaded, THEN none is
// read (a symbolic link to /dev/zero would be read without end, a FIFO would wait for a
// writer) and each is set aside with the reason.
TEST(StateFile, ALinkAFifoAndAnOversizeFileAreSetAsideUnread) {
  test_support::TempDir dir;
  const std::string link = dir.file("link.json");
  std::filesystem::create_symlink("/dev/zero", link);
  const LoadedState linked = load_state_file(link, device(), 4.0);
  EXPECT_EQ(linked.outcome, LoadedState::Outcome::set_aside);
  EXPECT_NE(linked.message.find("symbolic link"), std::string::npos) << linked.message;

  const std::string fifo = dir.file("fifo.json");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const LoadedState piped = load_state_file(fifo, device(), 4.0);
  EXPECT_EQ(piped.outcome, LoadedState::Outcome::set_aside);
  EXPECT_NE(piped.message.find("not a regular file"), std::string::npos) << piped.message;

  const std::string large = dir.write("large.json", std::string(2 << 20, ' '));
  const LoadedState oversize = load_state_file(large, device(), 4.0);
  EXPECT_EQ(oversize.outcome, LoadedState::Outcome::set_aside);
  EXPECT_NE(oversize.message.find("larger than 1 MiB"), std::string::npos) << oversize.message;
}

// GIVEN a file already set aside, WHEN the next one is, THEN both are kept: a state set aside
// (say, for a device whose path changed and will change back) is never overwritten.
TEST(StateFile, ASecondFileSetAsideKeepsTheFirst) {
  test_support::TempDir dir;
  const auto path = state_file_path(dir.file(""), "imu0");
  save_state_file(path, device(), calibration());
  DeviceConfig moved = device();
  moved.path = "/dev/ttyUSB1";
  EXPECT_EQ(load_state_file(path, moved, 4.0).outcome, LoadedState::Outcome::set_aside);
  save_state_file(path, moved, calibration());
  const LoadedState second = load_state_file(path, device(), 4.0);
  EXPECT_EQ(second.outcome, LoadedState::Outcome::set_aside);
  std::filesystem::path first_aside = path, second_aside = path;
  first_aside += ".corrupt";
  second_aside += ".corrupt.1";
  EXPECT_NE(second.message.find(second_aside.string()), std::string::npos) << second.message;
  // the first, saved for the original path, loads again once renamed back
  std::filesystem::rename(first_aside, path);
  EXPECT_EQ(load_state_file(path, device(), 4.0).outcome, LoadedState::Outcome::loaded);
  EXPECT_TRUE(std::filesystem::exists(second_aside));
}

}  // namespace
}  // namespace imucal::daemon
