// Strict parsing of JSON text that comes from outside the program: configuration files and
// API requests. Beyond what the JSON parser checks, it refuses a NUL byte (the parser would take
// it for the end of the text and silently ignore the rest), a number beyond the range of a
// double (1e400, which the parser cannot represent), and nesting deeper than `max_depth`
// (recursive copies and destruction of such a value could exhaust the stack).
//
// Failure behaviour: throws JsonTextError; nothing else escapes except std::bad_alloc.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>

namespace imucal {

class JsonTextError : public std::runtime_error {
 public:
  enum class Kind { syntax, too_deep };
  // `byte`: 1-based offset of the offending byte, 0 when the parser gives none.
  JsonTextError(Kind kind, std::size_t byte, const std::string& what)
      : std::runtime_error(what), kind_(kind), byte_(byte) {}
  Kind kind() const noexcept { return kind_; }
  std::size_t byte() const noexcept { return byte_; }

 private:
  Kind kind_;
  std::size_t byte_;
};

// The one JSON value `text` holds. The message of a JsonTextError describes the problem
// without naming the source ("not valid JSON at byte 17: ..."), for the caller to prefix.
nlohmann::json parse_json_text(std::string_view text, int max_depth);

}  // namespace imucal
