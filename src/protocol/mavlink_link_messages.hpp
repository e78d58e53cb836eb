// The MAVLink messages a companion component exchanges with an autopilot to ask for a stream,
// and their payloads. Source: the MAVLink common message set (common.xml, minimal.xml) and
// its command protocol. Offsets follow the wire order (fields sorted by size, extensions
// last); docs/device_configuration.md lists every byte the daemon writes.
//
//   HEARTBEAT (0), 9 bytes, CRC_EXTRA 50: uint32 custom_mode; uint8 type, autopilot,
//     base_mode, system_status, mavlink_version.
//   REQUEST_DATA_STREAM (66), 6 bytes, CRC_EXTRA 148: uint16 req_message_rate [Hz];
//     uint8 target_system, target_component, req_stream_id, start_stop.
//   COMMAND_LONG (76), 33 bytes, CRC_EXTRA 152: float param1..param7; uint16 command;
//     uint8 target_system, target_component, confirmation.
//   COMMAND_ACK (77), 3 bytes (10 with extensions), CRC_EXTRA 143: uint16 command;
//     uint8 result; ext: uint8 progress; int32 result_param2; uint8 target_system,
//     target_component.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace imucal::protocol::mavlink {

inline constexpr std::uint32_t kMsgRequestDataStream = 66;
inline constexpr std::uint32_t kMsgCommandLong = 76;
inline constexpr std::uint32_t kMsgCommandAck = 77;

inline constexpr std::uint8_t kCrcExtraHeartbeat = 50;
inline constexpr std::uint8_t kCrcExtraRequestDataStream = 148;
inline constexpr std::uint8_t kCrcExtraCommandLong = 152;
inline constexpr std::uint8_t kCrcExtraCommandAck = 143;

// MAV_CMD_SET_MESSAGE_INTERVAL: param1 message id, param2 interval [us] (-1 off, 0 default),
// param7 response target (0: the requester).
inline constexpr std::uint16_t kCmdSetMessageInterval = 511;

// MAV_TYPE, MAV_AUTOPILOT and MAV_STATE values used here.
inline constexpr std::uint8_t kTypeGcs = 6;
inline constexpr std::uint8_t kTypeOnboardController = 18;
inline constexpr std::uint8_t kAutopilotGeneric = 0;
inline constexpr std::uint8_t kAutopilotArdupilot = 3;
inline constexpr std::uint8_t kAutopilotInvalid = 8;  // not a flight controller
inline constexpr std::uint8_t kAutopilotPx4 = 12;
inline constexpr std::uint8_t kStateActive = 4;
inline constexpr std::uint8_t kMavlinkVersion = 3;  // HEARTBEAT.mavlink_version, always 3

// MAV_DATA_STREAM_RAW_SENSORS: the deprecated stream group that holds the IMU messages.
inline constexpr std::uint8_t kDataStreamRawSensors = 1;

// MAV_COMP_ID_ONBOARD_COMPUTER4: the daemon's default component id (see
// docs/device_configuration.md for why this one).
inline constexpr std::uint8_t kDefaultCompanionComponent = 194;

// MAV_RESULT.
enum class CommandResult : std::uint8_t {
  accepted = 0,
  temporarily_rejected = 1,
  denied = 2,
  unsupported = 3,
  failed = 4,
  in_progress = 5,
  cancelled = 6,
};
// "MAV_RESULT_DENIED", or "MAV_RESULT_<n>" for a value the common set does not define.
std::string_view command_result_name(std::uint8_t result);

struct Heartbeat {
  std::uint32_t custom_mode = 0;
  std::uint8_t type = 0;
  std::uint8_t autopilot = 0;
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = 0;
  std::uint8_t mavlink_version = kMavlinkVersion;
};

struct CommandAck {
  std::uint16_t command = 0;
  std::uint8_t result = 0;
  std::uint8_t target_system = 0;     // 0 when the sender left the extension out
  std::uint8_t target_component = 0;
};

// Payloads as they arrive: MAVLink 2 may truncate trailing zeros, so a short payload is
// zero-extended. Empty when it is longer than the message can be.
std::optional<Heartbeat> parse_heartbeat(std::span<const std::uint8_t> payload);
std::optional<CommandAck> parse_command_ack(std::span<const std::uint8_t> payload);

// Payloads to send, at their full length (the encoder truncates MAVLink 2 payloads).
std::array<std::uint8_t, 9> heartbeat_payload(const Heartbeat& heartbeat);
std::array<std::uint8_t, 33> set_message_interval_payload(std::uint8_t target_system,
                                                          std::uint8_t target_component,
                                                          std::uint32_t message_id,
                                                          double interval_us,
                                                          std::uint8_t confirmation);
std::array<std::uint8_t, 6> request_data_stream_payload(std::uint8_t target_system,
                                                        std::uint8_t target_component,
                                                        std::uint8_t stream_id,
                                                        std::uint16_t rate_hz, bool start);

// "HIGHRES_IMU" for the IMU messages' ids; "message N" otherwise.
std::string message_name(std::uint32_t msgid);

}  // namespace imucal::protocol::mavlink
