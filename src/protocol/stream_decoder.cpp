#include "protocol/stream_decoder.hpp"

#include <algorithm>
#include <cstring>

namespace imucal::protocol {

StreamDecoder::StreamDecoder(std::size_t window_capacity)
    : capacity_(std::max<std::size_t>(window_capacity, 1)),
      pending_(std::make_unique<std::uint8_t[]>(capacity_)) {}

std::size_t StreamDecoder::step(const Window& window, SampleSink& sink) noexcept {
  ParseResult result = parse(window, sink);
  if (result.status == ParseStatus::kNeedMore) {
    if (window.size() < capacity_ && !window.at_end()) return 0;
    // At the end of input a prefix can never complete; and a parser that breaks its contract
    // must not stall or overrun the stream. Either way drop one byte and look again, so that
    // a complete frame behind a truncated one is still found.
    result = ParseResult::bad(1);
  }
  if (result.size == 0 || result.size > window.size()) result.size = 1;
  if (result.status == ParseStatus::kFrame) {
    ++counters_.frames;
    discarding_ = false;
  } else {
    if (!discarding_) ++counters_.resyncs;
    discarding_ = true;
    counters_.discarded_bytes += result.size;
  }
  return result.size;
}

void StreamDecoder::feed(std::span<const std::uint8_t> bytes, ArrivalSpan arrival,
                         SampleSink& sink) noexcept {
  counters_.bytes += bytes.size();
  std::size_t pos = 0;

  // A frame began in an earlier read: complete it in the buffer, then return to parsing in
  // place as soon as everything left in the buffer is a copy of this read.
  while (pending_size_ > 0 && pos < bytes.size()) {
    const std::size_t old_size = pending_size_;
    const std::size_t first_new = pos;  // where this read's part of the buffer starts
    const std::size_t take = std::min(capacity_ - pending_size_, bytes.size() - pos);
    std::memcpy(pending_.get() + pending_size_, bytes.data() + pos, take);
    pending_size_ += take;
    pos += take;

    std::size_t consumed = 0;
    while (consumed < old_size) {
      const Window window({pending_.get() + consumed, pending_size_ - consumed}, false,
                          old_size - consumed, pending_arrival_ns_, first_new, bytes.size(),
                          arrival);
      const std::size_t n = step(window, sink);
      if (n == 0) break;
      consumed += n;
    }
    if (consumed >= old_size) {
      // The rest of the buffer is bytes[pos - left, pos): parse those from `bytes` instead.
      pos -= pending_size_ - consumed;
      pending_size_ = 0;
      break;
    }
    std::memmove(pending_.get(), pending_.get() + consumed, pending_size_ - consumed);
    pending_size_ -= consumed;
    pending_arrival_ns_ = arrival.at(pos, bytes.size());
  }
  if (pending_size_ > 0) return;

  while (pos < bytes.size()) {
    const Window window(bytes.subspan(pos), false, 0, arrival.until_ns, pos, bytes.size(),
                        arrival);
    const std::size_t n = step(window, sink);
    if (n == 0) {
      // Bounded: parse() asks for more only while the window is shorter than the buffer.
      pending_size_ = bytes.size() - pos;
      std::memcpy(pending_.get(), bytes.data() + pos, pending_size_);
      pending_arrival_ns_ = arrival.until_ns;
      return;
    }
    pos += n;
  }
}

void StreamDecoder::finish(SampleSink& sink) noexcept {
  std::size_t consumed = 0;
  while (consumed < pending_size_) {
    const Window window({pending_.get() + consumed, pending_size_ - consumed}, true,
                        pending_size_ - consumed, pending_arrival_ns_, 0, 0, pending_arrival_ns_);
    consumed += step(window, sink);
  }
  pending_size_ = 0;
}

void StreamDecoder::reset() noexcept {
  pending_size_ = 0;
  discarding_ = false;
  on_reset();
}

}  // namespace imucal::protocol
