// GIVEN a serial device behind a pty WHEN it is unplugged and re-plugged 100 times THEN the
// reader comes back every time within 1 s (it retries after 250 ms) and the process holds as
// many descriptors and threads afterwards as before the first cycle.
#include <dirent.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>

#include "core/asio.hpp"
#include "protocol/witmotion_encoder.hpp"
#include "transport/reader.hpp"
#include "support/device_configs.hpp"
#include "support/run_io_until.hpp"
#include "support/temp_dir.hpp"

namespace imucal::transport {
namespace {

std::size_t entries(const char* dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

using test_support::run_io_until;

TEST(Reliability, HundredUnplugReplugCycles) {
  test_support::TempDir dir;
  const std::string link = dir.file("tty");
  const transport::DeviceConfig device = test_support::serial_witmotion_device(link);
  asio::io_context io;
  SampleRing ring(4096);
  auto reader = make_reader(io, device, ring);

  std::vector<std::uint8_t> frames;
  ImuSample sample;
  sample.present = ImuSample::kGyro;
  sample.gyro_radps = {0.1, 0.2, 0.3};
  protocol::WitmotionEncoder().encode(sample, frames);

  const auto plug = [&](int& master) {
    int slave = -1;
    char name[256];
    ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
    ::close(slave);
    std::filesystem::create_symlink(name, link);
  };

  int master = -1;
  plug(master);
  reader->start();
  ASSERT_EQ(reader->state(), ReaderState::connected);
  std::size_t fds_before = 0, threads_before = 0;
  double worst_recovery_s = 0.0;
  constexpr int kCycles = 100;
  for (int cycle = 0; cycle < kCycles; ++cycle) {
    // the device delivers a frame, so the reader is really reading
    ASSERT_EQ(::write(master, frames.data(), frames.size()), static_cast<ssize_t>(frames.size()));
    std::size_t got = 0;
    ASSERT_TRUE(run_io_until(io, [&] { return (got += ring.drain([](const ImuSample&) {})) >= 1; },
                          std::chrono::seconds(10)));
    // unplug
    std::filesystem::remove(link);
    ::close(master);
    ASSERT_TRUE(run_io_until(io, [&] { return reader->state() == ReaderState::waiting; },
                          std::chrono::seconds(10)));
    if (cycle == 0) {  // the baseline: device unplugged, reader waiting
      fds_before = entries("/proc/self/fd");
      threads_before = entries("/proc/self/task");
    }
    // re-plug and time the recovery
    const auto plugged = std::chrono::steady_clock::now();
    plug(master);
    ASSERT_TRUE(run_io_until(io, [&] { return reader->state() == ReaderState::connected; },
                          std::chrono::seconds(10)));
    worst_recovery_s = std::max(
        worst_recovery_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - plugged).count());
  }
  EXPECT_EQ(reader->reconnects(), static_cast<std::uint64_t>(kCycles));
  // the first retry comes 250 ms after the loss, so a recovery takes at most that plus one read
  EXPECT_LE(worst_recovery_s, 1.0);
  std::printf("worst recovery over %d cycles: %.3f s\n", kCycles, worst_recovery_s);
  ::close(master);
  std::filesystem::remove(link);
  ASSERT_TRUE(run_io_until(io, [&] { return reader->state() == ReaderState::waiting; },
                        std::chrono::seconds(10)));
  // in the same phase as the baseline: nothing leaked over the cycles
  EXPECT_EQ(entries("/proc/self/fd"), fds_before);
  EXPECT_EQ(entries("/proc/self/task"), threads_before);
  reader->stop();
}

}  // namespace
}  // namespace imucal::transport
