// WitMotion "normal protocol" (WT901, JY901, WT901SD, HWT901B over UART): the frame layout and
// its scale constants. Source: WitMotion WT901 datasheet, section "Output Data Format".
//
//   offset  0     1     2..3   4..5   6..7   8..9   10
//           0x55  type  v0     v1     v2     v3     sum = (bytes 0..9 summed) & 0xFF
//   v0..v3 are int16 little-endian.
//   0x50 time   YY MM DD hh mm ss msL msH (20YY, ms of the second)
//   0x51 accel  ax ay az T     a = v / 32768 * range_g        [g],   T = v / 100 [degC]
//   0x52 gyro   wx wy wz T/V   w = v / 32768 * range_dps      [deg/s]
//   0x53 angle  roll pitch yaw version (not used: we calibrate the raw sensors)
//   0x54 mag    hx hy hz T     raw counts; unit from configuration
//   0x55..0x5F  port status, pressure, GPS, quaternion, ... (counted as unknown)
#pragma once

#include <cstddef>
#include <cstdint>

#include "protocol/civil_time.hpp"

namespace imucal::protocol::witmotion {

inline constexpr std::uint8_t kSync = 0x55;
inline constexpr std::size_t kFrameBytes = 11;
inline constexpr std::size_t kChecksumOffset = 10;
inline constexpr std::size_t kValueOffset = 2;  // v0 starts here; v_i at 2 + 2 i

inline constexpr std::uint8_t kTypeTime = 0x50;
inline constexpr std::uint8_t kTypeAccel = 0x51;
inline constexpr std::uint8_t kTypeGyro = 0x52;
inline constexpr std::uint8_t kTypeAngle = 0x53;
inline constexpr std::uint8_t kTypeMag = 0x54;
inline constexpr std::uint8_t kTypeFirst = 0x50;  // the normal protocol's type range
inline constexpr std::uint8_t kTypeLast = 0x5F;

// Full scale of a signed 16-bit value: v = +-32768 counts <-> +-range.
inline constexpr double kCountsPerFullScale = 32768.0;
inline constexpr double kDefaultAccelRange_g = 16.0;       // +-16 g  <-> +-32768 counts
inline constexpr double kDefaultGyroRange_dps = 2000.0;    // +-2000 deg/s <-> +-32768 counts
inline constexpr double kTemperature_degC_per_count = 0.01;
// The datasheets give no unit for 0x54; WitMotion's BLE variants document mG (0.1 uT).
inline constexpr double kDefaultMag_uT_per_count = 0.1;

constexpr bool is_known_type(std::uint8_t type) { return type >= kTypeFirst && type <= kTypeLast; }

// Value v_index (0..3) of a frame, int16 little-endian.
constexpr std::int16_t value(const std::uint8_t* frame, int index) {
  const std::uint8_t* v = frame + kValueOffset + 2 * index;
  return static_cast<std::int16_t>(v[0] | (v[1] << 8));
}

// Low byte of the sum of bytes 0..9.
constexpr std::uint8_t checksum(const std::uint8_t* frame) {
  unsigned sum = 0;
  for (std::size_t i = 0; i < kChecksumOffset; ++i) sum += frame[i];
  return static_cast<std::uint8_t>(sum);
}

// A WitMotion date and time is 8 bytes, as the 0x50 frame and the SD card's records carry it:
// YY (20YY) MM DD hh mm ss, then ms as uint16 LE.

// True when the fields are a date and time a clock can show.
constexpr bool time_fields_valid(const std::uint8_t* t) {
  const unsigned ms = static_cast<unsigned>(t[6] | (t[7] << 8));
  return t[1] >= 1 && t[1] <= 12 && t[2] >= 1 && t[2] <= 31 && t[3] <= 23 && t[4] <= 59 &&
         t[5] <= 60 && ms <= 999;
}

// Nanoseconds since 1970-01-01 00:00 of valid fields (the device's clock, taken as UTC).
constexpr std::int64_t time_fields_ns(const std::uint8_t* t) {
  const std::int64_t days = days_from_civil(2000 + t[0], t[1], t[2]);
  const std::int64_t seconds = days * 86400 + t[3] * 3600 + t[4] * 60 + t[5];
  return seconds * 1'000'000'000LL + static_cast<std::int64_t>(t[6] | (t[7] << 8)) * 1'000'000LL;
}

}  // namespace imucal::protocol::witmotion
