// One record of a DataFlash text log (`NAME, v1, v2, ...`, see dataflash_text_decoder.hpp),
// split into its columns and parsed as the message's FMT says, for DataflashCatalog.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "protocol/dataflash_catalog.hpp"

namespace imucal::protocol {

namespace dataflash_text {

// `s` without the spaces and tabs around it.
std::string_view trim(std::string_view s) noexcept;

// The first comma-separated field of `line` (trimmed) and what follows its comma (empty when
// there is no comma).
void split_first(std::string_view line, std::string_view& first, std::string_view& rest) noexcept;

// An integer field (no sign for unsigned types); false if `text` is not one whole number.
bool parse_integer(std::string_view text, std::int64_t& value) noexcept;
bool parse_unsigned(std::string_view text, std::uint64_t& value) noexcept;

}  // namespace dataflash_text

class DataflashTextRecord final : public DataflashRecord {
 public:
  enum class Parse : std::uint8_t { kOk, kFieldCount, kNumber };

  // The fields after the name, for a message of `layout`. There must be one per column; a
  // string column (n, N, Z, a) that is the only one of its message takes surplus fields with
  // their commas (text that holds commas). Numbers: integers for b B M h H i I q Q, floats
  // for f (read as the float32 ArduPilot logged), d, and c C e E L (printed scaled).
  Parse parse(const DataflashCatalog::Layout& layout, std::string_view fields) noexcept;

  double number(std::size_t column) const noexcept override { return numbers_[column]; }
  std::uint64_t unsigned_integer(std::size_t column) const noexcept override { return unsigned_[column]; }
  std::string_view text(std::size_t column) const noexcept override { return texts_[column]; }
  // Mission Planner prints an `a` column as "[v0 v1 ... v31]".
  bool int16_array(std::size_t column, std::array<std::int16_t, 32>& out) const noexcept override;

 private:
  bool parse_column(char type, std::size_t column) noexcept;

  std::array<std::string_view, DataflashCatalog::kMaxColumns> texts_{};
  std::array<double, DataflashCatalog::kMaxColumns> numbers_{};
  std::array<std::uint64_t, DataflashCatalog::kMaxColumns> unsigned_{};
};

}  // namespace imucal::protocol
