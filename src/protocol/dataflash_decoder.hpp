// Decoder for ArduPilot DataFlash binary logs (.bin; layout in dataflash_format.hpp and
// protocols/dataflash/README.md).
//
// Everything is read through the log's own description: FMT gives each message's length and
// columns, FMTU each column's unit and multiplier, UNIT and MULT what those ids mean. The IMU
// comes from the IMU messages (GyrX..AccZ, T; IMU2/IMU3 or the "I" column for the instance), the
// magnetometer from MAG (MagX..). Samples carry TimeUS. Axes are ArduPilot's body frame, FRD
// (x forward, y right, z down), as logged.
//
// DataFlash has no checksum: a message counts only when the next one's start marker follows it
// (or the file ends), so a corrupt length cannot make up samples.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "protocol/dataflash_format.hpp"
#include "protocol/dataflash_options.hpp"
#include "protocol/stream_decoder.hpp"

namespace imucal::protocol {

class DataflashDecoder final : public StreamDecoder {
 public:
  static constexpr std::size_t kMaxColumns = 32;
  static constexpr std::size_t kMaxSources = 16;

  explicit DataflashDecoder(const DataflashOptions& options = {});

  // [{"message", "instance", "records", "first_time_s", "last_time_s", "rate_hz", "used"}]
  nlohmann::json describe_sources() const override;

 private:
  enum class Role : std::uint8_t { kNone, kImu, kMag, kFormatUnits, kUnit, kMult };
  enum class Quantity : std::uint8_t { kRate, kSpecificForce, kField, kTemperature };
  static constexpr int kNoColumn = -1;

  // One message type as its FMT (and FMTU) describe it.
  struct Layout {
    bool defined = false;
    std::uint8_t length = 0;  // whole message, header included
    std::array<char, dataflash::kNameBytes + 1> name{};
    std::array<char, dataflash::kFormatBytes + 1> format{};
    std::size_t columns = 0;
    std::array<std::uint8_t, kMaxColumns> offset{};  // from the message start
    std::array<char, kMaxColumns> unit{};             // FMTU ids; 0 until FMTU came
    std::array<char, kMaxColumns> mult{};
    bool has_units = false;
    Role role = Role::kNone;
    int instance = 0;  // from the name's digit (IMU2 = 1), when there is no "I" column
    // columns of the fields the decoder reads
    int time_us = kNoColumn, instance_column = kNoColumn, temperature = kNoColumn;
    std::array<int, 3> gyro{kNoColumn, kNoColumn, kNoColumn};
    std::array<int, 3> accel{kNoColumn, kNoColumn, kNoColumn};
    std::array<int, 3> mag{kNoColumn, kNoColumn, kNoColumn};
    int gyro_healthy = kNoColumn, accel_healthy = kNoColumn, mag_healthy = kNoColumn;
    int format_type = kNoColumn, unit_ids = kNoColumn, mult_ids = kNoColumn;  // FMTU
    int id = kNoColumn, label = kNoColumn, mult_value = kNoColumn;            // UNIT, MULT
  };

  struct Source {
    std::uint8_t type = 0;
    int instance = 0;
    bool used = false;
    std::uint64_t records = 0;
    std::uint64_t first_us = 0;
    std::uint64_t last_us = 0;
  };

  ParseResult parse(const Window& window, SampleSink& sink) noexcept override;
  void on_reset() noexcept override;

  void on_format(const std::uint8_t* message) noexcept;
  void on_format_units(const Layout& layout, const std::uint8_t* message) noexcept;
  void on_unit(const Layout& layout, const std::uint8_t* message) noexcept;
  void on_mult(const Layout& layout, const std::uint8_t* message) noexcept;
  void on_sensor(std::uint8_t type, const Layout& layout, const std::uint8_t* message,
                 SampleSink& sink) noexcept;
  // Column `column` of a message as a number in the unit its FMTU names (multiplier applied).
  double value(const Layout& layout, const std::uint8_t* message, int column) const noexcept;
  // Factor from a column's value() to the SI unit of `quantity` (rad/s, m/s², µT, °C); 0 if
  // the log names a unit this decoder does not know for it.
  double si_factor(const Layout& layout, int column, Quantity quantity) const noexcept;
  Source* source(std::uint8_t type, int instance) noexcept;

  DataflashOptions options_;
  std::unique_ptr<std::array<Layout, 256>> layouts_;
  std::unique_ptr<std::array<std::array<char, dataflash::kLabelsBytes + 1>, 256>> unit_labels_;
  std::array<double, 256> multipliers_{};  // MULT: id -> factor
  std::array<bool, 256> multiplier_defined_{};
  std::array<Source, kMaxSources> sources_{};
  std::size_t source_count_ = 0;
};

}  // namespace imucal::protocol
