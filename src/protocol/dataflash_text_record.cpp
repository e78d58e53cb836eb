#include "protocol/dataflash_text_record.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cmath>

#include <fast_float/fast_float.h>

namespace imucal::protocol {

namespace dataflash_text {

std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

void split_first(std::string_view line, std::string_view& first, std::string_view& rest) noexcept {
  const std::size_t comma = line.find(',');
  first = trim(line.substr(0, comma));
  rest = comma == std::string_view::npos ? std::string_view{} : line.substr(comma + 1);
}

bool parse_integer(std::string_view text, std::int64_t& value) noexcept {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  return ec == std::errc{} && ptr == end;
}

bool parse_unsigned(std::string_view text, std::uint64_t& value) noexcept {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  return ec == std::errc{} && ptr == end;
}

}  // namespace dataflash_text

namespace {

bool is_string_column(char type) { return type == 'n' || type == 'N' || type == 'Z' || type == 'a'; }

template <typename Float>
bool parse_float(std::string_view text, Float& value) {
  const char* end = text.data() + text.size();
  const fast_float::from_chars_result r = fast_float::from_chars(text.data(), end, value);
  return r.ec == std::errc{} && r.ptr == end;
}

}  // namespace

DataflashTextRecord::Parse DataflashTextRecord::parse(const DataflashCatalog::Layout& layout,
                                                      std::string_view fields) noexcept {
  const std::size_t columns = layout.columns;
  std::size_t tokens = fields.empty() && columns == 0 ? 0 : 1;
  for (const char c : fields) tokens += c == ',' ? 1 : 0;
  // The one string column that may hold commas, if the line has more fields than columns.
  std::size_t glued = columns;
  if (tokens > columns) {
    for (std::size_t c = 0; c < columns; ++c) {
      if (!is_string_column(layout.format[c])) continue;
      if (glued != columns) return Parse::kFieldCount;  // two candidates: ambiguous
      glued = c;
    }
    if (glued == columns) return Parse::kFieldCount;
  } else if (tokens < columns) {
    return Parse::kFieldCount;
  }
  const std::size_t surplus = tokens - columns;
  for (std::size_t c = 0; c < columns; ++c) {
    std::size_t end = fields.find(',');
    if (c == glued) {
      for (std::size_t k = 0; k < surplus; ++k) end = fields.find(',', end + 1);
    }
    texts_[c] = dataflash_text::trim(fields.substr(0, end));
    fields = end == std::string_view::npos ? std::string_view{} : fields.substr(end + 1);
    if (!parse_column(layout.format[c], c)) return Parse::kNumber;
  }
  return Parse::kOk;
}

bool DataflashTextRecord::parse_column(char type, std::size_t column) noexcept {
  const std::string_view text = texts_[column];
  numbers_[column] = std::nan("");
  unsigned_[column] = 0;
  switch (type) {
    case 'n': case 'N': case 'Z': case 'a':
      return true;
    case 'Q': {
      std::uint64_t u = 0;
      if (!dataflash_text::parse_unsigned(text, u)) return false;
      unsigned_[column] = u;
      numbers_[column] = static_cast<double>(u);
      return true;
    }
    case 'f': {
      // A float32 in the log: the printed digits name it (Mission Planner prints fewer than
      // round-trip, pymavlink enough), and read as float it is the logged value again.
      float f = 0.0f;
      if (!parse_float(text, f)) return false;
      numbers_[column] = static_cast<double>(f);
      return true;
    }
    case 'd': case 'c': case 'C': case 'e': case 'E': case 'L':
      return parse_float(text, numbers_[column]);
    default: {
      std::int64_t i = 0;
      if (!dataflash_text::parse_integer(text, i)) return false;
      numbers_[column] = static_cast<double>(i);
      return true;
    }
  }
}

bool DataflashTextRecord::int16_array(std::size_t column, std::array<std::int16_t, 32>& out) const noexcept {
  std::string_view text = texts_[column];
  if (text.size() < 2 || text.front() != '[' || text.back() != ']') return false;
  text = text.substr(1, text.size() - 2);
  for (std::size_t k = 0; k < out.size(); ++k) {
    while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
    const std::size_t end = std::min(text.find_first_of(" \t"), text.size());
    std::int64_t v = 0;
    if (!dataflash_text::parse_integer(text.substr(0, end), v) || v < INT16_MIN || v > INT16_MAX) return false;
    out[k] = static_cast<std::int16_t>(v);
    text.remove_prefix(end);
  }
  return dataflash_text::trim(text).empty();
}

}  // namespace imucal::protocol
