// Finding a file's magic at the start of a stream that may begin with other bytes (a capture
// cut from a longer one, noise on a link): bytes before the magic are skipped and counted as
// discarded, one resync for the run. Valid for magics whose first byte occurs in them only once
// (MCAP's 0x89, a ROS 1 bag's '#'): a failed match then restarts at the byte that broke it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "protocol/decoder_counters.hpp"

namespace imucal::protocol {

template <std::size_t kSize>
class MagicSearch {
 public:
  explicit constexpr MagicSearch(const std::array<std::uint8_t, kSize>& magic) : magic_(magic) {}

  bool found() const noexcept { return have_ == kSize; }

  // Consumes bytes until the magic is complete; returns how many it took from `bytes`.
  std::size_t consume(std::span<const std::uint8_t> bytes, DecoderCounters& counters) noexcept {
    std::size_t pos = 0;
    while (have_ < kSize && pos < bytes.size()) {
      if (bytes[pos] == magic_[have_]) {
        ++have_;
        ++pos;
        continue;
      }
      if (!skipping_) ++counters.resyncs;
      skipping_ = true;
      counters.discarded_bytes += have_ == 0 ? 1 : have_;
      if (have_ == 0) ++pos;
      have_ = 0;
    }
    return pos;
  }

  void reset() noexcept {
    have_ = 0;
    skipping_ = false;
  }

 private:
  std::array<std::uint8_t, kSize> magic_;
  std::size_t have_ = 0;
  bool skipping_ = false;
};

}  // namespace imucal::protocol
