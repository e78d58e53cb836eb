#include "parameter_commands.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

#include "autopilot/calibration_parameters.hpp"
#include "imucal/core/error.hpp"
#include "io/atomic_file.hpp"

namespace imucal::ctl {
namespace {

using Json = nlohmann::json;
constexpr std::uint8_t kMavAutopilotPx4 = 12;
constexpr std::uint8_t kMavAutopilotArdupilot = 3;
constexpr auto kApplyPoll = std::chrono::milliseconds(200);
constexpr auto kApplyTimeout = std::chrono::seconds(120);

Json device_status(client::Client& client, const std::string& device) {
  const Json status = client.call("status");
  for (const Json& d : status.value("devices", Json::array())) {
    if (d.value("name", "") == device) return d;
  }
  throw InputError(device + ": no such device in the daemon's status");
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The autopilot's current parameters as the daemon read them.
autopilot::Parameters read_parameters(const Json& configure, const std::string& device, autopilot::Autopilot kind) {
  const Json* parameters = configure.contains("parameters") ? &configure["parameters"] : nullptr;
  if (parameters == nullptr) {
    throw InputError(device + ": the daemon has read no autopilot parameters (not a PX4 or ArduPilot "
                              "autopilot it configures); give them with --params FILE");
  }
  const int heard = configure["autopilot"].value("autopilot", 0);
  const int wanted = kind == autopilot::Autopilot::px4 ? kMavAutopilotPx4 : kMavAutopilotArdupilot;
  if (heard != wanted) {
    throw InputError(device + ": the autopilot heard is MAV_AUTOPILOT " + std::to_string(heard) + ", not " +
                     std::string(autopilot::to_string(kind)));
  }
  const std::size_t asked = parameters->value("asked", std::size_t{0});
  const std::size_t done = parameters->value("read", std::size_t{0}) + parameters->value("unanswered", Json::array()).size();
  if (done < asked) throw InputError(device + ": the autopilot's parameters are still being read");
  return parameters->value("values", Json::object()).get<autopilot::Parameters>();
}

void write_output(const std::optional<std::string>& path, const std::string& text) {
  if (path) {
    io::write_file_atomically(*path, text);
  } else {
    std::fwrite(text.data(), 1, text.size(), stdout);
  }
}

}  // namespace

int run_export(client::Client& client, const ExportOptions& options) {
  const Json calibration = client.call("calibration", Json{{"device", options.device}});
  if (options.format == "json") {
    write_output(options.output, calibration.dump(2) + "\n");
    return 0;
  }
  const std::optional<autopilot::Autopilot> kind = autopilot::autopilot_from_string(options.format);
  if (!kind) throw ConfigError("--format: px4, ardupilot or json");
  const Json status = device_status(client, options.device);
  const Json configure = status.value("configure", Json::object());
  const autopilot::Parameters current =
      options.params ? autopilot::parse_parameter_file(read_text(*options.params), *options.params)
                     : read_parameters(configure, options.device, *kind);
  int instance = options.instance.value_or(0);
  if (!options.instance && configure.contains("parameters")) instance = configure["parameters"].value("instance", 0);
  const autopilot::ParameterExport composed =
      autopilot::compose_parameters(*kind, filter::calibration_from_json(calibration), current, instance);
  for (const std::string& note : composed.notes) std::fprintf(stderr, "imucalctl export: %s\n", note.c_str());
  std::string comment = "imucal calibration of " + options.device + ", IMU instance " + std::to_string(instance) +
                        ", composed with the current parameters";
  for (const std::string& note : composed.notes) comment += "\n# not held: " + note;
  const int vehicle = configure.contains("autopilot") && configure["autopilot"].is_object()
                          ? configure["autopilot"].value("sysid", 1)
                          : 1;
  write_output(options.output, *kind == autopilot::Autopilot::px4
                                   ? autopilot::qgroundcontrol_parameter_file(composed.values, vehicle, comment)
                                   : autopilot::mission_planner_parameter_file(composed.values, comment));
  return 0;
}

int run_apply(client::Client& client, const std::string& device, bool json) {
  const Json plan = client.call("apply", Json{{"device", device}});
  if (!json) {
    std::printf("%s: setting %zu parameters on the %s autopilot (IMU %d)\n", device.c_str(), plan["parameters"].size(),
                plan.value("autopilot", "").c_str(), plan.value("instance", 0));
    for (const std::string note : plan.value("notes", Json::array())) std::printf("  note: %s\n", note.c_str());
  }
  const auto deadline = std::chrono::steady_clock::now() + kApplyTimeout;
  Json result;
  for (;;) {
    const Json configure = device_status(client, device).value("configure", Json::object());
    result = configure.value("parameters", Json::object()).value("apply", Json::object());
    if (result.value("stage", "") == "done") break;
    if (std::chrono::steady_clock::now() > deadline) throw InputError(device + ": the autopilot did not answer within 120 s");
    std::this_thread::sleep_for(kApplyPoll);
  }
  const std::size_t confirmed = result["confirmed"].size();
  const std::size_t requested = result.value("requested", std::size_t{0});
  if (json) {
    std::printf("%s\n", result.dump().c_str());
  } else {
    for (const std::string name : result["confirmed"]) {
      std::printf("  %-16s %s  confirmed\n", name.c_str(), autopilot::parameter_value_text(plan["parameters"][name]).c_str());
    }
    for (const auto& [name, kept] : result["rejected"].items()) {
      std::printf("  %-16s refused, the autopilot kept %s\n", name.c_str(), autopilot::parameter_value_text(kept).c_str());
    }
    for (const std::string name : result["unanswered"]) std::printf("  %-16s no answer\n", name.c_str());
  }
  if (confirmed != requested) {
    throw InputError(device + ": " + std::to_string(confirmed) + " of " + std::to_string(requested) +
                     " parameters confirmed");
  }
  return 0;
}

}  // namespace imucal::ctl
