// The worker thread with its real neighbours: one producer thread per device ring (as the
// readers are), an "io" thread asking for and taking snapshots, and device hand-overs while it
// ticks. Under ThreadSanitizer (tools/sanitize.sh tsan) this is the check of the rings, the
// snapshot triple buffer, the reset hand-over and the device list.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "daemon/device_channel.hpp"
#include "daemon/worker.hpp"
#include "transport/wake_grid.hpp"

namespace {

using imucal::ImuSample;
using imucal::daemon::DeviceChannel;
using imucal::transport::DeviceConfig;
using imucal::daemon::Worker;
using namespace std::chrono_literals;

constexpr double kWorkerRateHz = 500.0;
constexpr std::int64_t kSamplePeriodNs = 5'000'000;  // a 200 Hz device
// Bounds a failing test only; nothing here measures how fast anything runs.
constexpr auto kLiveness = 60s;

std::shared_ptr<DeviceChannel> make_channel(const std::string& name, std::size_t ring_samples) {
  DeviceConfig device;
  device.name = name;
  device.ring_samples = ring_samples;
  return std::make_shared<DeviceChannel>(device, kWorkerRateHz, std::nullopt);
}

// A level device at rest with a small gyro offset.
ImuSample resting_sample(std::int64_t k) {
  ImuSample s;
  s.time_ns = k * kSamplePeriodNs;
  s.gyro_radps = {0.001, -0.002, 0.0005};
  s.accel_mps2 = {0.0, 0.0, 9.80665};
  s.present = ImuSample::kGyro | ImuSample::kAccel;
  return s;
}

}  // namespace

TEST(worker, every_sample_pushed_by_concurrent_readers_is_processed_and_published_in_order) {
  constexpr std::int64_t kSamples = 20'000;
  Worker worker(kWorkerRateHz);
  // Small rings, so producers and the worker meet at full and empty often.
  std::vector<std::shared_ptr<DeviceChannel>> channels = {make_channel("a", 64),
                                                          make_channel("b", 64)};
  for (auto& c : channels) worker.add(c);
  std::atomic<std::uint64_t> observed_wakes{0};
  worker.set_tick_observer([&](bool) { observed_wakes.fetch_add(1, std::memory_order_relaxed); });
  worker.start();

  // GIVEN one producer thread per ring (as each device's reader is its ring's only producer)
  std::vector<std::thread> producers;
  for (auto& c : channels) {
    producers.emplace_back([channel = c] {
      for (std::int64_t k = 0; k < kSamples; ++k) channel->ring().push_wait(resting_sample(k));
    });
  }

  // WHEN this thread, as the io thread does, keeps asking for snapshots and taking them
  std::vector<std::uint64_t> last_sequence(channels.size(), 0), last_samples(channels.size(), 0);
  const auto give_up = std::chrono::steady_clock::now() + kLiveness;
  bool all_seen = false;
  while (!all_seen && std::chrono::steady_clock::now() < give_up) {
    all_seen = true;
    for (std::size_t i = 0; i < channels.size(); ++i) {
      channels[i]->request_snapshot();
      if (channels[i]->take_snapshot()) {
        const auto& snapshot = channels[i]->snapshot();
        // THEN publications only move forward
        EXPECT_GT(snapshot.sequence, last_sequence[i]);
        EXPECT_GE(snapshot.samples, last_samples[i]);
        last_sequence[i] = snapshot.sequence;
        last_samples[i] = snapshot.samples;
      }
      all_seen = all_seen && last_samples[i] == static_cast<std::uint64_t>(kSamples);
    }
    std::this_thread::sleep_for(1ms);
  }
  for (auto& p : producers) p.join();
  worker.stop();

  // THEN every sample went through its device's pipeline, and the observer saw every wake-up
  EXPECT_TRUE(all_seen) << "a: " << last_samples[0] << ", b: " << last_samples[1];
  for (auto& c : channels) {
    c->take_snapshot();
    EXPECT_EQ(c->snapshot().samples, static_cast<std::uint64_t>(kSamples)) << c->device().name;
    EXPECT_EQ(c->snapshot().last_sample.time_ns, (kSamples - 1) * kSamplePeriodNs);
  }
  EXPECT_EQ(observed_wakes.load(), worker.stats().wakes);
  EXPECT_GT(worker.stats().ticks, 0u);
}

