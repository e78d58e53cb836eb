// MAVLink framing and the IMU messages we decode: byte offsets, units on the wire and the
// scale to SI. Source: the MAVLink protocol documentation (serialization, packet format v1/v2)
// and the message definitions in common.xml. Fields are serialised sorted by size (8-byte
// first), extension fields after the base fields in declaration order, all little-endian.
//
// v1:  FE len seq sysid compid msgid            payload[len] crc_lo crc_hi
// v2:  FD len incompat compat seq sysid compid msgid[3 LE] payload[len] crc_lo crc_hi [sig 13]
#pragma once

#include <cstddef>
#include <cstdint>

namespace imucal::protocol::mavlink {

inline constexpr std::uint8_t kStxV1 = 0xFE;
inline constexpr std::uint8_t kStxV2 = 0xFD;
inline constexpr std::size_t kHeaderBytesV1 = 6;
inline constexpr std::size_t kHeaderBytesV2 = 10;
inline constexpr std::size_t kCrcBytes = 2;
inline constexpr std::size_t kSignatureBytes = 13;
inline constexpr std::uint8_t kIncompatSigned = 0x01;
inline constexpr std::size_t kMaxPayloadBytes = 255;
inline constexpr std::size_t kMaxFrameBytes =
    kHeaderBytesV2 + kMaxPayloadBytes + kCrcBytes + kSignatureBytes;  // 280

constexpr bool is_stx(std::uint8_t b) { return b == kStxV1 || b == kStxV2; }

// Message ids and CRC_EXTRA of the IMU messages.
inline constexpr std::uint32_t kMsgHeartbeat = 0;
inline constexpr std::uint32_t kMsgScaledImu = 26;   // IMU 0, CRC_EXTRA 170
inline constexpr std::uint32_t kMsgRawImu = 27;      // CRC_EXTRA 144
inline constexpr std::uint32_t kMsgHighresImu = 105; // CRC_EXTRA 93
inline constexpr std::uint32_t kMsgScaledImu2 = 116; // IMU 1, CRC_EXTRA 76
inline constexpr std::uint32_t kMsgScaledImu3 = 129; // IMU 2, CRC_EXTRA 46

// HIGHRES_IMU (105), 63 bytes: uint64 time_usec [us]; float xacc,yacc,zacc [m/s^2];
// xgyro,ygyro,zgyro [rad/s]; xmag,ymag,zmag [gauss]; abs_pressure, diff_pressure [hPa],
// pressure_alt [m], temperature [degC]; uint16 fields_updated; ext: uint8 id.
namespace highres_imu {
inline constexpr std::size_t kTimeUsec = 0;
inline constexpr std::size_t kAccel = 8;   // 3 x float, m/s^2
inline constexpr std::size_t kGyro = 20;   // 3 x float, rad/s
inline constexpr std::size_t kMag = 32;    // 3 x float, gauss
inline constexpr std::size_t kTemperature = 56;
inline constexpr std::size_t kFieldsUpdated = 60;
inline constexpr std::size_t kId = 62;
inline constexpr std::size_t kBytes = 63;
inline constexpr std::uint16_t kAccelUpdated = 0x0007;  // HIGHRES_IMU_UPDATED_XACC|YACC|ZACC
inline constexpr std::uint16_t kGyroUpdated = 0x0038;
inline constexpr std::uint16_t kMagUpdated = 0x01C0;
inline constexpr std::uint16_t kTemperatureUpdated = 0x1000;  // HIGHRES_IMU_UPDATED_TEMPERATURE
inline constexpr std::uint16_t kAllUpdated = 0xFFFF;
}  // namespace highres_imu

// SCALED_IMU / SCALED_IMU2 / SCALED_IMU3 (26/116/129), 24 bytes: uint32 time_boot_ms [ms];
// int16 xacc,yacc,zacc [mG]; xgyro,ygyro,zgyro [mrad/s]; xmag,ymag,zmag [mgauss];
// ext: int16 temperature [cdegC] (0: not provided; a sensor at 0 degC sends 1).
namespace scaled_imu {
inline constexpr std::size_t kTimeBootMs = 0;
inline constexpr std::size_t kAccel = 4;
inline constexpr std::size_t kGyro = 10;
inline constexpr std::size_t kMag = 16;
inline constexpr std::size_t kTemperature = 22;
inline constexpr std::size_t kBytes = 24;
}  // namespace scaled_imu

// RAW_IMU (27), 29 bytes: uint64 time_usec [us]; int16 xacc,yacc,zacc, xgyro,ygyro,zgyro,
// xmag,ymag,zmag [raw, scale from configuration]; ext: uint8 id; int16 temperature [cdegC].
namespace raw_imu {
inline constexpr std::size_t kTimeUsec = 0;
inline constexpr std::size_t kAccel = 8;
inline constexpr std::size_t kGyro = 14;
inline constexpr std::size_t kMag = 20;
inline constexpr std::size_t kId = 26;
inline constexpr std::size_t kTemperature = 27;
inline constexpr std::size_t kBytes = 29;
}  // namespace raw_imu

// The int16 temperature of SCALED_IMU* and RAW_IMU: 0 means the IMU gives none.
inline constexpr double kDegCPerCentiDegC = 0.01;
inline constexpr std::int16_t kNoTemperature = 0;

// Wire units to SI.
inline constexpr double kMps2PerMilliG = 9.80665e-3;       // mG -> m/s^2
inline constexpr double kRadpsPerMilliRadps = 1e-3;        // mrad/s -> rad/s
inline constexpr double kMicroteslaPerMilligauss = 0.1;    // mgauss -> uT
inline constexpr double kMicroteslaPerGauss = 100.0;       // gauss -> uT

// One row of the message table: what the framer needs to verify a frame it does not decode.
struct MessageInfo {
  std::uint32_t id;
  std::uint8_t crc_extra;
  std::uint8_t min_length;  // base fields (v1 length)
  std::uint8_t max_length;  // with extensions (v2 untruncated length)
};

// The messages of common.xml (sorted by id), so that a stream's other traffic (HEARTBEAT,
// ATTITUDE, ...) is verified and skipped whole rather than rescanned as noise.
const MessageInfo* find_common_message(std::uint32_t id);
std::size_t common_message_count();
const MessageInfo* common_messages();

}  // namespace imucal::protocol::mavlink
