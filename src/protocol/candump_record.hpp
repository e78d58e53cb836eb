// One line of a `candump -l` log (can-utils), as canplayer replays it:
//   (1700000000.123456) can0 174#0011223344556677
// Identifier: 3 hex digits (standard) or 8 (extended; the error flag may be set). Data: up to
// 8 bytes as hex pairs ('.' separators allowed), "R" or "R<dlc>" for a remote frame, an
// optional "_<dlc>" for a DLC 9..15; CAN FD: "<id>##<flags hex digit><up to 64 bytes>" (any
// length up to 64 is read, as can-utils does).
// Anything after the frame on the line (direction markers of newer candump) is ignored.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "protocol/can_frame.hpp"

namespace imucal::protocol {

struct CandumpRecord {
  std::int64_t time_ns = 0;  // from the "(seconds.fraction)" field
  char interface[17] = {};   // IFNAMSIZ including the terminator
  CanFdFrame frame;          // classic frames too (fd false, len <= 8)
  bool fd = false;
};

enum class CandumpLine : std::uint8_t {
  kFrame,    // `out` holds the record
  kSkip,     // empty, comment ('#' or ';') or a DROPCOUNT notice
  kInvalid,  // not a candump log line
};

// Never throws, never allocates.
CandumpLine parse_candump_line(std::string_view line, CandumpRecord& out) noexcept;

// The line candump -l writes for the record (uppercase hex, 6-digit microseconds), without
// the newline. Writes into buf (256 bytes suffice) and returns the length.
std::size_t format_candump_line(const CandumpRecord& record, char* buf, std::size_t size);
std::string format_candump_line(const CandumpRecord& record);

}  // namespace imucal::protocol
