// WitMotion combined records (Bluetooth and SD-card models: WT901BLECL, BWT901BLE5.0,
// WT901SDCL-BT50): the layout. Sources: WitMotion WT901BLECL datasheet v20-0707, pp. 12-16
// ("Flag = 0x61 Data content: 18Byte is Acceleration, Angular velocity, Angle"; register read
// replies 0x71) and WitMotion's SDK (WitBluetooth_BWT901BLE5_0: device_model.py,
// Bwt901bleResolver.cs); the 28-byte form with time, as the WT901SDCL-BT50 stores and sends
// it, after two independent parsers (protocols/witmotion/README.md names them).
//
//   0x61 record, 20 bytes:  0x55 0x61 | ax ay az | wx wy wz | roll pitch yaw   int16 LE each
//   0x61 record, 28 bytes:  the same, then YY MM DD hh mm ss (u8 each) | ms u16 LE
//   0x71 reply,  20 bytes:  0x55 0x71 | start register u16 LE | 8 registers int16 LE
//   acc = v / 32768 * 16 g, gyro = v / 32768 * 2000 deg/s (the default ranges). No checksum.
#pragma once

#include <cstddef>
#include <cstdint>

namespace imucal::protocol::witmotion_record {

inline constexpr std::uint8_t kSync = 0x55;
inline constexpr std::uint8_t kFlagData = 0x61;
inline constexpr std::uint8_t kFlagRegisters = 0x71;
inline constexpr std::size_t kShortBytes = 20;  // 0x61 without time, and every 0x71
inline constexpr std::size_t kTimedBytes = 28;  // 0x61 with the SD card's time
inline constexpr std::size_t kValueOffset = 2;
inline constexpr std::size_t kTimeOffset = 20;
inline constexpr double kCountsPerFullScale = 32768.0;  // +-32768 counts <-> +-range

// 0x71: registers whose values the decoder reads.
inline constexpr std::uint16_t kRegisterMag = 0x3A;          // Hx Hy Hz, raw counts
inline constexpr std::uint16_t kRegisterTemperature = 0x40;  // v / 100 degC
inline constexpr double kTemperature_degC_per_count = 0.01;

constexpr bool is_flag(std::uint8_t b) { return b == kFlagData || b == kFlagRegisters; }

// int16 little-endian at byte `offset`.
constexpr std::int16_t value_at(const std::uint8_t* p, std::size_t offset) {
  return static_cast<std::int16_t>(p[offset] | (p[offset + 1] << 8));
}

}  // namespace imucal::protocol::witmotion_record
