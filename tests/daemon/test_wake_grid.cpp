// The wake grid: every timer that uses it lands on a multiple of the grid period,
// never before the time asked for and never more than one period after it.
#include <gtest/gtest.h>

#include <chrono>
#include <random>

#include "transport/wake_grid.hpp"

namespace {
using imucal::transport::kWakeGridPeriod;
using imucal::transport::wake_point_after;
using imucal::transport::wake_point_at_or_after;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
}  // namespace

TEST(wake_grid, points_are_grid_multiples_within_one_period_of_the_time_asked_for) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::int64_t> ns(0, 1'000'000'000'000'000);
  const auto period = std::chrono::duration_cast<Clock::duration>(kWakeGridPeriod);
  for (int i = 0; i < 100'000; ++i) {
    const Clock::time_point t{std::chrono::duration_cast<Clock::duration>(
        std::chrono::nanoseconds(ns(rng)))};
    const auto at_or_after = wake_point_at_or_after(t);
    const auto after = wake_point_after(t);
    ASSERT_EQ(at_or_after.time_since_epoch() % period, Clock::duration::zero());
    ASSERT_EQ(after.time_since_epoch() % period, Clock::duration::zero());
    ASSERT_GE(at_or_after, t);
    ASSERT_LT(at_or_after - t, period);
    ASSERT_GT(after, t);
    ASSERT_LE(after - t, period);
  }
}

TEST(wake_grid, a_grid_point_is_its_own_at_or_after_point_and_the_next_one_follows_it) {
  const Clock::time_point on_grid{std::chrono::duration_cast<Clock::duration>(kWakeGridPeriod * 12345)};
  EXPECT_EQ(wake_point_at_or_after(on_grid), on_grid);
  EXPECT_EQ(wake_point_after(on_grid), on_grid + kWakeGridPeriod);
  EXPECT_EQ(wake_point_at_or_after(on_grid + 1ns), on_grid + kWakeGridPeriod);
}

TEST(wake_grid, the_daemon_sets_the_period_within_its_bounds_and_the_points_follow_it) {
  using imucal::transport::kMaxWakeGridPeriod;
  using imucal::transport::set_wake_grid_period;
  using imucal::transport::wake_grid_period;
  const Clock::time_point t{std::chrono::duration_cast<Clock::duration>(123'456'789'012ns)};
  set_wake_grid_period(50ms);
  EXPECT_EQ(wake_grid_period(), std::chrono::duration_cast<Clock::duration>(50ms));
  EXPECT_EQ(wake_point_at_or_after(t).time_since_epoch() % 50ms, Clock::duration::zero());
  EXPECT_LT(wake_point_at_or_after(t) - t, 50ms);
  set_wake_grid_period(5ms);
  EXPECT_EQ(wake_point_after(t).time_since_epoch() % 5ms, Clock::duration::zero());
  EXPECT_LE(wake_point_after(t) - t, 5ms);
  // a watcher slower than the longest period, and one faster than a millisecond
  set_wake_grid_period(std::chrono::seconds(1));
  EXPECT_EQ(wake_grid_period(), std::chrono::duration_cast<Clock::duration>(kMaxWakeGridPeriod));
  set_wake_grid_period(100us);
  EXPECT_EQ(wake_grid_period(), std::chrono::duration_cast<Clock::duration>(1ms));
  set_wake_grid_period(kWakeGridPeriod);
}
