#include "protocol/csv_line_decoder.hpp"

#include <cstring>

#include <nlohmann/json.hpp>

#include "imucal/core/error.hpp"
#include "core/option_reader.hpp"

namespace imucal::protocol {

namespace {
constexpr std::string_view kTimeCell = "0,";
constexpr std::string_view kTimeColumn = "time_ns,";
}  // namespace

CsvLineOptions CsvLineOptions::from_json(const nlohmann::json& options) {
  OptionReader r(options, "csv");
  CsvLineOptions o;
  o.header = r.get_string("header", "");
  o.max_line_bytes = static_cast<std::size_t>(r.get_integer("max_line_bytes", 1024, 16, 65536));
  r.finish();
  if (!o.header.empty()) {
    CsvLineDecoder probe(o);  // validates the header the same way the decoder adopts it
    (void)probe;
  }
  return o;
}

CsvLineDecoder::CsvLineDecoder(const CsvLineOptions& options)
    : LineDecoder(options.max_line_bytes),
      options_(options),
      row_(std::make_unique<char[]>(options.max_line_bytes + kTimeCell.size())) {
  error_.reserve(512);
  if (!options_.header.empty()) {
    if (!adopt_header(options_.header)) {
      throw ConfigError("csv.header: " + error_);
    }
    configured_ = true;
  }
}

void CsvLineDecoder::on_line_reset() noexcept {
  if (!configured_) have_map_ = false;
}

bool CsvLineDecoder::adopt_header(std::string_view line) noexcept {
  io::CsvColumnMap map;
  if (io::CsvColumnMap::try_from_header(line, map, error_)) {
    map_ = std::move(map);
    synthetic_time_ = false;
    have_map_ = true;
    return true;
  }
  // A header without a time column: timestamps come from arrival instead. Only at start-up
  // or on a header line, so the copy here is rare.
  if (line.size() + kTimeColumn.size() > options_.max_line_bytes) return false;
  std::memcpy(row_.get(), kTimeColumn.data(), kTimeColumn.size());
  std::memcpy(row_.get() + kTimeColumn.size(), line.data(), line.size());
  std::string ignored;
  if (!io::CsvColumnMap::try_from_header(std::string_view(row_.get(), kTimeColumn.size() + line.size()),
                                         map, ignored)) {
    return false;
  }
  map_ = std::move(map);
  synthetic_time_ = true;
  have_map_ = true;
  return true;
}

void CsvLineDecoder::on_line(std::string_view line, std::int64_t arrival_ns, SampleSink& sink) noexcept {
  if (line.empty()) return;
  if (!have_map_) {
    if (!adopt_header(line)) ++counters_.malformed;
    return;
  }
  std::string_view row = line;
  if (synthetic_time_) {
    std::memcpy(row_.get(), kTimeCell.data(), kTimeCell.size());
    std::memcpy(row_.get() + kTimeCell.size(), line.data(), line.size());
    row = std::string_view(row_.get(), kTimeCell.size() + line.size());
  }
  ImuSample s;
  if (!map_.parse_row(row, s, error_)) {
    // The board restarted and printed its header again.
    if (!configured_ && io::CsvColumnMap::looks_like_header(line) && adopt_header(line)) {
      ++counters_.unknown_messages;
      return;
    }
    ++counters_.malformed;
    return;
  }
  if (s.present == 0) return;
  if (synthetic_time_) s.time_ns = arrival_ns;
  ++counters_.samples;
  sink.on_sample(s);
}

}  // namespace imucal::protocol
