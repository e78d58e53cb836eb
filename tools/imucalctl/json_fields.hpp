// Total readers of the daemon's JSON for the views: a missing or mistyped field reads as
// kMissing ("-") or empty, never as an exception.
#pragma once

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace imucal::ctl {

inline constexpr const char* kMissing = "-";

inline std::optional<double> number(const nlohmann::json& object, const char* key) {
  if (!object.is_object()) return std::nullopt;
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}

inline std::string text(const nlohmann::json& object, const char* key) {
  if (!object.is_object()) return kMissing;
  const auto it = object.find(key);
  if (it == object.end()) return kMissing;
  if (it->is_string()) return it->get<std::string>();
  return it->dump();
}

inline std::string fixed(const nlohmann::json& object, const char* key, int decimals) {
  const auto value = number(object, key);
  return value ? fmt::format("{:.{}f}", *value, decimals) : kMissing;
}

inline std::string integer(const nlohmann::json& object, const char* key) {
  const auto value = number(object, key);
  return value ? fmt::format("{:.0f}", *value) : kMissing;
}

// Element i of a numeric array field, scaled.
inline std::optional<double> element(const nlohmann::json& object, const char* key, std::size_t i,
                                     double scale = 1.0) {
  if (!object.is_object()) return std::nullopt;
  const auto it = object.find(key);
  if (it == object.end() || !it->is_array() || it->size() <= i || !(*it)[i].is_number())
    return std::nullopt;
  return (*it)[i].get<double>() * scale;
}

inline const nlohmann::json& member(const nlohmann::json& object, const char* key) {
  static const nlohmann::json kNull;
  if (!object.is_object()) return kNull;
  const auto it = object.find(key);
  return it == object.end() ? kNull : *it;
}

}  // namespace imucal::ctl
