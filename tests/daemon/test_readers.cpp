// GIVEN a device behind each transport (a pty for serial; for hidraw and SocketCAN, records
// through a socketpair, as the kernel here has neither uhid nor vcan) WHEN its reader runs
// THEN every frame written arrives in the ring as a sample, and losing the device is a state,
// not a failure: serial comes back on its own when the node reappears.
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <thread>
#include <vector>

#include "core/asio.hpp"
#include "protocol/can_encoder.hpp"
#include "protocol/hid_encoder.hpp"
#include "protocol/witmotion_encoder.hpp"
#include "transport/reader.hpp"
#include "transport/wake_grid.hpp"
#include "core/units.hpp"
#include "support/device_configs.hpp"
#include "support/run_io_until.hpp"
#include "support/temp_dir.hpp"

namespace imucal::transport {
namespace {

using test_support::run_io_until;

std::vector<ImuSample> drain(SampleRing& ring) {
  std::vector<ImuSample> out;
  ring.drain([&](const ImuSample& s) { out.push_back(s); });
  return out;
}

ImuSample sample(int k) {
  ImuSample s;
  s.time_ns = k * 5'000'000LL;
  s.gyro_radps = {0.1 + 0.001 * k, -0.2, 0.3};
  s.accel_mps2 = {0.5, -0.25, 9.81};
  s.present = ImuSample::kGyro | ImuSample::kAccel;
  return s;
}

void write_all(int fd, const void* data, std::size_t n) {
  ASSERT_EQ(::write(fd, data, n), static_cast<ssize_t>(n));
}

// A device whose records come through `fd`: a socketpair's end standing in for the kernel's.
transport::DeviceConfig descriptor_device(const char* name, transport::Transport transport, int fd,
                                       const char* protocol, const char* layout) {
  transport::DeviceConfig device;
  device.name = name;
  device.transport = transport;
  device.fd = fd;
  device.protocol = protocol;
  device.layout = layout;
  return device;
}

// Runs `io` until at least `count` samples came through `ring` (or run_io_until gives up).
std::vector<ImuSample> collect(asio::io_context& io, SampleRing& ring, std::size_t count) {
  std::vector<ImuSample> got;
  run_io_until(io, [&] {
    for (const auto& s : drain(ring)) got.push_back(s);
    return got.size() >= count;
  });
  return got;
}

TEST(SocketCanReader, RecordsThroughADescriptorBecomeSamples) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
  const transport::DeviceConfig device =
      descriptor_device("car", transport::Transport::socketcan, sv[0], "can", "bosch-mm7");
  asio::io_context io;
  SampleRing ring(1024);
  auto reader = make_reader(io, device, ring);
  reader->start();
  ASSERT_EQ(reader->state(), ReaderState::connected);

  const protocol::CanEncoder encoder(protocol::CanLayout::load("bosch-mm7"));
  constexpr int kSamples = 50;
  for (int k = 0; k < kSamples; ++k) {
    std::vector<protocol::CanFdFrame> frames;
    encoder.encode(sample(k), static_cast<std::uint32_t>(k % 16), frames);
    for (const auto& f : frames) {
      protocol::CanFrame classic;  // what a classic CAN_RAW socket delivers: 16 bytes
      classic.can_id = f.can_id;
      classic.len = f.len;
      std::copy(f.data, f.data + 8, classic.data);
      write_all(sv[1], &classic, sizeof classic);
    }
  }
  const std::vector<ImuSample> got = collect(io, ring, kSamples);
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kSamples));
  // quantisation of the MM7.10: 0.005 deg/s per count on rates, 0.000127465 g on accels
  const double rate_step = units::deg_to_rad(0.005), accel_step = 0.000127465 * units::kStandardGravity_mps2;
  for (int k = 0; k < kSamples; ++k)
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(got[k].gyro_radps[i], sample(k).gyro_radps[i], rate_step);
      EXPECT_NEAR(got[k].accel_mps2[i], sample(k).accel_mps2[i], accel_step);
    }
  EXPECT_EQ(reader->decoder_counters().frames, 3u * kSamples);

  // the far end goes away: an inherited descriptor cannot be reopened
  ::close(sv[1]);
  ASSERT_TRUE(run_io_until(io, [&] { return reader->state() != ReaderState::connected; }));
  EXPECT_EQ(reader->state(), ReaderState::error);
  reader->stop();
}

TEST(HidrawReader, OneReportPerReadBecomesOneSample) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
  const transport::DeviceConfig device =
      descriptor_device("pad", transport::Transport::hidraw, sv[0], "hid", "dualsense");
  asio::io_context io;
  SampleRing ring(1024);
  auto reader = make_reader(io, device, ring);
  reader->start();
  ASSERT_EQ(reader->state(), ReaderState::connected);
  // a socket has no HID feature reports: the reader carries on with the nominal scales
  EXPECT_EQ(reader->details().value("calibration_report", true), false);

  const protocol::HidEncoder encoder(protocol::HidLayout::load("dualsense"));
  constexpr int kReports = 40;
  for (int k = 0; k < kReports; ++k) {
    const auto report = encoder.encode(sample(k), sample(k).time_ns);
    write_all(sv[1], report.data(), report.size());
  }
  const std::vector<ImuSample> got = collect(io, ring, kReports);
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kReports));
  EXPECT_EQ(reader->decoder_counters().malformed, 0u);
  for (int k = 0; k < kReports; ++k) EXPECT_NEAR(got[k].gyro_radps[0], sample(k).gyro_radps[0], 2e-3);
  ::close(sv[1]);
  reader->stop();
}

