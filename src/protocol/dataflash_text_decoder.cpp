#include "protocol/dataflash_text_decoder.hpp"

#include <algorithm>
#include <string_view>

#include <nlohmann/json.hpp>

#include "protocol/dataflash_text_record.hpp"

namespace imucal::protocol {
namespace {

constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";

// The fields of an FMT line after its name: type, length, name, format, then the columns
// (the rest of the line, commas and all).
struct FormatLine {
  std::int64_t type = 0;
  std::int64_t length = 0;
  std::string_view name;
  std::string_view format;
  std::string_view columns;
};

bool parse_format_line(std::string_view fields, FormatLine& out) noexcept {
  std::string_view type, length;
  dataflash_text::split_first(fields, type, fields);
  dataflash_text::split_first(fields, length, fields);
  dataflash_text::split_first(fields, out.name, fields);
  const bool has_format = !fields.empty();
  dataflash_text::split_first(fields, out.format, out.columns);
  return has_format && dataflash_text::parse_integer(type, out.type) && out.type >= 0 &&
         out.type <= 255 && dataflash_text::parse_integer(length, out.length) && !out.name.empty();
}

}  // namespace

DataflashTextDecoder::DataflashTextDecoder(const DataflashOptions& options)
    : LineDecoder(kMaxLineBytes), catalog_(options) {}

void DataflashTextDecoder::on_line(std::string_view line, std::int64_t, SampleSink& sink) noexcept {
  if (line.substr(0, kByteOrderMark.size()) == kByteOrderMark) line.remove_prefix(kByteOrderMark.size());
  std::string_view name, fields;
  dataflash_text::split_first(line, name, fields);
  if (name.empty() && fields.empty()) return;  // a blank line
  if (name == "FMT") {
    on_format(fields);
    return;
  }
  const int type = catalog_.find(name);
  if (type < 0) {
    ++counters_.unknown_messages;
    return;
  }
  const auto t = static_cast<std::uint8_t>(type);
  DataflashTextRecord record;
  if (record.parse(catalog_.layout(t), fields) != DataflashTextRecord::Parse::kOk) {
    ++counters_.malformed;
    return;
  }
  catalog_.on_record(t, record, sink, counters_);
}

void DataflashTextDecoder::on_format(std::string_view fields) noexcept {
  FormatLine f;
  if (!parse_format_line(fields, f)) {
    ++counters_.malformed;
    return;
  }
  catalog_.define(static_cast<std::uint8_t>(f.type), DataflashCatalog::kAnyLength, f.name,
                  f.format, f.columns, counters_);
}

bool DataflashTextDecoder::looks_like_log(std::span<const std::uint8_t> head) noexcept {
  std::string_view text(reinterpret_cast<const char*>(head.data()), head.size());
  if (text.substr(0, kByteOrderMark.size()) == kByteOrderMark) text.remove_prefix(kByteOrderMark.size());
  const std::size_t start = text.find_first_not_of(" \t\r\n");
  if (start == std::string_view::npos) return false;
  text.remove_prefix(start);
  std::string_view line = text.substr(0, std::min(text.find('\n'), kMaxLineBytes));
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::string_view name, fields;
  dataflash_text::split_first(line, name, fields);
  FormatLine f;
  if (name != "FMT" || !parse_format_line(fields, f) || f.format.empty() ||
      f.name.size() > dataflash::kNameBytes || f.format.size() > dataflash::kFormatBytes) {
    return false;
  }
  for (const char c : f.format) {
    if (dataflash::field_bytes(c) == 0) return false;
  }
  return true;
}

nlohmann::json DataflashTextDecoder::describe_sources() const { return catalog_.describe_sources(); }

}  // namespace imucal::protocol
