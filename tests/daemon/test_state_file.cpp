// GIVEN a device's calibration WHEN saved and loaded THEN it comes back as the prior with its
// covariance inflated; a corrupt, truncated or foreign file is set aside, never fatal.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "imucal/daemon/state_file.hpp"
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

}  // namespace
}  // namespace imucal::daemon
