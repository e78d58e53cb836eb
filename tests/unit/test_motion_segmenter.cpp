// MotionSegmenter: ticks into blocks, a block static only between two static candidates
// (docs/robust_filter.md §6).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "filter/motion_segmenter.hpp"

using namespace imucal::filter;

namespace {

constexpr double kSegmenterTick_s = 0.005;

// fills the current block with ticks until it is full; returns how many it took
int fill_block(MotionSegmenter& segmenter, double rate_radps) {
  int ticks = 0;
  while (!segmenter.current().full()) {
    segmenter.current().add_gyro(GyroTick{Eigen::Vector3d(rate_radps, 0.0, 0.0), kSegmenterTick_s});
    ++ticks;
  }
  return ticks;
}

struct Committed {
  double first_rate_radps;
  int ticks;
  bool is_static;
};

// closes one block per entry of `candidates` ('C' candidate, 'M' not); each block's ticks
// carry its index as their rate, so the commits say which block they are
std::vector<Committed> run(MotionSegmenter& segmenter, const std::string& candidates) {
  std::vector<Committed> out;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    fill_block(segmenter, static_cast<double>(k));
    segmenter.close(candidates[k] == 'C', [&](MotionBlock& block, bool is_static) {
      out.push_back({block.ticks[0].gyro_radps.x(), block.tick_count, is_static});
    });
  }
  return out;
}

}  // namespace

TEST(motion_segmenter, a_block_fills_for_its_duration_or_its_tick_capacity) {
  // GIVEN 200 Hz ticks
  MotionSegmenter segmenter;
  // WHEN a block is filled
  const int ticks = fill_block(segmenter, 0.0);
  // THEN it holds 50 ms of them (10 ticks, give or take one for rounding of the sum)
  EXPECT_NEAR(ticks, robust::kBlockDuration_s / kSegmenterTick_s, 1.0);
  EXPECT_GE(segmenter.current().stats.duration_s, robust::kBlockDuration_s);
  // AND a block of very short ticks closes at its capacity instead
  MotionSegmenter short_ticks;
  int count = 0;
  while (!short_ticks.current().full()) {
    short_ticks.current().add_gyro(GyroTick{Eigen::Vector3d::Zero(), 1e-5});
    ++count;
  }
  EXPECT_EQ(count, robust::kMaxBlockTicks);
}

TEST(motion_segmenter, commits_each_block_one_late_static_only_between_two_candidates) {
  // GIVEN blocks 0..8 classified C C C M C C C C M
  MotionSegmenter segmenter;
  const std::vector<Committed> commits = run(segmenter, "CCCMCCCCM");
  // THEN blocks 0..7 are committed in order (8 waits for its successor), with their ticks
  ASSERT_EQ(commits.size(), 8u);
  for (std::size_t k = 0; k < commits.size(); ++k) {
    EXPECT_EQ(commits[k].first_rate_radps, static_cast<double>(k));
    EXPECT_GT(commits[k].ticks, 0);
  }
  // AND a block is static only when it and both its neighbours are candidates: block 0 has no
  // predecessor, 2 and 4 border the moving block 3, 7 borders block 8
  const std::vector<bool> expected{false, true, false, false, false, true, true, false};
  for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_EQ(commits[k].is_static, expected[k]) << "block " << k;
}

TEST(motion_segmenter, a_restart_drops_the_blocks_not_yet_committed) {
  // GIVEN three candidates, of which block 1 awaits its class and block 2 is open
  MotionSegmenter segmenter;
  run(segmenter, "CC");
  fill_block(segmenter, 2.0);
  // WHEN the stream restarts (a gap), and three more candidates follow
  segmenter.restart();
  std::vector<Committed> after;
  for (int k = 0; k < 3; ++k) {
    fill_block(segmenter, 10.0 + k);
    segmenter.close(true, [&](MotionBlock& block, bool is_static) {
      after.push_back({block.ticks[0].gyro_radps.x(), block.tick_count, is_static});
    });
  }
  // THEN nothing of the old stream is committed, and the new one starts without a predecessor
  ASSERT_EQ(after.size(), 2u);
  EXPECT_EQ(after[0].first_rate_radps, 10.0);
  EXPECT_FALSE(after[0].is_static);
  EXPECT_TRUE(after[1].is_static);
  EXPECT_EQ(segmenter.current().tick_count, 0);
}

TEST(motion_segmenter, a_commit_that_restarts_the_stream_drops_the_block_that_confirmed_it) {
  // GIVEN two blocks, the first of which restarts the stream when committed
  MotionSegmenter segmenter;
  fill_block(segmenter, 0.0);
  segmenter.close(true, [](MotionBlock&, bool) {});
  fill_block(segmenter, 1.0);
  int commits = 0;
  segmenter.close(true, [&](MotionBlock&, bool) {
    ++commits;
    segmenter.restart();
  });
  // WHEN a third block closes
  fill_block(segmenter, 2.0);
  std::vector<Committed> after;
  segmenter.close(true, [&](MotionBlock& block, bool is_static) {
    after.push_back({block.ticks[0].gyro_radps.x(), block.tick_count, is_static});
  });
  // THEN block 1, which confirmed block 0 before the restart, is never committed
  EXPECT_EQ(commits, 1);
  EXPECT_TRUE(after.empty());
}

TEST(motion_segmenter, a_block_keeps_the_magnetic_fix_it_was_offered_with_its_tick) {
  // GIVEN a block with three ticks, the field offered at the second
  MotionBlock block;
  block.add_gyro(GyroTick{Eigen::Vector3d::Zero(), kSegmenterTick_s});
  block.add_gyro(GyroTick{Eigen::Vector3d::Zero(), kSegmenterTick_s});
  block.offer_mag_fix(Eigen::Vector3d(20.0, 0.0, -40.0), Eigen::Vector3d(0.0, 0.0, 1.0), 0.002);
  block.add_gyro(GyroTick{Eigen::Vector3d::Zero(), kSegmenterTick_s});
  // WHEN it is copied (as the segmenter does at every close)
  MotionBlock copy;
  copy.copy_used(block);
  // THEN the fix is at tick 2, with its reading, rate and age
  EXPECT_TRUE(copy.has_mag_fix);
  EXPECT_EQ(copy.mag_fix_ticks, 2);
  EXPECT_EQ(copy.tick_count, 3);
  EXPECT_TRUE(copy.mag_fix_measured_uT == Eigen::Vector3d(20.0, 0.0, -40.0));
  EXPECT_EQ(copy.mag_fix_age_s, 0.002);
  // AND clearing forgets it
  copy.clear();
  EXPECT_FALSE(copy.has_mag_fix);
  EXPECT_EQ(copy.tick_count, 0);
}
