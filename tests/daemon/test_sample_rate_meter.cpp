// The rate of a stream by its samples' own clock (transport/sample_rate_meter.hpp): bursts
// measure the rate the device samples at, silence measures 0, a restart does not span the gap.
#include <gtest/gtest.h>

#include "transport/sample_rate_meter.hpp"

namespace imucal::transport {
namespace {

constexpr std::int64_t kPeriod_ns = 5'000'000;  // 200 Hz

TEST(sample_rate_meter, first_window_counts_intervals_then_windows_join_up) {
  SampleRateMeter m;
  for (int i = 0; i < 201; ++i) m.add(i * kPeriod_ns);  // 200 intervals over 1 s
  EXPECT_DOUBLE_EQ(m.take_rate_hz(), 200.0);
  // a burst of 20 samples arriving at once still spans 20 periods of device time
  for (int i = 201; i < 221; ++i) m.add(i * kPeriod_ns);
  EXPECT_DOUBLE_EQ(m.take_rate_hz(), 200.0);
  EXPECT_EQ(m.total(), 221u);
}

TEST(sample_rate_meter, silence_is_zero_and_a_restart_measures_afresh) {
  SampleRateMeter m;
  EXPECT_EQ(m.take_rate_hz(), 0.0);
  m.add(0);
  EXPECT_EQ(m.take_rate_hz(), 0.0);  // one sample: no interval yet
  EXPECT_EQ(m.take_rate_hz(), 0.0);  // nothing came
  m.restart();
  const std::int64_t later = 1'000'000'000'000;
  for (int i = 0; i < 11; ++i) m.add(later + i * 10 * kPeriod_ns);  // 20 Hz, long after
  EXPECT_DOUBLE_EQ(m.take_rate_hz(), 20.0);
}

TEST(sample_rate_meter, a_clock_that_goes_back_gives_zero_once) {
  SampleRateMeter m;
  for (int i = 0; i < 11; ++i) m.add(1'000'000'000 + i * kPeriod_ns);
  EXPECT_GT(m.take_rate_hz(), 0.0);
  for (int i = 0; i < 11; ++i) m.add(i * kPeriod_ns);  // the device restarted its clock
  EXPECT_EQ(m.take_rate_hz(), 0.0);
  for (int i = 11; i < 21; ++i) m.add(i * kPeriod_ns);
  EXPECT_DOUBLE_EQ(m.take_rate_hz(), 200.0);
}

}  // namespace
}  // namespace imucal::transport
