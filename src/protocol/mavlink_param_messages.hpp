// The MAVLink parameter protocol's messages, as the daemon reads and sets an autopilot's
// calibration parameters. Source: the MAVLink common message set (common.xml) and the
// parameter protocol. Offsets follow the wire order (fields sorted by size);
// docs/device_configuration.md lists every byte the daemon writes.
//
//   PARAM_REQUEST_READ (20), 20 bytes, CRC_EXTRA 214: int16 param_index (-1: by name);
//     uint8 target_system, target_component; char[16] param_id.
//   PARAM_VALUE (22), 25 bytes, CRC_EXTRA 220: float param_value; uint16 param_count,
//     param_index; char[16] param_id; uint8 param_type.
//   PARAM_SET (23), 23 bytes, CRC_EXTRA 168: float param_value; uint8 target_system,
//     target_component; char[16] param_id; uint8 param_type.
//
// param_id is NUL-padded, and has no NUL when the name is 16 characters long. The daemon writes
// only REAL32 parameters (MAV_PARAM_TYPE_REAL32 = 9), whose value is the float itself. It reads
// integers too (rotations): PX4 copies an integer's bytes into param_value (bytewise encoding),
// ArduPilot converts it to a float (C cast); param_number() undoes either.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace imucal::protocol::mavlink {

inline constexpr std::uint32_t kMsgParamRequestRead = 20;
inline constexpr std::uint32_t kMsgParamValue = 22;
inline constexpr std::uint32_t kMsgParamSet = 23;
inline constexpr std::uint8_t kCrcExtraParamRequestRead = 214;
inline constexpr std::uint8_t kCrcExtraParamValue = 220;
inline constexpr std::uint8_t kCrcExtraParamSet = 168;

inline constexpr std::size_t kParamIdBytes = 16;
inline constexpr std::uint8_t kParamTypeReal32 = 9;

struct ParamValue {
  std::string id;  // without padding
  float value = 0.0f;
  std::uint32_t bits = 0;  // param_value's four bytes
  std::uint8_t type = 0;
  std::uint16_t count = 0;
  std::uint16_t index = 0;
};

// Empty when the payload is longer than the message can be (a short one is zero-extended).
std::optional<ParamValue> parse_param_value(std::span<const std::uint8_t> payload);

// The parameter's number: for an integer type (MAV_PARAM_TYPE 1..6) under bytewise encoding
// the integer in param_value's bytes, otherwise the float.
double param_number(const ParamValue& value, bool bytewise);

// Payloads to send. `id` must be 1 to 16 characters (the caller checks).
std::array<std::uint8_t, 20> param_request_read_payload(std::uint8_t target_system,
                                                        std::uint8_t target_component,
                                                        std::string_view id);
std::array<std::uint8_t, 23> param_set_payload(std::uint8_t target_system,
                                               std::uint8_t target_component, std::string_view id,
                                               float value);

}  // namespace imucal::protocol::mavlink
