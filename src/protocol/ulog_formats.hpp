// The format definitions ('F' messages) of one ULog file, kept in storage sized at construction,
// and the byte offsets of named fields in a topic's struct, nested formats included.
//
// A definition reads "name:type field;type field;..." where a type is a basic type
// (ulog_format.hpp), a basic type with a count ("float[3]") or the name of another format,
// again with an optional count. Fields named "_padding..." take space like any other.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>

namespace imucal::protocol::ulog {

// Where a field lives in a topic's struct.
struct FieldSlot {
  std::size_t offset = 0;       // from the start of the struct (the 'D' payload after msg_id)
  std::string_view type;        // basic type name ("float", "uint64_t", ...)
  std::size_t element_bytes = 0;
  std::size_t count = 1;        // array length, 1 for a scalar

  std::size_t end() const { return offset + element_bytes * count; }
};

class Formats {
 public:
  static constexpr std::size_t kTextBytes = 1 << 20;  // all definitions of one file, in bytes
  static constexpr std::size_t kMaxFormats = 4096;

  Formats();

  // Stores one definition; false (nothing stored) when it has no name or storage is full.
  bool add(std::string_view definition) noexcept;
  void clear() noexcept { count_ = 0; used_ = 0; }

  // The basic-typed top-level field `field` of `format`, or nothing (unknown format or field,
  // a nested field, a format that refers to an undefined one or to itself).
  std::optional<FieldSlot> field(std::string_view format, std::string_view field) const noexcept;

 private:
  struct Entry {
    std::size_t offset;  // into text_
    std::size_t size;
    std::size_t name_size;
  };

  const Entry* find(std::string_view format) const noexcept;
  std::string_view name(const Entry& e) const noexcept;
  std::string_view body(const Entry& e) const noexcept;  // after the ':'
  // Bytes of one element of `type`, 0 if unknown, too deeply nested or over `budget` (the
  // fields still allowed to be visited).
  std::size_t type_bytes(std::string_view type, int depth, std::size_t& budget) const noexcept;
  std::size_t format_bytes(const Entry& e, int depth, std::size_t& budget) const noexcept;

  std::unique_ptr<char[]> text_;
  std::unique_ptr<Entry[]> entries_;
  std::size_t used_ = 0;
  std::size_t count_ = 0;
};

}  // namespace imucal::protocol::ulog
