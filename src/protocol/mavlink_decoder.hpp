// MAVLink v1/v2 byte-stream decoder (serial, UDP payloads, raw captures). See mavlink_framer.hpp
// for framing and resync, mavlink_message_decoder.hpp for the messages decoded. Verified frames
// of every other message (HEARTBEAT, COMMAND_ACK, ...) go to the link observer, if any.
#pragma once

#include "protocol/mavlink_framer.hpp"
#include "protocol/mavlink_link_tally.hpp"
#include "protocol/mavlink_message_decoder.hpp"
#include "protocol/mavlink_options.hpp"
#include "protocol/stream_decoder.hpp"

namespace imucal::protocol {

class MavlinkDecoder final : public StreamDecoder {
 public:
  explicit MavlinkDecoder(const MavlinkOptions& options = {});

  // The components on the link: verified frames and checksum failures, per message id
  // (MavlinkLinkTally).
  nlohmann::json describe_sources() const override;

  // Samples from this IMU message only (MavlinkMessageDecoder::take_only); 0 for any.
  void take_only(std::uint32_t msgid) noexcept { messages_.take_only(msgid); }

 private:
  ParseResult parse(const Window& window, SampleSink& sink) noexcept override;

  MavlinkFramer framer_;
  MavlinkMessageDecoder messages_;
  MavlinkLinkTally tally_;
};

}  // namespace imucal::protocol
