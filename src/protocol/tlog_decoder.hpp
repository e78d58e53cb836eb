// Decoder for MAVLink telemetry logs (.tlog, as QGroundControl and MAVProxy write them): each
// packet is preceded by its reception time, an 8-byte big-endian count of microseconds since
// the Unix epoch. That time replaces the arrival time (so time_source "arrival" gives the
// ground station's clock); frames and messages are handled as by MavlinkDecoder.
#pragma once

#include "protocol/mavlink_framer.hpp"
#include "protocol/mavlink_link_tally.hpp"
#include "protocol/mavlink_message_decoder.hpp"
#include "protocol/mavlink_options.hpp"
#include "protocol/stream_decoder.hpp"

namespace imucal::protocol {

class TlogDecoder final : public StreamDecoder {
 public:
  static constexpr std::size_t kTimestampBytes = 8;

  explicit TlogDecoder(const MavlinkOptions& options = {});

  // The components on the link: verified frames and checksum failures, per message id
  // (MavlinkLinkTally).
  nlohmann::json describe_sources() const override;

 private:
  ParseResult parse(const Window& window, SampleSink& sink) noexcept override;

  MavlinkFramer framer_;
  MavlinkMessageDecoder messages_;
  MavlinkLinkTally tally_;
};

}  // namespace imucal::protocol
