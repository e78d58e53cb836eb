// The rate of a sample stream by the samples' own clock (device time): samples since the last
// reading over the time they span since the last sample before them. A device that sends in
// bursts (USB packets, a capture played faster than real time) still measures the rate it
// samples at. Not thread-safe.
#pragma once

#include <cstdint>

namespace imucal::transport {

class SampleRateMeter {
 public:
  void add(std::int64_t time_ns) noexcept {
    if (count_ == 0 && !have_previous_) window_start_ns_ = time_ns;
    else if (count_ == 0) window_start_ns_ = previous_ns_;
    last_ns_ = time_ns;
    ++count_;
    ++total_;
  }

  // Hz over the samples added since the previous call; 0 when none arrived. A window whose
  // clock went backwards (a device that restarted) gives 0, and the next one measures afresh.
  double take_rate_hz() noexcept {
    double hz = 0.0;
    const std::int64_t span_ns = last_ns_ - window_start_ns_;
    const std::uint64_t intervals = have_previous_ ? count_ : (count_ > 0 ? count_ - 1 : 0);
    if (count_ > 0 && span_ns > 0 && intervals > 0)
      hz = static_cast<double>(intervals) * 1e9 / static_cast<double>(span_ns);
    if (count_ > 0) {
      previous_ns_ = last_ns_;
      have_previous_ = true;
    }
    count_ = 0;
    return hz;
  }

  // The stream stopped (a reconnect): the next window does not span the silence.
  void restart() noexcept {
    count_ = 0;
    have_previous_ = false;
  }

  std::uint64_t total() const noexcept { return total_; }

 private:
  std::int64_t window_start_ns_ = 0;
  std::int64_t last_ns_ = 0;
  std::int64_t previous_ns_ = 0;
  bool have_previous_ = false;
  std::uint64_t count_ = 0;
  std::uint64_t total_ = 0;
};

}  // namespace imucal::transport
