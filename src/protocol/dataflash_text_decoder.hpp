// Decoder for ArduPilot DataFlash logs in their text form (.log, as Mission Planner writes
// them and pymavlink's DFReader_text reads them; protocols/dataflash/README.md, "Text form").
//
// One message a line, comma-separated, the message name first:
//   FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format,Columns
//   FMT, <type>, <length>, <NAME>, <format characters>, <column>,<column>,...
//   IMU, 265678654, 0, -0.00775, ...
// Values are printed as ArduPilot documents them: c, C, e, E and L already scaled. FMTU, UNIT
// and MULT lines give units and multipliers as in the binary form, and the same catalog
// (dataflash_catalog.hpp) turns IMU and MAG records into the same samples as the binary
// decoder's: SI units, FRD axes, TimeUS, the instances of the same options.
//
// Lines end in "\n" or "\r\n"; blanks around fields are ignored. Counted, and nothing else
// lost: a line longer than kMaxLineBytes (oversize), a name without FMT (unknown), a record with
// the wrong number of fields or a field that is not a number (malformed).
#pragma once

#include <cstdint>
#include <span>

#include "protocol/dataflash_catalog.hpp"
#include "protocol/dataflash_options.hpp"
#include "protocol/line_decoder.hpp"

namespace imucal::protocol {

class DataflashTextDecoder final : public LineDecoder {
 public:
  static constexpr std::size_t kMaxLineBytes = 4096;

  explicit DataflashTextDecoder(const DataflashOptions& options = {});

  // [{"message", "instance", "records", "first_time_s", "last_time_s", "rate_hz", "used"}]
  nlohmann::json describe_sources() const override;

  // True when the first line that is not blank is an FMT line (`FMT, 128, 89, FMT, BBnNZ, ...`
  // or any other type's): how `--protocol auto` knows a text log.
  static bool looks_like_log(std::span<const std::uint8_t> head) noexcept;

 private:
  void on_line(std::string_view line, std::int64_t arrival_ns, SampleSink& sink) noexcept override;
  void on_line_reset() noexcept override { catalog_.reset(); }
  void on_format(std::string_view fields) noexcept;

  DataflashCatalog catalog_;
};

}  // namespace imucal::protocol
