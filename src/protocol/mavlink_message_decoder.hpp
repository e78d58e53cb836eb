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

  // True for the ids of the IMU messages this class decodes.
  static bool is_imu_message(std::uint32_t msgid) noexcept;

  // Takes samples from this IMU message only (the one a device was asked to stream), and
  // counts the others as filtered, so that an autopilot's default streams of other IMU
  // messages do not repeat each measurement. 0 takes every message the options allow.
  void take_only(std::uint32_t msgid) noexcept { only_msgid_ = msgid; }
  std::uint32_t taken_only() const noexcept { return only_msgid_; }

 private:
  MavlinkOptions options_;
  std::uint32_t only_msgid_ = 0;  // HEARTBEAT (0) is no IMU message, so 0 means "any"
};

}  // namespace imucal::protocol
