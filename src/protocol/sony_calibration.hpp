// The motion-sensor calibration feature report of Sony controllers: DualSense 0x05
// (41 bytes) and DualShock 4 over USB 0x02 (37 bytes). int16 little-endian from byte 1:
//   1 gyro pitch bias, 3 yaw bias, 5 roll bias,
//   7..17 gyro plus/minus per axis (interleaved: pitch+, pitch-, yaw+, yaw-, roll+, roll-;
//         DS4 over Bluetooth groups them: pitch+, yaw+, roll+, pitch-, yaw-, roll-),
//   19 gyro speed plus, 21 gyro speed minus [deg/s at the plus/minus points],
//   23 acc x plus, 25 x minus, 27 y plus, 29 y minus, 31 z plus, 33 z minus [counts at +-1 g].
// Interpretation as in Linux drivers/hid/hid-playstation.c:
//   gyro  [deg/s] = raw * (speed_plus + speed_minus) / (|plus - bias| + |minus - bias|)
//   accel [g]     = (raw - (plus - range/2)) * 2 / range,  range = plus - minus
#pragma once

#include <array>
#include <cstdint>
#include <span>

namespace imucal::protocol {

struct SonyCalibration {
  struct Axis {
    double bias_counts = 0.0;
    double unit_per_count = 0.0;  // deg/s (gyro) or g (accel) per count; 0 = invalid axis
  };
  std::array<Axis, 3> gyro{};   // raw field order: pitch, yaw, roll
  std::array<Axis, 3> accel{};  // x, y, z

  // False if the report is too short (< 35 bytes); axes with a zero denominator stay invalid.
  static bool parse(std::span<const std::uint8_t> report, bool grouped_gyro, SonyCalibration& out);
};

}  // namespace imucal::protocol
