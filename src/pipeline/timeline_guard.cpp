#include "pipeline/timeline_guard.hpp"

#include <algorithm>
#include <cmath>

namespace imucal {
namespace {

constexpr std::int64_t kJump_ns = static_cast<std::int64_t>(TimelineGuard::kJump_s * 1e9);

// whether t is within kJump_ns of ref, either side, without overflow
bool near(std::int64_t ref, std::int64_t t) {
  std::int64_t d = 0;
  if (__builtin_sub_overflow(t, ref, &d)) return false;
  return d >= -kJump_ns && d <= kJump_ns;
}

ImuSample shifted(ImuSample s, std::int64_t offset_ns) {
  if (__builtin_add_overflow(s.time_ns, offset_ns, &s.time_ns)) s.time_ns = INT64_MAX;
  return s;
}

}  // namespace

std::span<const ImuSample> TimelineGuard::feed(const ImuSample& sample) {
  const std::int64_t t = sample.time_ns;
  if (!started_ || near(last_ns_, t)) {
    started_ = true;
    counters_.time_outliers += static_cast<std::uint64_t>(held_count_);
    held_count_ = 0;
    last_ns_ = std::max(last_ns_, t);
    out_ = shifted(sample, offset_ns_);
    return {&out_, 1};
  }
  if (held_count_ > 0 && near(held_last_ns_, t)) {
    held_[static_cast<std::size_t>(held_count_++)] = sample;
    held_last_ns_ = std::max(held_last_ns_, t);
    if (held_count_ < kConfirmSamples) return {};
    // a new timeline: behind, the clock restarted and its times are moved to follow on
    if (held_[0].time_ns < last_ns_) {
      ++counters_.clock_restarts;
      std::int64_t anchor_ns = 0, shift_ns = 0;
      if (!__builtin_add_overflow(last_ns_, kJump_ns, &anchor_ns) &&
          !__builtin_sub_overflow(anchor_ns, held_[0].time_ns, &shift_ns) &&
          !__builtin_add_overflow(offset_ns_, shift_ns, &shift_ns))
        offset_ns_ = shift_ns;
    }
    last_ns_ = held_last_ns_;
    const auto n = static_cast<std::size_t>(held_count_);
    for (std::size_t k = 0; k < n; ++k) held_[k] = shifted(held_[k], offset_ns_);
    held_count_ = 0;
    return {held_.data(), n};
  }
  // off both: a new candidate, and whatever was held before it was an outlier
  counters_.time_outliers += static_cast<std::uint64_t>(held_count_);
  held_[0] = sample;
  held_count_ = 1;
  held_last_ns_ = t;
  return {};
}

void TimelineGuard::finish() {
  counters_.time_outliers += static_cast<std::uint64_t>(held_count_);
  held_count_ = 0;
}

}  // namespace imucal
