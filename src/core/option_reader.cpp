#include "core/option_reader.hpp"

#include <charconv>
#include <cmath>

#include "imucal/core/error.hpp"

namespace imucal {

OptionReader::OptionReader(const nlohmann::json& options, std::string context)
    : options_(options), context_(std::move(context)) {
  if (!options_.is_null() && !options_.is_object()) {
    throw ConfigError(context_ + ": expected an object");
  }
}

std::string OptionReader::key_path(std::string_view key) const {
  return context_.empty() ? std::string(key) : context_ + "." + std::string(key);
}

void OptionReader::fail(std::string_view key, std::string_view message) const {
  throw ConfigError(key_path(key) + ": " + std::string(message));
}

bool OptionReader::has(std::string_view key) const {
  return options_.is_object() && options_.contains(key);
}

const nlohmann::json* OptionReader::lookup(std::string_view key) {
  known_.emplace(key);
  if (!options_.is_object()) return nullptr;
  const auto it = options_.find(key);
  return it == options_.end() ? nullptr : &*it;
}

const nlohmann::json* OptionReader::raw(std::string_view key) { return lookup(key); }

std::optional<double> OptionReader::get_optional_number(std::string_view key, double min,
                                                        double max) {
  const nlohmann::json* v = lookup(key);
  if (v == nullptr) return std::nullopt;
  if (!v->is_number()) fail(key, "expected a number");
  const double x = v->get<double>();
  if (!std::isfinite(x) || x < min || x > max) {
    fail(key, "expected a number in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return x;
}

double OptionReader::get_number(std::string_view key, double fallback, double min, double max) {
  return get_optional_number(key, min, max).value_or(fallback);
}

std::optional<std::int64_t> parse_json_integer(const nlohmann::json& value) {
  if (value.is_number_unsigned() &&
      value.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX))
    return std::nullopt;
  if (value.is_number_integer()) return value.get<std::int64_t>();
  if (value.is_number_float()) {
    const double x = value.get<double>();
    if (std::floor(x) == x && std::fabs(x) < 9.0e15) return static_cast<std::int64_t>(x);
    return std::nullopt;
  }
  if (!value.is_string()) return std::nullopt;
  const std::string& s = value.get_ref<const std::string&>();
  std::string_view text = s;
  int base = 10;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    text.remove_prefix(2);
    base = 16;
  }
  std::int64_t out = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out, base);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) return std::nullopt;
  return out;
}

std::optional<std::int64_t> OptionReader::get_optional_integer(std::string_view key,
                                                               std::int64_t min,
                                                               std::int64_t max) {
  const nlohmann::json* v = lookup(key);
  if (v == nullptr) return std::nullopt;
  const auto x = parse_json_integer(*v);
  if (!x || *x < min || *x > max) {
    fail(key, "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return x;
}

std::int64_t OptionReader::get_integer(std::string_view key, std::int64_t fallback,
                                       std::int64_t min, std::int64_t max) {
  return get_optional_integer(key, min, max).value_or(fallback);
}

bool OptionReader::get_bool(std::string_view key, bool fallback) {
  const nlohmann::json* v = lookup(key);
  if (v == nullptr) return fallback;
  if (!v->is_boolean()) fail(key, "expected true or false");
  return v->get<bool>();
}

std::string OptionReader::get_string(std::string_view key, std::string fallback) {
  const nlohmann::json* v = lookup(key);
  if (v == nullptr) return fallback;
  if (!v->is_string()) fail(key, "expected a string");
  return v->get<std::string>();
}

std::string OptionReader::get_choice(std::string_view key, std::string fallback,
                                     const std::vector<std::string>& choices) {
  std::string value = get_string(key, std::move(fallback));
  for (const auto& c : choices) {
    if (c == value) return value;
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  fail(key, "expected one of " + list + " (got \"" + value + "\")");
}

void OptionReader::finish() const {
  if (!options_.is_object()) return;
  for (const auto& [key, value] : options_.items()) {
    if (known_.find(key) == known_.end()) fail(key, "unknown key");
  }
}

}  // namespace imucal
