#include <gtest/gtest.h>

#include <vector>

#include "pipeline/resampler.hpp"

using imucal::ImuSample;
using imucal::Resampler;
using imucal::Tick;

namespace {

ImuSample gyro_sample(std::int64_t t_ns, double wx) {
  ImuSample s;
  s.time_ns = t_ns;
  s.gyro_radps = {wx, 0.0, 0.0};
  s.present = ImuSample::kGyro;
  return s;
}

std::vector<Tick> run(Resampler& r, const std::vector<ImuSample>& samples) {
  std::vector<Tick> ticks;
  for (const auto& s : samples)
    if (auto t = r.push(s)) ticks.push_back(*t);
  if (auto t = r.flush()) ticks.push_back(*t);
  return ticks;
}

// One magnetometer sample with a corrupt time far ahead must not move the grid: the gyro after
// it still makes its ticks, and the magnetometer's next samples are not held back.
TEST(resampler, a_sample_without_gyro_far_ahead_of_the_gyro_is_out_of_order) {
  Resampler r(200.0, 0.1);
  std::vector<ImuSample> in;
  for (int k = 0; k < 400; ++k) {
    in.push_back(gyro_sample(k * 5'000'000LL, 1.0));
    if (k == 100 || k == 200) {
      ImuSample mag;
      mag.time_ns = k == 100 ? k * 5'000'000LL + 5'000'000'000LL : k * 5'000'000LL;
      mag.mag_uT = {20.0, 0.0, 40.0};
      mag.present = ImuSample::kMag;
      in.push_back(mag);
    }
  }
  const auto ticks = run(r, in);
  EXPECT_EQ(r.counters().non_monotonic, 1u);
  EXPECT_EQ(ticks.size(), 399u);
  EXPECT_TRUE(ticks.back().has_mag);
}

// Times near the ends of int64 (a corrupt log) are gaps, not arithmetic overflow.
TEST(resampler, times_at_the_ends_of_int64_do_not_overflow) {
  Resampler r(200.0, 0.1);
  std::vector<ImuSample> in = {gyro_sample(INT64_MIN + 10, 1.0), gyro_sample(0, 1.0),
                               gyro_sample(5'000'000, 1.0), gyro_sample(INT64_MAX - 10, 1.0),
                               gyro_sample(INT64_MAX, 1.0)};
  run(r, in);
  EXPECT_EQ(r.counters().gaps, 2u);
}

}  // namespace

TEST(resampler, one_kilohertz_gyro_is_averaged_over_each_200_hz_tick) {
  // GIVEN a 1 kHz gyro whose rate is the sample index
  Resampler r(200.0);
  std::vector<ImuSample> in;
  for (int k = 0; k < 1000; ++k) in.push_back(gyro_sample(k * 1'000'000LL, k));
  // WHEN resampled onto 200 Hz
  const auto ticks = run(r, in);
  // THEN each full tick holds five samples, covers 5 ms and carries their mean
  ASSERT_GT(ticks.size(), 190u);
  for (std::size_t i = 1; i + 1 < ticks.size(); ++i) {
    EXPECT_NEAR(ticks[i].dt_s, 0.005, 1e-12);
    const double last = ticks[i].time_s * 1000.0;  // index of the tick's last sample
    EXPECT_NEAR(ticks[i].gyro_radps.x(), last - 2.0, 1e-9);
  }
  // and the integral of the rate is kept exactly
  double integral = 0.0, duration = 0.0;
  for (const auto& t : ticks) {
    integral += t.gyro_radps.x() * t.dt_s;
    duration += t.dt_s;
  }
  double expected = 0.0;
  for (int k = 0; k < 1000; ++k) expected += k * 0.001;
  EXPECT_NEAR(integral, expected, 1e-9);
  EXPECT_NEAR(duration, 0.999, 1e-9);  // the first sample only starts the clock
  EXPECT_EQ(r.counters().gaps, 0u);
}

