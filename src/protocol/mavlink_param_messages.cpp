#include "protocol/mavlink_param_messages.hpp"

#include <algorithm>

#include "protocol/byte_order.hpp"

namespace imucal::protocol::mavlink {
namespace {

void store_param_id(std::uint8_t* out, std::string_view id) {
  const std::size_t n = std::min(id.size(), kParamIdBytes);
  std::copy_n(id.begin(), n, out);  // the rest stays 0: NUL-padded
}

}  // namespace

std::optional<ParamValue> parse_param_value(std::span<const std::uint8_t> payload) {
  std::array<std::uint8_t, 25> p{};
  if (payload.size() > p.size()) return std::nullopt;
  std::copy(payload.begin(), payload.end(), p.begin());
  ParamValue v;
  v.value = bytes::load_f32_le(p.data());
  v.bits = bytes::load_u32_le(p.data());
  v.count = bytes::load_u16_le(p.data() + 4);
  v.index = bytes::load_u16_le(p.data() + 6);
  const char* id = reinterpret_cast<const char*>(p.data() + 8);
  v.id.assign(id, std::find(id, id + kParamIdBytes, '\0'));
  v.type = p[24];
  return v;
}

double param_number(const ParamValue& v, bool bytewise) {
  if (!bytewise) return v.value;
  switch (v.type) {
    case 1: return static_cast<std::uint8_t>(v.bits);                             // UINT8
    case 2: return static_cast<std::int8_t>(static_cast<std::uint8_t>(v.bits));   // INT8
    case 3: return static_cast<std::uint16_t>(v.bits);                            // UINT16
    case 4: return static_cast<std::int16_t>(static_cast<std::uint16_t>(v.bits)); // INT16
    case 5: return v.bits;                                                        // UINT32
    case 6: return static_cast<std::int32_t>(v.bits);                             // INT32
    default: return v.value;
  }
}

std::array<std::uint8_t, 20> param_request_read_payload(std::uint8_t target_system,
                                                        std::uint8_t target_component,
                                                        std::string_view id) {
  std::array<std::uint8_t, 20> p{};
  bytes::store_u16_le(p.data(), static_cast<std::uint16_t>(-1));  // param_index -1: by name
  p[2] = target_system;
  p[3] = target_component;
  store_param_id(p.data() + 4, id);
  return p;
}

std::array<std::uint8_t, 23> param_set_payload(std::uint8_t target_system,
                                               std::uint8_t target_component, std::string_view id,
                                               float value) {
  std::array<std::uint8_t, 23> p{};
  bytes::store_f32_le(p.data(), value);
  p[4] = target_system;
  p[5] = target_component;
  store_param_id(p.data() + 6, id);
  p[22] = kParamTypeReal32;
  return p;
}

}  // namespace imucal::protocol::mavlink
