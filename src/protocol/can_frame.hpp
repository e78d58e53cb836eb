// SocketCAN frame records exactly as read(2) returns them from a CAN_RAW socket: struct
// can_frame (16 bytes, classic CAN) and struct canfd_frame (72 bytes, CAN FD), from
// <linux/can.h>. Our own identical PODs, so that the decoders build and are tested anywhere;
// the layout is checked against the kernel header where it exists.
#pragma once

#include <cstddef>
#include <cstdint>

namespace imucal::protocol {

inline constexpr std::uint32_t kCanEffFlag = 0x80000000u;  // extended (29-bit) identifier
inline constexpr std::uint32_t kCanRtrFlag = 0x40000000u;  // remote transmission request
inline constexpr std::uint32_t kCanErrFlag = 0x20000000u;  // error message frame
inline constexpr std::uint32_t kCanSffMask = 0x000007FFu;
inline constexpr std::uint32_t kCanEffMask = 0x1FFFFFFFu;
inline constexpr std::size_t kCanMaxDataBytes = 8;
inline constexpr std::size_t kCanFdMaxDataBytes = 64;
inline constexpr std::uint8_t kCanFdBrs = 0x01;  // bit rate switch
inline constexpr std::uint8_t kCanFdEsi = 0x02;  // error state indicator

// struct can_frame
struct CanFrame {
  std::uint32_t can_id = 0;  // identifier + EFF/RTR/ERR flags
  std::uint8_t len = 0;      // payload bytes, 0..8
  std::uint8_t pad = 0;
  std::uint8_t res0 = 0;
  std::uint8_t len8_dlc = 0;  // DLC 9..15 when len is 8 (optional)
  alignas(8) std::uint8_t data[kCanMaxDataBytes] = {};
};

// struct canfd_frame; also carries classic frames (flags 0, len <= 8) in the decoders.
struct CanFdFrame {
  std::uint32_t can_id = 0;
  std::uint8_t len = 0;  // payload bytes, 0..64
  std::uint8_t flags = 0;
  std::uint8_t res0 = 0;
  std::uint8_t res1 = 0;
  alignas(8) std::uint8_t data[kCanFdMaxDataBytes] = {};
};

inline constexpr std::size_t kCanMtu = sizeof(CanFrame);      // 16
inline constexpr std::size_t kCanFdMtu = sizeof(CanFdFrame);  // 72
static_assert(kCanMtu == 16 && kCanFdMtu == 72);
static_assert(offsetof(CanFrame, data) == 8 && offsetof(CanFdFrame, data) == 8);

// Valid CAN FD payload lengths: 0..8, 12, 16, 20, 24, 32, 48, 64.
constexpr bool is_canfd_length(std::size_t len) {
  return len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 ||
         len == 64;
}

}  // namespace imucal::protocol
