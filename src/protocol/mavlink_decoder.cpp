#include "protocol/mavlink_decoder.hpp"

#include <nlohmann/json.hpp>

namespace imucal::protocol {

nlohmann::json MavlinkDecoder::describe_sources() const { return tally_.to_json(); }

MavlinkDecoder::MavlinkDecoder(const MavlinkOptions& options)
    : StreamDecoder(MavlinkFramer::kWindowBytes),
      framer_(options.extra_messages),
      messages_(options) {}

ParseResult MavlinkDecoder::parse(const Window& w, SampleSink& sink) noexcept {
  MavlinkFrame frame;
  const std::uint64_t failed_before = counters_.checksum_errors;
  const ParseResult r = framer_.parse(w.data(), w.size(), w.at_end(), 0, frame, counters_);
  if (counters_.checksum_errors != failed_before) {
    tally_.checksum_failed(frame.sysid, frame.compid, frame.msgid);
  }
  if (r.status == ParseStatus::kFrame && frame.verified) {
    tally_.verified(frame.sysid, frame.compid);
    if (MavlinkMessageDecoder::is_imu_message(frame.msgid)) {
      messages_.handle(frame, w.arrival_ns(frame.size), sink, counters_);
    } else {
      ++counters_.unknown_messages;  // as before: a message that carries no sample
      report_link_message({frame.msgid, frame.sysid, frame.compid, frame.version,
                           std::span<const std::uint8_t>(frame.payload, frame.payload_length)});
    }
  }
  return r;
}

}  // namespace imucal::protocol
