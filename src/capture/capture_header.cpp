#include "capture/capture_header.hpp"

#include "imucal/core/error.hpp"

namespace imucal::capture {
namespace {

[[noreturn]] void fail(std::string_view source, std::string_view key, std::string_view what) {
  throw InputError(std::string(source) + ": header: " + std::string(key) + ": " +
                   std::string(what));
}

std::string get_string(const nlohmann::json& j, std::string_view source, const char* key,
                       bool required, std::string fallback = {}) {
  const auto it = j.find(key);
  if (it == j.end()) {
    if (required) fail(source, key, "missing");
    return fallback;
  }
  if (!it->is_string()) fail(source, key, "expected a string");
  return it->get<std::string>();
}

std::int64_t get_int(const nlohmann::json& j, std::string_view source, const char* key,
                     std::int64_t lo, std::int64_t hi, std::int64_t fallback) {
  const auto it = j.find(key);
  if (it == j.end()) return fallback;
  if (!it->is_number_integer()) fail(source, key, "expected an integer");
  const auto v = it->get<std::int64_t>();
  if (v < lo || v > hi) fail(source, key, "out of range");
  return v;
}

}  // namespace

nlohmann::json CaptureHeader::to_json() const {
  nlohmann::json j = {{"transport", transport}, {"protocol", protocol}, {"options", options},
                      {"clock", clock}};
  if (transport == "serial") {
    j["serial"] = {{"baud", serial.baud},
                   {"data_bits", serial.data_bits},
                   {"parity", serial.parity},
                   {"stop_bits", serial.stop_bits},
                   {"flow_control", serial.flow_control}};
  }
  if (!device.empty()) j["device"] = device;
  if (!created_utc.empty()) j["created_utc"] = created_utc;
  if (!program.empty()) j["program"] = program;
  return j;
}

CaptureHeader CaptureHeader::from_json(const nlohmann::json& j, std::string_view source) {
  if (!j.is_object()) throw InputError(std::string(source) + ": header: expected a JSON object");
  CaptureHeader h;
  h.transport = get_string(j, source, "transport", true);
  if (h.transport != "serial" && h.transport != "hidraw") {
    fail(source, "transport", "expected \"serial\" or \"hidraw\", got \"" + h.transport + "\"");
  }
  h.protocol = get_string(j, source, "protocol", true);
  if (const auto it = j.find("options"); it != j.end()) {
    if (!it->is_object() && !it->is_null()) fail(source, "options", "expected an object");
    h.options = it->is_null() ? nlohmann::json::object() : *it;
  }
  if (const auto it = j.find("serial"); it != j.end()) {
    if (!it->is_object()) fail(source, "serial", "expected an object");
    const std::string where = std::string(source);
    h.serial.baud = static_cast<std::uint32_t>(get_int(*it, where, "baud", 1, 100'000'000, 115200));
    h.serial.data_bits = static_cast<int>(get_int(*it, where, "data_bits", 5, 8, 8));
    h.serial.parity = get_string(*it, where, "parity", false, "none");
    h.serial.stop_bits = static_cast<int>(get_int(*it, where, "stop_bits", 1, 2, 1));
    h.serial.flow_control = get_string(*it, where, "flow_control", false, "none");
  }
  h.device = get_string(j, source, "device", false);
  h.clock = get_string(j, source, "clock", false, "monotonic");
  h.created_utc = get_string(j, source, "created_utc", false);
  h.program = get_string(j, source, "program", false);
  return h;
}

std::string CaptureHeader::to_line() const {
  return std::string(kMagic) + " " + std::to_string(kVersion) + " " + to_json().dump() + "\n";
}

}  // namespace imucal::capture
