#include "protocol/line_decoder.hpp"

#include <cstring>

namespace imucal::protocol {

LineDecoder::LineDecoder(std::size_t max_line_bytes)
    : StreamDecoder(max_line_bytes + 1), max_line_bytes_(max_line_bytes) {}

void LineDecoder::on_reset() noexcept {
  skipping_ = false;
  on_line_reset();
}

ParseResult LineDecoder::parse(const Window& w, SampleSink& sink) noexcept {
  const char* p = reinterpret_cast<const char*>(w.data());
  const std::size_t n = w.size();
  const void* nl = std::memchr(p, '\n', n);
  if (skipping_) {
    // The rest of an over-long line, up to and including its newline.
    if (nl == nullptr) return ParseResult::bad(n);
    skipping_ = false;
    return ParseResult::bad(static_cast<std::size_t>(static_cast<const char*>(nl) - p) + 1);
  }
  std::size_t end = nl != nullptr ? static_cast<std::size_t>(static_cast<const char*>(nl) - p) : n;
  if (end > max_line_bytes_ || (nl == nullptr && n > max_line_bytes_)) {
    ++counters_.oversize;
    if (nl != nullptr) return ParseResult::bad(end + 1);
    skipping_ = true;
    return ParseResult::bad(n);
  }
  if (nl == nullptr && !w.at_end()) return ParseResult::need_more();
  const std::size_t consumed = nl != nullptr ? end + 1 : end;
  if (end > 0 && p[end - 1] == '\r') --end;
  on_line(std::string_view(p, end), w.arrival_ns(consumed), sink);
  return ParseResult::frame(consumed);
}

}  // namespace imucal::protocol
