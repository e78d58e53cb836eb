// Turns CAN frames into samples following a CanLayout: picks the frames by id, scales the
// signals to SI, and assembles one sample from the layout's messages. With a rolling counter,
// a sample is published only when every message of the group carries the same counter value;
// a group left incomplete when the counter moves on is dropped and counted (sequence_errors).
// Shared by the SocketCAN record decoder and the candump log decoder.
#pragma once

#include <cstdint>
#include <vector>

#include "protocol/can_frame.hpp"
#include "protocol/can_layout.hpp"
#include "protocol/decoder_counters.hpp"
#include "protocol/sample_sink.hpp"

namespace imucal::protocol {

class CanSignalDecoder {
 public:
  explicit CanSignalDecoder(CanLayout layout);

  // One frame (classic frames in the FD struct with len <= 8). time_ns stamps a completed
  // sample. Counts frames, unknown_messages, malformed, sequence_errors, samples.
  void decode(const CanFdFrame& frame, std::int64_t time_ns, SampleSink& sink,
              DecoderCounters& counters) noexcept;
  void reset() noexcept;

  const CanLayout& layout() const noexcept { return layout_; }

 private:
  struct Slot {
    bool have = false;
    std::uint32_t counter = 0;
  };

  CanLayout layout_;
  std::vector<Slot> slots_;  // one per layout message, sized once
  ImuSample staged_;
};

}  // namespace imucal::protocol
