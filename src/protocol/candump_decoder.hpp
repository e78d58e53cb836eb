// Decoder for `candump -l` logs as a byte stream (replay of SocketCAN captures): each line's
// frame goes through the layout like a live frame, stamped with the log's own time.
#pragma once

#include <string>

#include "protocol/can_signal_decoder.hpp"
#include "protocol/line_decoder.hpp"

namespace imucal::protocol {

class CandumpDecoder final : public LineDecoder {
 public:
  static constexpr std::size_t kMaxLineBytes = 512;

  // interface: only frames logged on this interface ("" = all).
  CandumpDecoder(CanLayout layout, std::string interface = {});

 private:
  void on_line(std::string_view line, std::int64_t arrival_ns, SampleSink& sink) noexcept override;
  void on_line_reset() noexcept override { signals_.reset(); }

  CanSignalDecoder signals_;
  std::string interface_;
};

}  // namespace imucal::protocol
