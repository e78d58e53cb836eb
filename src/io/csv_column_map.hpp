// Which column of a sample CSV holds which field of ImuSample, and in which unit (docs/contracts.md §2).
// Built once from the header line; afterwards parse_row() turns one data row into an ImuSample
// in SI units. It knows nothing about files, so the same map serves SampleCsvReader and decoders
// that receive CSV lines over a serial port.
//
// Recognised header names (case-insensitive, surrounding spaces and double quotes ignored):
//   Contract style     time_s | time_ns (integer)
//                  gyr_{x,y,z}_radps | _dps
//                  acc_{x,y,z}_mps2  | _g          (1 g = 9.80665 m/s^2)
//                  mag_{x,y,z}_uT    | _T | _gauss
//                  temperature_degC  (optional; it rides with the sensors of its row)
//   x-io Fusion    Time (s) | Time (ns)
//                  Gyroscope X (deg/s) | (rad/s)
//                  Accelerometer X (g) | (m/s^2) | (m/s2)
//                  Magnetometer X (uT) | (T) | (gauss)
// Any other column is ignored (listed by ignored_columns()). Units may differ between the three
// axes of one sensor; each cell is converted on its own.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/imu_sample.hpp"

namespace imucal::io {

// the UTF-8 byte order mark some spreadsheet programs write before the header
inline constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

class CsvColumnMap {
 public:
  // Maps nothing: parse_row() fails until a map built from a header is assigned.
  CsvColumnMap() = default;

  // Parses a header line (a trailing '\r' or '\n' and a leading UTF-8 BOM are ignored).
  // Throws InputError("SOURCE: header: ...") naming the offending column when there is no time
  // column, a field appears twice, a sensor has only some of its three axes, or no sensor
  // column is present at all.
  static CsvColumnMap from_header(std::string_view header_line, std::string_view source_name);

  // Same checks without throwing (for decoders that meet a header inside a stream): true and
  // out replaced on success; false, out untouched and error set (no source prefix) otherwise.
  static bool try_from_header(std::string_view header_line, CsvColumnMap& out, std::string& error);

  // True if first_bytes (the start of a stream, ideally at least its first line) begins with a
  // header this class recognises: a time column and at least one sensor column. A first line
  // cut off by the end of first_bytes is judged on its complete fields. Used for protocol
  // auto-detection; allocates, throws nothing but std::bad_alloc.
  static bool looks_like_header(std::string_view first_bytes);

  // Parses one data row (a trailing '\r' or '\n' is ignored) into out: time_ns, the sensor
  // vectors in SI units, and present = the sensors whose three cells are all non-empty. Cells
  // of an absent sensor are set to zero. Columns after the last mapped one are not examined.
  // Returns false and sets error (out then unspecified) for: an empty or malformed time, a
  // sensor triple with some but not all cells empty, a cell that is not a finite number, or a
  // row with fewer columns than the mapped ones need. Does not allocate or throw on success;
  // on failure only building the message allocates. Thread-safe (const, no mutable state).
  bool parse_row(std::string_view line, ImuSample& out, std::string& error) const;

  // OR of ImuSample::Present for the sensors the header provides columns for.
  std::uint8_t sensors() const { return sensors_; }
  // True if the time column holds integer nanoseconds, false for decimal seconds.
  bool time_is_ns() const { return time_is_ns_; }
  // Number of columns named in the header.
  std::size_t column_count() const { return column_names_.size(); }
  // Header names of the columns that map to no ImuSample field, in header order.
  std::vector<std::string> ignored_columns() const;

 private:
  // Slot = one scalar field of ImuSample: time, then gyro xyz, accel xyz, mag xyz, temperature.
  static constexpr int kTimeSlot = 0;
  static constexpr int kSlotCount = 11;
  static constexpr std::int8_t kUnmapped = -1;

  static bool build(std::string_view header_line, bool last_field_may_be_cut, CsvColumnMap& out,
                    std::string& error);
  bool fail(std::size_t column, std::string_view cell, const char* what, std::string& error) const;

  std::vector<std::int8_t> slot_of_column_;       // per header column: slot or kUnmapped
  std::vector<std::string> column_names_;         // as written in the header, for messages
  std::array<double, kSlotCount> to_si_{};        // per slot: factor from the column's unit to SI
  std::array<std::size_t, kSlotCount> column_of_slot_{};
  std::size_t last_mapped_column_ = 0;            // parse_row stops after this column
  std::uint8_t sensors_ = 0;
  bool time_is_ns_ = false;
};

}  // namespace imucal::io
