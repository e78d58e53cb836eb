// Reads a decoder's JSON options object with the checks the configuration contract asks for:
// wrong type, out of range or unknown key -> ConfigError naming the key (e.g.
// "mavlink.sysid: expected an integer in [0, 255]"). Used at start-up only; may allocate.
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace imucal {

class OptionReader {
 public:
  // context: the prefix for messages, e.g. "devices[2].options" or "mavlink".
  OptionReader(const nlohmann::json& options, std::string context);

  bool has(std::string_view key) const;
  const nlohmann::json* raw(std::string_view key);  // marks the key as known; nullptr if absent

  double get_number(std::string_view key, double fallback, double min, double max);
  std::optional<double> get_optional_number(std::string_view key, double min, double max);
  std::int64_t get_integer(std::string_view key, std::int64_t fallback, std::int64_t min,
                           std::int64_t max);
  std::optional<std::int64_t> get_optional_integer(std::string_view key, std::int64_t min,
                                                   std::int64_t max);
  bool get_bool(std::string_view key, bool fallback);
  std::string get_string(std::string_view key, std::string fallback);
  // One of `choices`; the message lists them.
  std::string get_choice(std::string_view key, std::string fallback,
                         const std::vector<std::string>& choices);

  // Throws for the first key never asked about.
  void finish() const;

  std::string key_path(std::string_view key) const;
  [[noreturn]] void fail(std::string_view key, std::string_view message) const;

 private:
  const nlohmann::json* lookup(std::string_view key);

  const nlohmann::json& options_;
  std::string context_;
  std::set<std::string, std::less<>> known_;
};

// Integer from a JSON number or a string ("0x174", "372"), as ids are written in layouts.
std::optional<std::int64_t> parse_json_integer(const nlohmann::json& value);

}  // namespace imucal
