#include "protocol/tlog_decoder.hpp"

#include <nlohmann/json.hpp>

#include "protocol/byte_order.hpp"

namespace imucal::protocol {

nlohmann::json TlogDecoder::describe_sources() const { return tally_.to_json(); }

TlogDecoder::TlogDecoder(const MavlinkOptions& options)
    : StreamDecoder(kTimestampBytes + MavlinkFramer::kWindowBytes),
      framer_(options.extra_messages),
      messages_(options) {}

ParseResult TlogDecoder::parse(const Window& w, SampleSink& sink) noexcept {
  const std::uint8_t* p = w.data();
  const std::size_t n = w.size();
  if (n <= kTimestampBytes) return ParseResult::need_more();
  if (!mavlink::is_stx(p[kTimestampBytes])) {
    // Jump so that the next start marker sits right after a timestamp-sized gap.
    std::size_t i = kTimestampBytes + 1;
    while (i < n && !mavlink::is_stx(p[i])) ++i;
    return ParseResult::bad(i - kTimestampBytes);
  }
  MavlinkFrame frame;
  const std::uint64_t failed_before = counters_.checksum_errors;
  const ParseResult r = framer_.parse(p + kTimestampBytes, n - kTimestampBytes, w.at_end(),
                                      kTimestampBytes, frame, counters_);
  if (counters_.checksum_errors != failed_before) {
    tally_.checksum_failed(frame.sysid, frame.compid, frame.msgid);
  }
  if (r.status == ParseStatus::kNeedMore) return r;
  if (r.status == ParseStatus::kBad) return ParseResult::bad(1);
  if (frame.verified) {
    tally_.verified(frame.sysid, frame.compid);
    // Modular: a corrupt timestamp wraps instead of overflowing.
    const auto time_ns = static_cast<std::int64_t>(bytes::load_u64_be(p) * 1000u);
    messages_.handle(frame, time_ns, sink, counters_);
  }
  return ParseResult::frame(kTimestampBytes + r.size);
}

}  // namespace imucal::protocol
