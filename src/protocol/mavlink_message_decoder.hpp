// Turns verified MAVLink frames into samples: HIGHRES_IMU, SCALED_IMU{,2,3} and RAW_IMU,
// filtered by system, component and IMU instance. Truncated v2 payloads are zero-padded to
// the message's full length first, as the MAVLink 2 specification requires.
#pragma once

#include <cstdint>

#include "protocol/decoder_counters.hpp"
#include "protocol/mavlink_frame.hpp"
#include "protocol/mavlink_options.hpp"
#include "protocol/sample_sink.hpp"

namespace imucal::protocol {

class MavlinkMessageDecoder {
 public:
  explicit MavlinkMessageDecoder(const MavlinkOptions& options);

  // Counts unknown_messages (frames of other messages), filtered and samples. Never throws.
  void handle(const MavlinkFrame& frame, std::int64_t arrival_ns, SampleSink& sink,
              DecoderCounters& counters) const noexcept;

 private:
  MavlinkOptions options_;
};

}  // namespace imucal::protocol
