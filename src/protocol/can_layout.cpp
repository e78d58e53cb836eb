#include "protocol/can_layout.hpp"

#include <nlohmann/json.hpp>

#include "imucal/core/error.hpp"
#include "core/imu_sample.hpp"
#include "protocol/can_frame.hpp"
#include "protocol/layout_lookup.hpp"
#include "core/option_reader.hpp"
#include "protocol/physical_unit.hpp"

namespace imucal::protocol {

namespace {

std::optional<CanLayout::Target> parse_target(const std::string& s) {
  static constexpr const char* kSensors[] = {"gyro", "accel", "mag"};
  for (int sensor = 0; sensor < 3; ++sensor) {
    for (int axis = 0; axis < 3; ++axis) {
      if (s == std::string(kSensors[sensor]) + "_" + "xyz"[axis]) return CanLayout::Target{sensor, axis};
    }
  }
  return std::nullopt;
}

BitField read_bits(OptionReader& r, std::size_t max_bits) {
  BitField b;
  if (!r.has("start_bit") || !r.has("length")) r.fail("start_bit", "start_bit and length are required");
  b.start_bit = static_cast<std::uint16_t>(r.get_integer("start_bit", 0, 0, static_cast<std::int64_t>(max_bits) - 1));
  b.length = static_cast<std::uint8_t>(r.get_integer("length", 1, 1, 64));
  b.byte_order = r.get_choice("byte_order", "little_endian", {"little_endian", "big_endian"}) == "big_endian"
                     ? ByteOrder::kBigEndian
                     : ByteOrder::kLittleEndian;
  if (bytes_needed(b) * 8 > max_bits) r.fail("start_bit", "field runs past the end of the frame");
  return b;
}

}  // namespace

CanLayout CanLayout::from_json(const nlohmann::json& j, std::string_view source) {
  OptionReader r(j, std::string(source));
  CanLayout layout;
  read_layout_identity(r, layout.name, layout.description);
  layout.publish = r.get_choice("publish", "when_complete", {"when_complete", "each_message"}) == "each_message"
                       ? Publish::kEachMessage
                       : Publish::kWhenComplete;
  const nlohmann::json* messages = r.raw("messages");
  if (messages == nullptr || !messages->is_array() || messages->empty()) {
    r.fail("messages", "expected a non-empty array");
  }
  std::array<std::array<int, 3>, 3> mapped{};
  for (std::size_t mi = 0; mi < messages->size(); ++mi) {
    OptionReader m((*messages)[mi], r.key_path("messages") + "[" + std::to_string(mi) + "]");
    Message msg;
    msg.name = m.get_string("name", "");
    if (msg.name.empty()) m.fail("name", "required");
    msg.extended = m.get_bool("extended", false);
    const auto id = m.get_optional_integer("id", 0, msg.extended ? kCanEffMask : kCanSffMask);
    if (!id) m.fail("id", "required");
    msg.id = static_cast<std::uint32_t>(*id);
    const bool fd = m.get_bool("fd", false);
    const std::size_t max_bytes = fd ? kCanFdMaxDataBytes : kCanMaxDataBytes;
    msg.min_length = static_cast<std::uint8_t>(m.get_integer("length", 0, 0, static_cast<std::int64_t>(max_bytes)));
    (void)m.get_string("description", "");
    const nlohmann::json* signals = m.raw("signals");
    if (signals == nullptr || !signals->is_array()) m.fail("signals", "expected an array");
    for (std::size_t si = 0; si < signals->size(); ++si) {
      OptionReader s((*signals)[si], m.key_path("signals") + "[" + std::to_string(si) + "]");
      Signal sig;
      sig.name = s.get_string("name", "");
      (void)s.get_string("description", "");
      sig.bits = read_bits(s, max_bytes * 8);
      msg.min_length = static_cast<std::uint8_t>(std::max<std::size_t>(msg.min_length, bytes_needed(sig.bits)));
      const std::string role = s.get_choice("role", "value", {"value", "counter"});
      sig.is_signed = s.get_bool("signed", false);
      sig.factor = s.get_number("factor", 1.0, -1e12, 1e12);
      sig.offset = s.get_number("offset", 0.0, -1e12, 1e12);
      sig.unit = s.get_string("unit", "");
      const double sign = s.get_number("sign", 1.0, -1.0, 1.0);
      if (sign != 1.0 && sign != -1.0) s.fail("sign", "expected 1 or -1");
      const std::string maps_to = s.get_string("maps_to", "");
      if (role == "counter") {
        if (msg.counter) s.fail("role", "a message has at most one counter");
        msg.counter = sig.bits;
      }
      if (!maps_to.empty()) {
        sig.target = parse_target(maps_to);
        if (!sig.target) s.fail("maps_to", "expected gyro_x..gyro_z, accel_x..accel_z or mag_x..mag_z");
        if (sig.bits.length > 32) s.fail("length", "a measured signal has at most 32 bits");
        if (sig.factor == 0.0) s.fail("factor", "must not be 0");
        const auto quantity = static_cast<Quantity>(sig.target->sensor);
        const auto factor = si_per_unit(quantity, sig.unit);
        if (!factor) s.fail("unit", "unknown unit \"" + sig.unit + "\" for " + maps_to);
        sig.si_per_unit = *factor * sign;
        if (mapped[sig.target->sensor][sig.target->axis]++ != 0) s.fail("maps_to", maps_to + " is mapped twice");
      }
      s.finish();
      msg.signals.push_back(std::move(sig));
    }
    for (const auto& other : layout.messages) {
      if (other.id == msg.id && other.extended == msg.extended) m.fail("id", "duplicate id");
    }
    m.finish();
    layout.messages.push_back(std::move(msg));
  }
  static constexpr const char* kSensorNames[] = {"gyro", "accel", "mag"};
  for (int sensor = 0; sensor < 3; ++sensor) {
    const int axes = mapped[sensor][0] + mapped[sensor][1] + mapped[sensor][2];
    if (axes == 3) layout.sensors |= static_cast<std::uint8_t>(1u << sensor);
    if (axes != 0 && axes != 3) {
      r.fail("messages", std::string(kSensorNames[sensor]) + " is mapped on only some of its axes");
    }
  }
  if (layout.sensors == 0) r.fail("messages", "no sensor is mapped (maps_to)");
  r.finish();
  static_assert(ImuSample::kGyro == 1 && ImuSample::kAccel == 2 && ImuSample::kMag == 4);
  return layout;
}

CanLayout CanLayout::load(std::string_view name_or_path) {
  const auto path = find_layout_file("can", name_or_path);
  return from_json(read_json_file(path), path.string());
}

void CanLayout::override_ids(const nlohmann::json& ids, std::string_view context) {
  OptionReader r(ids, std::string(context));
  for (auto& m : messages) {
    if (auto id = r.get_optional_integer(m.name, 0, m.extended ? kCanEffMask : kCanSffMask)) {
      m.id = static_cast<std::uint32_t>(*id);
    }
  }
  r.finish();
}

}  // namespace imucal::protocol