struct Pty {
  int master = -1;
  std::string slave;
  Pty() {
    int slave_fd = -1;
    char name[256];
    if (::openpty(&master, &slave_fd, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty");
    slave = name;
    ::close(slave_fd);
  }
  void close() {
    if (master >= 0) ::close(master);
    master = -1;
  }
  ~Pty() { close(); }
};

std::vector<std::uint8_t> witmotion_bytes(int first, int count) {
  const protocol::WitmotionEncoder encoder;
  std::vector<std::uint8_t> bytes;
  for (int k = first; k < first + count; ++k) encoder.encode(sample(k), bytes);
  return bytes;
}

TEST(SerialReader, PtyUnplugAndReplugResumes) {
  test_support::TempDir dir;
  const std::string link = dir.file("imu-tty");
  auto pty = std::make_unique<Pty>();
  std::filesystem::create_symlink(pty->slave, link);

  const transport::DeviceConfig device = test_support::serial_witmotion_device(link);
  asio::io_context io;
  SampleRing ring(4096);
  auto reader = make_reader(io, device, ring);
  reader->start();
  ASSERT_EQ(reader->state(), ReaderState::connected) << reader->last_error();

  // WitMotion sends accel and gyro in separate frames: one sample per frame
  const auto first = witmotion_bytes(0, 100);
  write_all(pty->master, first.data(), first.size());
  std::size_t received = 0;
  ASSERT_TRUE(run_io_until(io, [&] { return (received += drain(ring).size()) >= 200; }));
  EXPECT_EQ(received, 200u);

  // unplug: the node disappears and the master closes
  std::filesystem::remove(link);
  pty->close();
  ASSERT_TRUE(run_io_until(io, [&] { return reader->state() == ReaderState::waiting; }));

  // replug on a new pty behind the same name
  pty = std::make_unique<Pty>();
  std::filesystem::create_symlink(pty->slave, link);
  ASSERT_TRUE(run_io_until(io, [&] { return reader->state() == ReaderState::connected; }));
  EXPECT_EQ(reader->reconnects(), 1u);
  const auto second = witmotion_bytes(100, 50);
  write_all(pty->master, second.data(), second.size());
  received = 0;
  ASSERT_TRUE(run_io_until(io, [&] { return (received += drain(ring).size()) >= 100; }));
  EXPECT_EQ(received, 100u);
  EXPECT_EQ(reader->decoder_counters().checksum_errors, 0u);
  reader->stop();
}

TEST(SerialReader, FramesGatheredOverOneGridPeriodKeepTheirOwnArrivalTimes) {
  // GIVEN a WitMotion device stamped by arrival that writes one sample (two frames) every 5 ms,
  // read on a 50 ms wake grid, so that each read gathers about ten samples
  set_wake_grid_period(std::chrono::milliseconds(50));
  Pty pty;
  const transport::DeviceConfig device = test_support::serial_witmotion_device(pty.slave);
  asio::io_context io;
  SampleRing ring(4096);
  auto reader = make_reader(io, device, ring);
  reader->start();
  ASSERT_EQ(reader->state(), ReaderState::connected) << reader->last_error();
  constexpr int kSamples = 60;
  std::vector<std::int64_t> written_ns(kSamples);
  std::thread device_thread([&] {
    for (int k = 0; k < kSamples; ++k) {
      written_ns[k] = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now().time_since_epoch())
                          .count();
      const auto bytes = witmotion_bytes(k, 1);
      write_all(pty.master, bytes.data(), bytes.size());
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });

  // WHEN all of them are read
  const std::vector<ImuSample> got = collect(io, ring, 2 * kSamples);
  device_thread.join();
  reader->stop();
  set_wake_grid_period(kWakeGridPeriod);

  // THEN every frame has a time of its own, in order (not groups with their read's time), and
  // none is earlier than the longest spread (two read periods) before its sample was written
  ASSERT_EQ(got.size(), 2u * kSamples);
  const std::int64_t spread_ns = 2 * 50'000'000;
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(got[i].time_ns, got[i - 1].time_ns) << "frame " << i;
    }
    EXPECT_GE(got[i].time_ns, written_ns[i / 2] - spread_ns) << "frame " << i;
  }
}

TEST(SerialReader, MissingDeviceWaitsWithAReason) {
  const transport::DeviceConfig device = test_support::serial_witmotion_device("/nonexistent/tty");
  asio::io_context io;
  SampleRing ring(64);
  auto reader = make_reader(io, device, ring);
  reader->start();
  EXPECT_EQ(reader->state(), ReaderState::waiting);
  EXPECT_NE(reader->last_error().find("/nonexistent/tty"), std::string::npos) << reader->last_error();
  reader->stop();
}

}  // namespace
}  // namespace imucal::transport
