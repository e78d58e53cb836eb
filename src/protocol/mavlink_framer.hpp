// Finds and verifies MAVLink v1/v2 frames at the start of a window: start marker, length,
// CRC-16/MCRF4XX with the message's CRC_EXTRA. Shared by the stream decoder and the .tlog
// reader. Stateless after construction, so one framer may serve several decoders.
//
// A frame whose message id has no known CRC_EXTRA cannot be verified. It is skipped whole
// (counted as unknown) only if another start marker follows it and no verifiable frame starts
// inside it; otherwise its first byte is treated as noise. So a corrupted or invented length
// never hides a real frame.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "protocol/decoder_counters.hpp"
#include "protocol/mavlink_frame.hpp"
#include "protocol/mavlink_messages.hpp"
#include "protocol/parse_result.hpp"

namespace imucal::protocol {

class MavlinkFramer {
 public:
  // Window needed: an unverifiable frame, then a verifiable one starting at its last byte.
  static constexpr std::size_t kWindowBytes = 2 * mavlink::kMaxFrameBytes + 16;

  // extra: messages beyond common.xml (dialects), or corrected entries; they take precedence.
  explicit MavlinkFramer(std::span<const mavlink::MessageInfo> extra = {});

  // gap: bytes between the end of one frame and the next start marker (8 in .tlog files).
  // Counts checksum_errors, oversize and unknown_messages. Never throws.
  ParseResult parse(const std::uint8_t* p, std::size_t n, bool at_end, std::size_t gap,
                    MavlinkFrame& out, DecoderCounters& counters) const noexcept;

  const mavlink::MessageInfo* find(std::uint32_t msgid) const noexcept;

 private:
  enum class Check : std::uint8_t { kOk, kNeedMore, kOversize, kBadCrc, kUnknownId };
  Check check(const std::uint8_t* p, std::size_t n, MavlinkFrame& out) const noexcept;

  std::array<mavlink::MessageInfo, 256> by_small_id_{};  // max_length 0 = no such message
  std::vector<mavlink::MessageInfo> by_large_id_;        // sorted by id
};

}  // namespace imucal::protocol
