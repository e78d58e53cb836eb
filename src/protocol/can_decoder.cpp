#include "protocol/can_decoder.hpp"

#include <cstring>

namespace imucal::protocol {

CanDecoder::CanDecoder(CanLayout layout) : signals_(std::move(layout)) {}

void CanDecoder::feed(std::span<const std::uint8_t> record, ArrivalSpan arrival,
                      SampleSink& sink) noexcept {
  counters_.bytes += record.size();
  CanFdFrame frame;
  if (record.size() == kCanMtu) {
    CanFrame classic;
    std::memcpy(&classic, record.data(), kCanMtu);
    if (classic.len > kCanMaxDataBytes) {
      ++counters_.oversize;
      return;
    }
    frame.can_id = classic.can_id;
    frame.len = classic.len;
    std::memcpy(frame.data, classic.data, kCanMaxDataBytes);
  } else if (record.size() == kCanFdMtu) {
    std::memcpy(&frame, record.data(), kCanFdMtu);
    if (!is_canfd_length(frame.len)) {
      ++counters_.oversize;
      return;
    }
  } else {
    ++counters_.malformed;
    return;
  }
  feed_frame(frame, arrival.until_ns, sink);  // one frame per read
}

void CanDecoder::feed_frame(const CanFdFrame& frame, std::int64_t arrival_ns,
                            SampleSink& sink) noexcept {
  ++counters_.frames;
  signals_.decode(frame, arrival_ns, sink, counters_);
}

}  // namespace imucal::protocol
