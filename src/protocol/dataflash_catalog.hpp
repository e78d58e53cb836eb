// What a DataFlash log says about itself, and the samples its records give: the part of the
// binary (.bin) and the text (.log) decoders that does not depend on how a record is stored.
//
// FMT defines a message type (name, format characters, column labels); the catalog finds the
// columns it reads (TimeUS, I, GyrX.., AccX.., T, GH, AH; MagX.., Health; FmtType, UnitIds,
// MultIds; Id, Label, Mult). FMTU, UNIT and MULT give each column its unit and multiplier, and
// IMU and MAG records become samples in SI units, of the instances the options choose. The
// sources table counts every IMU and MAG instance for describe_sources(). The batch sampler's
// ISBH and ISBD go to DataflashBatchSampler.
//
// Sized at construction; nothing here allocates or throws while decoding.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "protocol/dataflash_batch_sampler.hpp"
#include "protocol/dataflash_format.hpp"
#include "protocol/dataflash_options.hpp"
#include "protocol/decoder_counters.hpp"
#include "protocol/sample_sink.hpp"

namespace imucal::protocol {

// One record's columns, however the log stores them.
class DataflashRecord {
 public:
  // A numeric column. Format characters c, C, e, E and L come scaled (×0.01, ×1e-7), as
  // ArduPilot documents their values; every other one as stored.
  virtual double number(std::size_t column) const noexcept = 0;
  // A Q column (TimeUS), exactly.
  virtual std::uint64_t unsigned_integer(std::size_t column) const noexcept = 0;
  // A string column (n, N, Z), without its padding.
  virtual std::string_view text(std::size_t column) const noexcept = 0;
  // An `a` column (int16[32]); false when the record does not hold 32 integers there.
  virtual bool int16_array(std::size_t column, std::array<std::int16_t, 32>& out) const noexcept = 0;

 protected:
  DataflashRecord() = default;
  DataflashRecord(const DataflashRecord&) = default;
  DataflashRecord& operator=(const DataflashRecord&) = default;
  ~DataflashRecord() = default;
};

class DataflashCatalog {
 public:
  static constexpr std::size_t kMaxColumns = 32;
  static constexpr std::size_t kMaxSources = 16;
  static constexpr int kNoColumn = -1;
  static constexpr std::size_t kAnyLength = static_cast<std::size_t>(-1);

  enum class Role : std::uint8_t { kNone, kImu, kMag, kFormatUnits, kUnit, kMult, kBatchHeader, kBatchData };

  // One message type as its FMT (and FMTU) describe it.
  struct Layout {
    bool defined = false;
    std::uint8_t length = 0;  // whole binary message, header included
    std::array<char, dataflash::kNameBytes + 1> name{};
    std::array<char, dataflash::kFormatBytes + 1> format{};
    std::size_t columns = 0;
    std::array<std::uint8_t, kMaxColumns> offset{};  // in the binary message, from its start
    std::array<char, kMaxColumns> unit{};             // FMTU ids; 0 until FMTU came
    std::array<char, kMaxColumns> mult{};
    bool has_units = false;
    Role role = Role::kNone;
    int instance = 0;  // from the name's digit (IMU2 = 1), when there is no "I" column
    // columns of the fields the catalog reads
    int time_us = kNoColumn, instance_column = kNoColumn, temperature = kNoColumn;
    std::array<int, 3> gyro{kNoColumn, kNoColumn, kNoColumn};
    std::array<int, 3> accel{kNoColumn, kNoColumn, kNoColumn};
    std::array<int, 3> mag{kNoColumn, kNoColumn, kNoColumn};
    int gyro_healthy = kNoColumn, accel_healthy = kNoColumn, mag_healthy = kNoColumn;
    int format_type = kNoColumn, unit_ids = kNoColumn, mult_ids = kNoColumn;  // FMTU
    int id = kNoColumn, label = kNoColumn, mult_value = kNoColumn;            // UNIT, MULT
  };

  explicit DataflashCatalog(const DataflashOptions& options);

  void reset() noexcept;

  // An FMT: defines `type`. `labels` are comma-separated (spaces around them are ignored).
  // The format's fields must fill exactly `length` bytes, the whole binary message (the binary
  // form frames by it); kAnyLength does not check it (the text form has no use for it). A
  // format that cannot be read is counted as malformed.
  // FMT describing itself (type 128) is ignored: its layout is fixed.
  void define(std::uint8_t type, std::size_t length, std::string_view name, std::string_view format,
              std::string_view labels, DecoderCounters& counters) noexcept;

  const Layout& layout(std::uint8_t type) const noexcept { return (*layouts_)[type]; }
  // The type whose FMT has this name, or -1.
  int find(std::string_view name) const noexcept;

  // A record of type `type` (defined): FMTU, UNIT and MULT update the description, IMU and
  // MAG give samples; anything else is ignored.
  void on_record(std::uint8_t type, const DataflashRecord& record, SampleSink& sink,
                 DecoderCounters& counters) noexcept;

  // [{"message", "instance", "records", "first_time_s", "last_time_s", "rate_hz", "used"}]
  nlohmann::json describe_sources() const;

 private:
  enum class Quantity : std::uint8_t { kRate, kSpecificForce, kField, kTemperature };

  struct Source {
    std::uint8_t type = 0;
    int instance = 0;
    bool used = false;
    std::uint64_t records = 0;
    std::uint64_t first_us = 0;
    std::uint64_t last_us = 0;
  };

  void on_format_units(const Layout& layout, const DataflashRecord& record,
                       DecoderCounters& counters) noexcept;
  void on_unit(const Layout& layout, const DataflashRecord& record, DecoderCounters& counters) noexcept;
  void on_mult(const Layout& layout, const DataflashRecord& record, DecoderCounters& counters) noexcept;
  void on_sensor(std::uint8_t type, const Layout& layout, const DataflashRecord& record,
                 SampleSink& sink, DecoderCounters& counters) noexcept;
  // Factor from a column's number() to the SI unit of `quantity` (rad/s, m/s², µT, °C); 0 if
  // the log names a unit the catalog does not know for it.
  double si_factor(const Layout& layout, int column, Quantity quantity) const noexcept;
  Source* source(std::uint8_t type, int instance) noexcept;

  DataflashOptions options_;
  std::unique_ptr<std::array<Layout, 256>> layouts_;
  std::unique_ptr<std::array<std::array<char, dataflash::kLabelsBytes + 1>, 256>> unit_labels_;
  std::array<double, 256> multipliers_{};  // MULT: id -> factor
  std::array<bool, 256> multiplier_defined_{};
  std::array<Source, kMaxSources> sources_{};
  std::size_t source_count_ = 0;
  DataflashBatchSampler batches_;  // ISBH, ISBD
};

}  // namespace imucal::protocol
