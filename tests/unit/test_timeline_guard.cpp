// The timeline guard (pipeline/timeline_guard.hpp): a device clock that jumps, against a
// stream of gyro samples at 200 Hz.
#include <gtest/gtest.h>

#include <vector>

#include "pipeline/device_pipeline.hpp"
#include "pipeline/timeline_guard.hpp"
#include "sim/imu_simulator.hpp"

using imucal::ImuSample;
using imucal::TimelineGuard;

namespace {

constexpr std::int64_t kPeriod_ns = 5'000'000;

ImuSample gyro_at(std::int64_t t_ns) {
  ImuSample s;
  s.time_ns = t_ns;
  s.gyro_radps = {0.1, 0.0, 0.0};
  s.present = ImuSample::kGyro;
  return s;
}

// the times passed on, in order
std::vector<std::int64_t> feed_all(TimelineGuard& guard, const std::vector<std::int64_t>& times_ns) {
  std::vector<std::int64_t> out;
  for (std::int64_t t : times_ns)
    for (const ImuSample& s : guard.feed(gyro_at(t))) out.push_back(s.time_ns);
  guard.finish();
  return out;
}

}  // namespace

TEST(timeline_guard, one_time_far_ahead_is_dropped_and_the_stream_goes_on) {
  // GIVEN 200 samples, the 100th stamped 1e6 s ahead
  std::vector<std::int64_t> in;
  for (int k = 0; k < 200; ++k) in.push_back(k == 100 ? 1'000'000'000'000'000LL : k * kPeriod_ns);
  TimelineGuard guard;
  const auto out = feed_all(guard, in);
  // THEN every other sample passes, unchanged, and the one is counted
  ASSERT_EQ(out.size(), 199u);
  EXPECT_EQ(out[100], 101 * kPeriod_ns);
  EXPECT_EQ(guard.counters().time_outliers, 1u);
  EXPECT_EQ(guard.counters().clock_restarts, 0u);
}

TEST(timeline_guard, a_clock_restart_is_re_anchored_after_the_last_time) {
  // GIVEN 100 samples from t = 50 s, then the clock starts again at 0
  std::vector<std::int64_t> in;
  for (int k = 0; k < 100; ++k) in.push_back(50'000'000'000LL + k * kPeriod_ns);
  for (int k = 0; k < 100; ++k) in.push_back(k * kPeriod_ns);
  TimelineGuard guard;
  const auto out = feed_all(guard, in);
  // THEN none is lost, the times never go back, and the new ones continue 1 s after the old
  ASSERT_EQ(out.size(), 200u);
  for (std::size_t k = 1; k < out.size(); ++k) EXPECT_GT(out[k], out[k - 1]) << k;
  EXPECT_EQ(out[100], out[99] + static_cast<std::int64_t>(TimelineGuard::kJump_s * 1e9));
  EXPECT_EQ(out[199] - out[100], 99 * kPeriod_ns);
  EXPECT_EQ(guard.counters().clock_restarts, 1u);
  EXPECT_EQ(guard.counters().time_outliers, 0u);
}

TEST(timeline_guard, a_pause_of_the_device_is_passed_on_as_it_is) {
  // GIVEN a stream that stops for 30 s and goes on
  std::vector<std::int64_t> in;
  for (int k = 0; k < 100; ++k) in.push_back(k * kPeriod_ns);
  for (int k = 0; k < 100; ++k) in.push_back(30'000'000'000LL + k * kPeriod_ns);
  TimelineGuard guard;
  const auto out = feed_all(guard, in);
  // THEN every sample passes with its own time (the resampler sees the gap), nothing counted
  ASSERT_EQ(out.size(), 200u);
  EXPECT_EQ(out[100], 30'000'000'000LL);
  EXPECT_EQ(guard.counters().clock_restarts, 0u);
  EXPECT_EQ(guard.counters().time_outliers, 0u);
}

TEST(timeline_guard, samples_held_at_the_end_of_input_count_as_outliers) {
  TimelineGuard guard;
  const auto out = feed_all(guard, {0, kPeriod_ns, 2 * kPeriod_ns, 900'000'000'000LL, 900'005'000'000LL});
  EXPECT_EQ(out.size(), 3u);
  EXPECT_EQ(guard.counters().time_outliers, 2u);
}

// GIVEN the simulated paper experiment whose clock restarts at 0 half-way (an autopilot that
// rebooted), WHEN the pipeline calibrates it, THEN the samples after the restart are not
// thrown away as out of order: nearly all of them make ticks, and the restart is counted.
TEST(timeline_guard, the_pipeline_calibrates_on_through_a_clock_restart) {
  imucal::sim::SimConfig config;
  config.scenario = imucal::sim::Scenario::paper;
  imucal::sim::ImuSimulator simulator(config);
  imucal::DevicePipeline pipeline(imucal::filter::FilterOptions{}, 200.0);
  std::vector<ImuSample> samples;
  ImuSample s;
  while (simulator.next(s)) samples.push_back(s);
  const std::int64_t restart_ns = samples[samples.size() / 2].time_ns;
  for (std::size_t k = samples.size() / 2; k < samples.size(); ++k) samples[k].time_ns -= restart_ns;
  for (const ImuSample& sample : samples) pipeline.push(sample);
  pipeline.finish();
  EXPECT_EQ(pipeline.timeline_counters().clock_restarts, 1u);
  EXPECT_EQ(pipeline.resampler_counters().non_monotonic, 0u);
  EXPECT_EQ(pipeline.resampler_counters().samples, samples.size());
}
