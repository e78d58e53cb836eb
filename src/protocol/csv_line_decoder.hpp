// Decoder for CSV lines over a serial port (an Arduino printing one row per sample). Columns
// and units come from a header line with the names of docs/contracts.md §2 (the x-io Fusion style
// too, see io/csv_column_map.hpp): either configured, or the first line of the stream. A
// header arriving again later (the board restarted) replaces the mapping. When the header has
// no time column, samples carry the arrival time.
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "io/csv_column_map.hpp"
#include "protocol/line_decoder.hpp"

namespace imucal::protocol {

struct CsvLineOptions {
  std::string header;                // configured header line; empty: the stream sends one
  std::size_t max_line_bytes = 1024;

  // Keys: header (string), max_line_bytes. Throws ConfigError naming the key; a configured
  // header that maps no sensor is rejected here.
  static CsvLineOptions from_json(const nlohmann::json& options);
};

class CsvLineDecoder final : public LineDecoder {
 public:
  explicit CsvLineDecoder(const CsvLineOptions& options = {});

 private:
  void on_line(std::string_view line, std::int64_t arrival_ns, SampleSink& sink) noexcept override;
  void on_line_reset() noexcept override;
  bool adopt_header(std::string_view line) noexcept;

  CsvLineOptions options_;
  io::CsvColumnMap map_;
  bool have_map_ = false;
  bool configured_ = false;
  bool synthetic_time_ = false;  // header had no time column: a "0," is put before each row
  std::unique_ptr<char[]> row_;  // row with the synthetic time cell, sized once
  std::string error_;
};

}  // namespace imucal::protocol
