// The configuration commands of the WitMotion normal protocol (WT901, JY901, HWT901B over UART)
// that the daemon sends, and the register-read reply. Source: WitMotion's WT901 datasheet
// ("Register" and "Configuration" sections) and the register map of WitMotion's own C SDK
// (REG.h of wit_c_sdk); docs/device_configuration.md lists every byte.
//
//   write:  FF AA reg value_lo value_hi        (5 bytes, no checksum)
//   read:   FF AA 27 reg 00  ->  55 5F r0 r1 r2 r3 sum  (registers reg..reg+3, int16 LE)
//
// Writes take effect only within 10 s of the unlock (register KEY 0x69 = 0xB588); SAVE
// (register 0x00 = 0) keeps them over a power cycle.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

namespace imucal::protocol::witmotion {

inline constexpr std::uint8_t kCommandHeader0 = 0xFF;
inline constexpr std::uint8_t kCommandHeader1 = 0xAA;

inline constexpr std::uint8_t kRegSave = 0x00;
inline constexpr std::uint8_t kRegContent = 0x02;     // RSW: which frames are sent
inline constexpr std::uint8_t kRegReturnRate = 0x03;  // RRATE
inline constexpr std::uint8_t kRegBaud = 0x04;
inline constexpr std::uint8_t kRegRead = 0x27;        // READADDR: ask for 4 registers
inline constexpr std::uint8_t kRegKey = 0x69;
inline constexpr std::uint16_t kUnlockKey = 0xB588;
inline constexpr std::uint8_t kTypeRegisterReply = 0x5F;

// RSW bits: 0x50 time, 0x51 acceleration, 0x52 angular velocity, 0x53 angle, 0x54 magnetic
// field (bits 5.. are port, pressure, GPS, velocity, quaternion, GPS accuracy).
inline constexpr std::uint16_t kContentTime = 0x0001;
inline constexpr std::uint16_t kContentAccel = 0x0002;
inline constexpr std::uint16_t kContentGyro = 0x0004;
inline constexpr std::uint16_t kContentAngle = 0x0008;
inline constexpr std::uint16_t kContentMag = 0x0010;
// What calibration needs: time, accelerometer, gyro, magnetometer (4 frames of 11 bytes).
inline constexpr std::uint16_t kCalibrationContent = kContentTime | kContentAccel | kContentGyro | kContentMag;
inline constexpr unsigned kCalibrationBytesPerSample = 44;

using Command = std::array<std::uint8_t, 5>;

Command write_register(std::uint8_t reg, std::uint16_t value);
Command unlock();
Command save();
Command read_registers(std::uint8_t first);

struct ReturnRate {
  std::uint8_t code;
  double hz;
};
// The slowest RRATE of at least `hz` (0.2 .. 200 Hz), or empty above 200 Hz.
std::optional<ReturnRate> return_rate_for(double hz);

// The BAUD register's code for a bit rate (4800 .. 921600), or empty for another rate.
std::optional<std::uint8_t> baud_code(unsigned baud);

}  // namespace imucal::protocol::witmotion
