// GIVEN a process that keeps replacing a device's state file WHEN it is killed with SIGKILL at
// random moments, 200 times THEN the file always parses and holds either the previous or the
// new calibration — never a mix, never empty.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "daemon/state_file.hpp"
#include "support/device_configs.hpp"
#include "support/temp_dir.hpp"

namespace imucal::daemon {
namespace {

DeviceConfig device() { return test_support::serial_witmotion_device(); }

// Save number k carries k in its sample count, so any file tells which save wrote it.
filter::Calibration calibration(std::uint64_t k) {
  filter::Calibration c;
  c.device = "imu0";
  c.samples = k;
  c.accel_model = device().filter.accel_model;  // as the device's filter reports it
  c.matrix.diagonal() << 1.0 + 1e-6 * static_cast<double>(k), 1.0, 1.0;
  return c;
}

TEST(Reliability, KillDuringStateSavesLeavesAWholeFile) {
  test_support::TempDir dir;
  const auto path = state_file_path(dir.file(""), "imu0");
  save_state_file(path, device(), calibration(0));
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> delay_us(0, 20000);
  std::uint64_t last_seen = 0;
  for (int round = 0; round < 200; ++round) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      // saves last_seen+1, last_seen+2, ... until killed
      for (std::uint64_t k = last_seen + 1;; ++k) save_state_file(path, device(), calibration(k));
    }
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);

    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    nlohmann::json document;
    ASSERT_NO_THROW(document = nlohmann::json::parse(text.str())) << "round " << round;
    const auto k = document.at("calibration").at("samples").get<std::uint64_t>();
    // the previous content or one written since: a save is all or nothing
    ASSERT_GE(k, last_seen) << "round " << round;
    EXPECT_NEAR(document["calibration"]["scale"][0].get<double>(), 1.0 + 1e-6 * static_cast<double>(k), 1e-12);
    EXPECT_EQ(load_state_file(path, device(), 1.0).outcome, LoadedState::Outcome::loaded);
    last_seen = k;
  }
  // temporary files of killed saves may remain beside it, never under the state's name, and
  // the daemon's start-up clears them
  remove_interrupted_saves(dir.file(""));
  EXPECT_EQ(dir.entry_count(), 1u);
}

}  // namespace
}  // namespace imucal::daemon