TEST(resampler, slower_input_gives_fewer_ticks_not_gaps) {
  Resampler r(200.0);
  std::vector<ImuSample> in;
  for (int k = 0; k < 100; ++k) in.push_back(gyro_sample(k * 10'000'000LL, 1.0));  // 100 Hz
  const auto ticks = run(r, in);
  EXPECT_EQ(ticks.size(), 99u);  // the first sample only starts the clock
  EXPECT_EQ(r.counters().gaps, 0u);
  for (std::size_t i = 1; i < ticks.size(); ++i) EXPECT_NEAR(ticks[i].dt_s, 0.01, 1e-12);
}

TEST(resampler, gaps_and_backwards_time_are_counted_not_filled) {
  Resampler r(200.0, 0.1);
  std::vector<ImuSample> in;
  for (int k = 0; k < 10; ++k) in.push_back(gyro_sample(k * 5'000'000LL, 1.0));
  in.push_back(gyro_sample(3 * 5'000'000LL, 9.0));           // goes backwards
  for (int k = 0; k < 10; ++k) in.push_back(gyro_sample(2'000'000'000LL + k * 5'000'000LL, 1.0));
  const auto ticks = run(r, in);
  EXPECT_EQ(r.counters().non_monotonic, 1u);
  EXPECT_EQ(r.counters().gaps, 1u);
  int flagged = 0;
  double covered = 0.0;
  for (const auto& t : ticks) {
    flagged += t.gap_before ? 1 : 0;
    covered += t.dt_s;
    EXPECT_NE(t.gyro_radps.x(), 9.0);
  }
  EXPECT_EQ(flagged, 1);
  // nothing invented: the 2 s silence is not bridged, and the samples that open each stretch
  // (whose interval is unknown) only start the clock: 18 intervals of 5 ms
  EXPECT_NEAR(covered, 18 * 0.005, 1e-9);
}

TEST(resampler, accel_and_mag_are_latest_with_age_and_freshness) {
  Resampler r(200.0);
  std::vector<ImuSample> in;
  for (int k = 0; k < 40; ++k) {
    auto s = gyro_sample(k * 5'000'000LL, 0.0);
    s.present |= ImuSample::kAccel;
    s.accel_mps2 = {0.0, 0.0, 9.8};
    if (k % 4 == 0) {
      s.present |= ImuSample::kMag;
      s.mag_uT = {static_cast<double>(k), 0.0, 0.0};
    }
    in.push_back(s);
  }
  const auto ticks = run(r, in);
  int fresh = 0;
  for (const auto& t : ticks) {
    EXPECT_TRUE(t.accel_fresh);
    if (t.mag_fresh) {
      ++fresh;
      EXPECT_NEAR(t.mag_age_s, 0.0, 1e-12);
    } else if (t.has_mag) {
      EXPECT_GT(t.mag_age_s, 0.0);
    }
  }
  EXPECT_EQ(fresh, 9);  // the first sample opens no tick
}

// A log may write a magnetometer sample taken a few ms before the gyro sample it follows: it is
// the magnetometer's latest value, not time going backwards. A magnetometer sample older than
// the previous magnetometer sample is.
TEST(resampler, sensors_sampled_at_their_own_instants_may_interleave) {
  Resampler r(200.0, 0.1);
  std::vector<ImuSample> in;
  for (int k = 1; k <= 20; ++k) {
    in.push_back(gyro_sample(k * 5'000'000LL, 1.0));
    ImuSample mag;
    mag.time_ns = k * 5'000'000LL - 3'000'000LL;
    mag.mag_uT = {20.0 + k, 0.0, 40.0};
    mag.present = ImuSample::kMag;
    in.push_back(mag);
  }
  ImuSample stale;
  stale.time_ns = 10'000'000LL;
  stale.mag_uT = {-99.0, 0.0, 0.0};
  stale.present = ImuSample::kMag;
  in.push_back(stale);
  const auto ticks = run(r, in);
  EXPECT_EQ(r.counters().non_monotonic, 1u);
  ASSERT_FALSE(ticks.empty());
  const Tick& last = ticks.back();
  ASSERT_TRUE(last.has_mag);
  EXPECT_EQ(last.mag_uT.x(), 40.0);  // the newest, not the stale one
  EXPECT_NEAR(last.mag_age_s, 0.003, 1e-9);
}