TEST(worker, following_the_wake_grid_it_serves_every_tick_waking_once_per_grid_period) {
  // GIVEN a worker at 500 Hz on a 20 ms wake grid (ten ticks per grid period), and one device
  constexpr std::int64_t kSamples = 2'000;
  imucal::transport::set_wake_grid_period(20ms);
  Worker worker(kWorkerRateHz);
  worker.follow_wake_grid();
  auto channel = make_channel("a", 4096);
  worker.add(channel);
  worker.start();

  // WHEN a producer pushes its samples and this thread waits until all were processed
  std::thread producer([&] {
    for (std::int64_t k = 0; k < kSamples; ++k) channel->ring().push_wait(resting_sample(k));
  });
  const auto give_up = std::chrono::steady_clock::now() + kLiveness;
  std::uint64_t processed = 0;
  while (processed < static_cast<std::uint64_t>(kSamples) &&
         std::chrono::steady_clock::now() < give_up) {
    channel->request_snapshot();
    if (channel->take_snapshot()) processed = channel->snapshot().samples;
    std::this_thread::sleep_for(1ms);
  }
  producer.join();
  worker.stop();
  imucal::transport::set_wake_grid_period(imucal::transport::kWakeGridPeriod);

  // THEN every sample went through, and the worker woke at most once per grid point passed
  // (wall-clock bounds on both sides: ticks count every 2 ms that ended, wake-ups one per
  // 20 ms grid point at most, however late each came)
  EXPECT_EQ(processed, static_cast<std::uint64_t>(kSamples));
  const auto stats = worker.stats();
  EXPECT_GT(stats.wakes, 0u);
  EXPECT_LE(stats.wakes, stats.ticks / 10 + 2) << stats.ticks << " ticks";
}

TEST(worker, a_removed_device_is_not_touched_once_remove_returns) {
  Worker worker(kWorkerRateHz);
  auto kept = make_channel("kept", 64);
  auto removed = make_channel("removed", 64);
  const std::size_t empty_ring = kept->ring().free_space();
  worker.add(kept);
  worker.add(removed);
  worker.start();
  for (std::int64_t k = 0; k < 10; ++k) removed->ring().push_wait(resting_sample(k));

  // WHEN the device is removed while the worker ticks
  worker.remove("removed");
  const std::size_t free_after_remove = removed->ring().free_space();
  for (std::int64_t k = 10; k < 20; ++k) ASSERT_TRUE(removed->ring().try_push(resting_sample(k)));
  // ... and the worker goes on ticking, and keeps draining the other device
  for (std::int64_t k = 0; k < 10; ++k) kept->ring().push_wait(resting_sample(k));
  const std::uint64_t ticks_at_remove = worker.stats().ticks;
  const auto give_up = std::chrono::steady_clock::now() + kLiveness;
  while (worker.stats().ticks < ticks_at_remove + 5 && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(1ms);
  worker.stop();

  // THEN what was pushed after remove() is still in its ring, and the kept device was drained
  EXPECT_EQ(removed->ring().free_space(), free_after_remove - 10);
  EXPECT_EQ(kept->ring().free_space(), empty_ring);
  kept->take_snapshot();
  EXPECT_EQ(kept->snapshot().samples, 10u);
}

TEST(worker, a_reset_requested_from_another_thread_restarts_the_estimate_at_a_tick) {
  Worker worker(kWorkerRateHz);
  auto channel = make_channel("a", 256);
  worker.add(channel);
  worker.start();
  std::thread producer([&] {
    for (std::int64_t k = 0; k < 4000; ++k) channel->ring().push_wait(resting_sample(k));
  });
  // WHEN resets arrive while samples flow
  auto prior = channel->initial_prior();
  for (int r = 0; r < 50; ++r) {
    channel->request_reset(prior);
    std::this_thread::sleep_for(1ms);
  }
  producer.join();
  worker.stop();
  // THEN nothing was lost or torn: every sample was taken, and the device kept its identity
  channel->take_snapshot();
  EXPECT_EQ(channel->snapshot().samples, 4000u);
  EXPECT_EQ(channel->snapshot().calibration.device, "a");
}

// A sensor that repeats one value bit for bit is stuck: the snapshot says so, for `status`.
TEST(worker, a_stuck_sensor_is_named_in_the_snapshot) {
  Worker worker(kWorkerRateHz);
  auto stuck = make_channel("stuck", 256);
  auto live = make_channel("live", 256);
  worker.add(stuck);
  worker.add(live);
  worker.start();
  for (std::int64_t k = 0; k < 400; ++k) {
    stuck->ring().push_wait(resting_sample(k));
    ImuSample s = resting_sample(k);
    s.gyro_radps[0] += 1e-4 * static_cast<double>(k % 7);  // noise, as a working sensor has
    s.accel_mps2[2] += 1e-3 * static_cast<double>(k % 5);
    live->ring().push_wait(s);
  }
  const auto deadline = std::chrono::steady_clock::now() + kLiveness;
  std::uint64_t seen = 0;
  while (seen < 400 && std::chrono::steady_clock::now() < deadline) {
    stuck->request_snapshot();
    if (stuck->take_snapshot()) seen = stuck->snapshot().samples;
    std::this_thread::sleep_for(1ms);
  }
  worker.stop();
  stuck->take_snapshot();
  live->take_snapshot();
  ASSERT_TRUE(stuck->snapshot().problem.has_value());
  EXPECT_EQ(stuck->snapshot().problem->code, "gyro_stuck");
  EXPECT_FALSE(live->snapshot().problem.has_value()) << live->snapshot().problem->message;
}
