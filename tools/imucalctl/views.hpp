// Human-readable renderings of the daemon's results (docs/contracts.md §4) for imucalctl. Every function is
// total: a missing or mistyped field shows as "-", never an exception. Rates are shown in
// deg/s (the only place the client converts units).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace imucal::ctl {

std::string render_status(const nlohmann::json& status);
std::string render_devices(const nlohmann::json& devices);
// One calibration object, or an array of them.
std::string render_calibration(const nlohmann::json& calibration);
std::string render_version(const nlohmann::json& version);
std::string render_save(const nlohmann::json& save);
std::string render_reset(const nlohmann::json& reset);

// Pieces shared with the watch view (device_rates spans two lines).
std::string calibration_header(const nlohmann::json& calibration, bool with_device);
std::string calibration_axes(const nlohmann::json& calibration, const std::string& indent);
std::string device_rates(const nlohmann::json& device_status);
// One line per message, for `watch` when standard output is not a terminal.
std::string calibration_line(const nlohmann::json& calibration);
std::string sample_line(const nlohmann::json& sample);
std::string status_line(const nlohmann::json& device_status);

}  // namespace imucal::ctl
