// A declarative CAN signal layout (protocols/can/*.json): which frames carry which
// measurement, where, and how to scale it, so that a CAN IMU is supported by writing a
// layout rather than code. Format documented in protocols/can/README.md.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "protocol/can_bits.hpp"

namespace imucal::protocol {

struct CanLayout {
  // Destination of a measured signal: sensor (0 gyro, 1 accel, 2 mag) and body axis (0..2).
  struct Target {
    int sensor = -1;
    int axis = -1;
  };

  struct Signal {
    std::string name;
    BitField bits;
    bool is_signed = false;
    double factor = 1.0;     // physical = raw * factor + offset, in `unit`
    double offset = 0.0;
    std::string unit;
    double si_per_unit = 1.0;  // from `unit` for the target's quantity, times `sign`
    std::optional<Target> target;  // absent: documented only (status, temperature, crc)
  };

  struct Message {
    std::string name;
    std::uint32_t id = 0;
    bool extended = false;
    std::uint8_t min_length = 0;  // payload bytes the signals need (or "length" if larger)
    std::vector<Signal> signals;
    std::optional<BitField> counter;  // rolling counter
  };

  enum class Publish { kWhenComplete, kEachMessage };

  std::string name;
  std::string description;
  std::vector<Message> messages;
  Publish publish = Publish::kWhenComplete;
  std::uint8_t sensors = 0;  // ImuSample::Present bits the layout maps all three axes for

  // Throws ConfigError("SOURCE: key: ...") for a missing or wrong key, a signal outside its
  // frame, a sensor mapped on only some axes, duplicate ids.
  static CanLayout from_json(const nlohmann::json& layout, std::string_view source);
  // By name (protocols/can/NAME.json, see layout_lookup.hpp) or path.
  static CanLayout load(std::string_view name_or_path);

  // Replaces message ids by message name, e.g. {"TX1": "0x70"} for an MM5.10 on other ids.
  void override_ids(const nlohmann::json& ids, std::string_view context);
};

}  // namespace imucal::protocol
