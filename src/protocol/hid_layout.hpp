// A declarative HID input-report layout (protocols/hid/*.json): where a device puts its IMU
// fields in the report hidraw delivers, their integer types, scale, axis mapping and sign, and
// the report's timestamp, so that a HID IMU is supported by writing a layout, not code.
// Format documented in protocols/hid/README.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "protocol/endianness.hpp"

namespace imucal::protocol {

struct HidLayout {
  static constexpr std::size_t kMaxReportBytes = 4096;

  enum class FieldType : std::uint8_t { kU8, kS8, kU16, kS16, kU32, kS32 };

  struct Field {
    std::uint16_t offset = 0;  // byte offset in the report, report id byte included
    FieldType type = FieldType::kS16;
    ByteOrder byte_order = ByteOrder::kLittleEndian;
  };

  struct Axis {
    Field field;
    double sign = 1.0;  // +1 or -1: raw axis direction relative to the body axis
  };

  struct Sensor {
    bool present = false;
    std::array<Axis, 3> axes{};  // body x, y, z
    double si_per_count = 1.0;   // nominal scale, SI units per count
  };

  struct Timestamp {
    bool present = false;
    Field field;
    std::int64_t tick_ns_num = 1;  // one tick = num / den nanoseconds
    std::int64_t tick_ns_den = 1;
  };

  // Per-device calibration read from a feature report, when the transport can fetch it.
  struct Calibration {
    enum class Format : std::uint8_t { kNone, kSony };
    Format format = Format::kNone;
    std::uint8_t feature_report_id = 0;
    std::size_t length = 0;              // bytes, report id included
    bool grouped_gyro = false;           // plus,plus,plus,minus,minus,minus (DS4 Bluetooth)
    std::array<std::uint16_t, 3> gyro_offsets{};   // raw fields in calibration order
    std::array<std::uint16_t, 3> accel_offsets{};
  };

  std::string name;
  std::string description;
  std::uint16_t vid = 0;  // USB ids the layout is meant for (informational, for matching)
  std::vector<std::uint16_t> pids;
  std::optional<std::uint8_t> report_id;  // first byte of every report, when the device numbers them
  std::size_t min_length = 0;             // reports shorter than this are malformed
  std::array<Sensor, 3> sensors{};        // gyro, accel, mag (index = ImuSample bit position)
  Timestamp timestamp;
  Calibration calibration;

  std::uint8_t present_bits() const;

  // Throws ConfigError("SOURCE: key: ...").
  static HidLayout from_json(const nlohmann::json& layout, std::string_view source);
  static HidLayout load(std::string_view name_or_path);
};

constexpr std::size_t field_bytes(HidLayout::FieldType t) {
  return t == HidLayout::FieldType::kU8 || t == HidLayout::FieldType::kS8     ? 1
         : t == HidLayout::FieldType::kU16 || t == HidLayout::FieldType::kS16 ? 2
                                                                              : 4;
}
constexpr bool field_signed(HidLayout::FieldType t) {
  return t == HidLayout::FieldType::kS8 || t == HidLayout::FieldType::kS16 ||
         t == HidLayout::FieldType::kS32;
}

// Reads a field as a signed 64-bit count (the caller checked the report length).
std::int64_t read_field(const std::uint8_t* report, const HidLayout::Field& field);
void write_field(std::uint8_t* report, const HidLayout::Field& field, std::int64_t value);

}  // namespace imucal::protocol
