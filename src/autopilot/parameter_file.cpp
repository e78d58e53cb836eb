#include "autopilot/parameter_file.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "imucal/core/error.hpp"

namespace imucal::autopilot {
namespace {

constexpr std::size_t kMaxNameBytes = 16;

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front())) != 0) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())) != 0) s.remove_suffix(1);
  return s;
}

// Fields split at commas, tabs and spaces (runs of them count once).
std::vector<std::string_view> fields_of(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  const auto separator = [](char c) { return c == ',' || c == '\t' || c == ' ' || c == '\r'; };
  while (i < line.size()) {
    while (i < line.size() && separator(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !separator(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

bool parse_number(std::string_view text, double& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end && std::isfinite(out);
}

}  // namespace

bool is_parameter_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxNameBytes) return false;
  for (const char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)) == 0 && c != '_') return false;
  }
  return true;
}

Parameters parse_parameter_file(std::string_view text, const std::string& where) {
  Parameters out;
  std::size_t line_number = 0;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
    ++line_number;
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    line = trim(line);
    if (line.empty()) continue;
    const std::string at = where + ":" + std::to_string(line_number) + ": ";
    const std::vector<std::string_view> f = fields_of(line);
    // QGroundControl: vehicle, component, name, value, type; Mission Planner: name, value
    std::string_view name, value;
    if (f.size() == 5) {
      name = f[2];
      value = f[3];
    } else if (f.size() == 2) {
      name = f[0];
      value = f[1];
    } else {
      throw InputError(at + "expected NAME,VALUE (Mission Planner) or VEHICLE COMPONENT NAME VALUE TYPE "
                            "(QGroundControl), got " + std::to_string(f.size()) + " fields");
    }
    if (!is_parameter_name(name)) {
      throw InputError(at + "\"" + std::string(name) + "\" is not a parameter name (1 to 16 of A-Z, 0-9, _)");
    }
    double v = 0.0;
    if (!parse_number(value, v)) throw InputError(at + "the value of " + std::string(name) + " is not a finite number");
    if (!out.emplace(std::string(name), v).second) throw InputError(at + std::string(name) + " is given twice");
  }
  return out;
}

std::string parameter_value_text(double value) {
  const float f = static_cast<float>(value);
  char buf[32];
  for (int digits = 1; digits <= 9; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, static_cast<double>(f));
    if (std::strtof(buf, nullptr) == f) break;
  }
  return buf;
}

std::string qgroundcontrol_parameter_file(const Parameters& parameters, int vehicle_id,
                                          std::string_view comment) {
  std::string out = "# Onboard parameters for Vehicle " + std::to_string(vehicle_id) + "\n#\n";
  out += "# " + std::string(comment) + "\n#\n# Vehicle-Id Component-Id Name Value Type\n";
  for (const auto& [name, value] : parameters) {
    out += std::to_string(vehicle_id) + "\t1\t" + name + "\t" + parameter_value_text(value) + "\t9\n";
  }
  return out;
}

std::string mission_planner_parameter_file(const Parameters& parameters, std::string_view comment) {
  std::string out = "# " + std::string(comment) + "\n";
  for (const auto& [name, value] : parameters) out += name + "," + parameter_value_text(value) + "\n";
  return out;
}

}  // namespace imucal::autopilot
