// One MAVLink frame as found in a byte window: header fields and a view of the payload.
#pragma once

#include <cstddef>
#include <cstdint>

namespace imucal::protocol {

struct MavlinkFrame {
  std::uint8_t version = 0;         // 1 or 2
  std::uint8_t payload_length = 0;  // bytes on the wire (v2 may be zero-truncated)
  std::uint8_t incompat_flags = 0;  // v2 only
  std::uint8_t seq = 0;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  std::uint32_t msgid = 0;
  const std::uint8_t* payload = nullptr;  // into the window; valid during the parse call
  std::size_t size = 0;                   // whole frame, signature included
  bool verified = false;  // CRC checked against a known CRC_EXTRA (else: length-checked only)
};

}  // namespace imucal::protocol
