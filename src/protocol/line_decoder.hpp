// Base of the text-line stream decoders (CSV over serial, candump logs): splits the stream at
// '\n' (a trailing '\r' is dropped), bounds the line length, and hands each line to one hook.
// A line longer than the bound is counted as oversize and skipped up to its newline.
#pragma once

#include <cstddef>
#include <string_view>

#include "protocol/stream_decoder.hpp"

namespace imucal::protocol {

class LineDecoder : public StreamDecoder {
 protected:
  explicit LineDecoder(std::size_t max_line_bytes);

  // One complete line without its terminator. Counts its own malformed/unknown etc.
  virtual void on_line(std::string_view line, std::int64_t arrival_ns, SampleSink& sink) noexcept = 0;
  virtual void on_line_reset() noexcept {}

 private:
  ParseResult parse(const Window& window, SampleSink& sink) noexcept final;
  void on_reset() noexcept final;

  std::size_t max_line_bytes_;
  bool skipping_ = false;
};

}  // namespace imucal::protocol
