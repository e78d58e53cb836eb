#include "protocol/mavlink_link_messages.hpp"

#include <algorithm>
#include <cstring>

#include "protocol/byte_order.hpp"
#include "protocol/mavlink_messages.hpp"

namespace imucal::protocol::mavlink {
namespace {

// Copies a received payload into a zeroed buffer of the message's full length.
template <std::size_t kFull>
bool zero_extended(std::span<const std::uint8_t> payload, std::array<std::uint8_t, kFull>& out) {
  if (payload.size() > kFull) return false;
  out.fill(0);
  std::copy(payload.begin(), payload.end(), out.begin());
  return true;
}

}  // namespace

std::string_view command_result_name(std::uint8_t result) {
  switch (static_cast<CommandResult>(result)) {
    case CommandResult::accepted: return "MAV_RESULT_ACCEPTED";
    case CommandResult::temporarily_rejected: return "MAV_RESULT_TEMPORARILY_REJECTED";
    case CommandResult::denied: return "MAV_RESULT_DENIED";
    case CommandResult::unsupported: return "MAV_RESULT_UNSUPPORTED";
    case CommandResult::failed: return "MAV_RESULT_FAILED";
    case CommandResult::in_progress: return "MAV_RESULT_IN_PROGRESS";
    case CommandResult::cancelled: return "MAV_RESULT_CANCELLED";
  }
  return "MAV_RESULT_UNDEFINED";
}

std::optional<Heartbeat> parse_heartbeat(std::span<const std::uint8_t> payload) {
  std::array<std::uint8_t, 9> p{};
  if (!zero_extended(payload, p)) return std::nullopt;
  Heartbeat h;
  h.custom_mode = bytes::load_u32_le(p.data());
  h.type = p[4];
  h.autopilot = p[5];
  h.base_mode = p[6];
  h.system_status = p[7];
  h.mavlink_version = p[8];
  return h;
}

std::optional<CommandAck> parse_command_ack(std::span<const std::uint8_t> payload) {
  std::array<std::uint8_t, 10> p{};
  if (!zero_extended(payload, p)) return std::nullopt;
  CommandAck a;
  a.command = bytes::load_u16_le(p.data());
  a.result = p[2];
  a.target_system = p[8];
  a.target_component = p[9];
  return a;
}

std::array<std::uint8_t, 9> heartbeat_payload(const Heartbeat& h) {
  std::array<std::uint8_t, 9> p{};
  bytes::store_u32_le(p.data(), h.custom_mode);
  p[4] = h.type;
  p[5] = h.autopilot;
  p[6] = h.base_mode;
  p[7] = h.system_status;
  p[8] = h.mavlink_version;
  return p;
}

std::array<std::uint8_t, 33> set_message_interval_payload(std::uint8_t target_system,
                                                          std::uint8_t target_component,
                                                          std::uint32_t message_id,
                                                          double interval_us,
                                                          std::uint8_t confirmation) {
  std::array<std::uint8_t, 33> p{};
  bytes::store_f32_le(p.data() + 0, static_cast<float>(message_id));   // param1
  bytes::store_f32_le(p.data() + 4, static_cast<float>(interval_us));  // param2
  // param3..param6 unused (0); param7 = 0: answer the requester
  bytes::store_u16_le(p.data() + 28, kCmdSetMessageInterval);
  p[30] = target_system;
  p[31] = target_component;
  p[32] = confirmation;
  return p;
}

std::array<std::uint8_t, 6> request_data_stream_payload(std::uint8_t target_system,
                                                        std::uint8_t target_component,
                                                        std::uint8_t stream_id,
                                                        std::uint16_t rate_hz, bool start) {
  std::array<std::uint8_t, 6> p{};
  bytes::store_u16_le(p.data(), rate_hz);
  p[2] = target_system;
  p[3] = target_component;
  p[4] = stream_id;
  p[5] = start ? 1 : 0;
  return p;
}

std::string message_name(std::uint32_t msgid) {
  switch (msgid) {
    case kMsgHighresImu: return "HIGHRES_IMU";
    case kMsgScaledImu: return "SCALED_IMU";
    case kMsgScaledImu2: return "SCALED_IMU2";
    case kMsgScaledImu3: return "SCALED_IMU3";
    case kMsgRawImu: return "RAW_IMU";
    default: return "message " + std::to_string(msgid);
  }
}

}  // namespace imucal::protocol::mavlink
