// Ticks gathered into 50 ms blocks, each classified as static or moving (docs/robust_filter.md
// §6): a block is static when it and both its neighbours are static candidates, so a block is
// committed one block late, once the next one has confirmed its class. Whether a block is a
// candidate is the caller's decision (QuasiStaticDetector with the current calibration). The
// blocks keep their gyro ticks, for the stretches they extend, and the one magnetic reading a
// moving block may offer as a fix. Fixed storage; nothing allocates. Not thread-safe.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>

#include "filter/attitude_track.hpp"
#include "filter/robust_constants.hpp"
#include "reference/quasi_static_detector.hpp"

namespace imucal::filter {

struct MotionBlock {
  reference::BlockStatistics stats;
  std::array<GyroTick, robust::kMaxBlockTicks> ticks;
  int tick_count = 0;
  int mag_fix_ticks = 0;  // ticks up to and including the magnetic fix's tick
  // the fix's field as measured, the rate then and the sample's age at the tick's end: the
  // field is rotated to the tick's end only if the fix is used (later ticks may replace it)
  Eigen::Vector3d mag_fix_measured_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d mag_fix_rate_radps = Eigen::Vector3d::Zero();
  double mag_fix_age_s = 0.0;
  bool has_mag_fix = false;
  bool candidate = false;
  double temperature_degC = 0.0;  // the sensor's, at the block's latest tick that reported it

  void add_gyro(const GyroTick& tick) {
    ticks[tick_count++] = tick;
    stats.gyro.add(tick.gyro_radps);
    stats.duration_s += tick.dt_s;
  }
  // the latest magnetic reading is the block's fix, at the tick just added
  void offer_mag_fix(const Eigen::Vector3d& measured_uT, const Eigen::Vector3d& rate_radps,
                     double age_s) {
    mag_fix_ticks = tick_count;
    mag_fix_measured_uT = measured_uT;
    mag_fix_rate_radps = rate_radps;
    mag_fix_age_s = age_s;
    has_mag_fix = true;
  }
  bool full() const {
    return (stats.duration_s >= robust::kBlockDuration_s && tick_count >= robust::kMinBlockTicks) ||
           tick_count == robust::kMaxBlockTicks;
  }
  void clear() {
    stats = reference::BlockStatistics{};
    tick_count = 0;
    mag_fix_ticks = 0;
    has_mag_fix = false;
    candidate = false;
    temperature_degC = 0.0;
  }
  // A copy that leaves out the unused tail of the tick array (blocks are copied at every
  // close, and most hold 10 of the 64 ticks).
  void copy_used(const MotionBlock& from) {
    std::copy_n(from.ticks.begin(), from.tick_count, ticks.begin());
    stats = from.stats;
    tick_count = from.tick_count;
    mag_fix_ticks = from.mag_fix_ticks;
    mag_fix_measured_uT = from.mag_fix_measured_uT;
    mag_fix_rate_radps = from.mag_fix_rate_radps;
    mag_fix_age_s = from.mag_fix_age_s;
    has_mag_fix = from.has_mag_fix;
    candidate = from.candidate;
    temperature_degC = from.temperature_degC;
  }
};

class MotionSegmenter {
 public:
  MotionBlock& current() { return current_; }
  const MotionBlock& current() const { return current_; }

  // Closes the current block as a candidate or not. The block before it now has both
  // neighbours: commit(MotionBlock&, bool is_static) receives it, static when all three are
  // candidates. The first block of a stream commits nothing yet. A commit may restart the
  // stream (a numerical reset): the current block is then dropped with the rest.
  template <class Commit>
  void close(bool candidate, Commit&& commit) {
    current_.candidate = candidate;
    if (has_previous_) {
      const bool is_static = before_previous_candidate_ && previous_.candidate && current_.candidate;
      before_previous_candidate_ = previous_.candidate;
      const unsigned stream = stream_;
      commit(previous_, is_static);
      if (stream != stream_) return;
    }
    previous_.copy_used(current_);
    has_previous_ = true;
    current_.clear();
  }
  // a new stream (after a gap): the open blocks are dropped uncommitted
  void restart() {
    ++stream_;
    current_.clear();
    previous_.clear();
    has_previous_ = false;
    before_previous_candidate_ = false;
  }

 private:
  MotionBlock current_;
  MotionBlock previous_;  // waits for the next block to confirm its class
  bool has_previous_ = false;
  bool before_previous_candidate_ = false;
  unsigned stream_ = 0;  // counts restarts
};

}  // namespace imucal::filter
