#include "daemon/daemon_api.hpp"

#include "daemon/program_version.hpp"
#include "imucal/core/error.hpp"
#include "imucal/filter/calibration.hpp"
#include "core/units.hpp"

namespace imucal::daemon {

using api::RpcError;
namespace rpc_code = api::rpc_code;

namespace {

nlohmann::json vec(const Vec3d& v) { return nlohmann::json::array({v[0], v[1], v[2]}); }

RpcError unknown_api_method(std::string_view method) {
  return RpcError(rpc_code::kMethodNotFound, "unknown method \"" + std::string(method) + "\"");
}

}  // namespace

nlohmann::json sample_notification(const std::string& device, const DeviceSnapshot& s) {
  const ImuSample& raw = s.last_sample;
  nlohmann::json out = {{"device", device}, {"t_s", units::ns_to_s(raw.time_ns)}};
  if (raw.has_gyro()) {
    out["gyr_radps"] = vec(raw.gyro_radps);
    out["gyr_calibrated_radps"] = {s.gyro_calibrated_radps.x(), s.gyro_calibrated_radps.y(),
                                   s.gyro_calibrated_radps.z()};
    out["rate_radps"] = {s.rate_radps.x(), s.rate_radps.y(), s.rate_radps.z()};
  }
  if (raw.has_accel()) out["acc_mps2"] = vec(raw.accel_mps2);
  if (const auto& a = s.accel_calibrated_mps2)
    out["acc_calibrated_mps2"] = {a->x(), a->y(), a->z()};
  if (raw.has_mag()) out["mag_uT"] = vec(raw.mag_uT);
  if (const auto& m = s.mag_calibrated_uT) out["mag_calibrated_uT"] = {m->x(), m->y(), m->z()};
  if (raw.has_temperature()) out["temperature_degC"] = raw.temperature_degC;
  return out;
}

DaemonApi::DaemonApi(DeviceManager& devices, const Worker& worker, ServerStatsSource server_stats)
    : devices_(devices), worker_(worker), server_stats_(std::move(server_stats)) {}

std::string DaemonApi::device_param(const nlohmann::json& params, bool required) const {
  if (params.is_null() || !params.contains("device")) {
    if (required) throw RpcError(rpc_code::kInvalidParams, "params.device: required");
    return "";
  }
  const auto& device = params["device"];
  if (!device.is_string()) throw RpcError(rpc_code::kInvalidParams, "params.device: expected a string");
  const std::string name = device.get<std::string>();
  if (!devices_.has(name)) throw RpcError(rpc_code::kUnknownDevice, "unknown device \"" + name + "\"");
  return name;
}

nlohmann::json DaemonApi::status() const {
  const WorkerStats w = worker_.stats();
  const api::ServerStats server = server_stats_ ? server_stats_() : api::ServerStats{};
  return {{"uptime_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count()},
          {"clients", server.clients},
          {"worker",
           {{"rate_hz", w.rate_hz},
            {"target_rate_hz", w.target_rate_hz},
            {"ticks", w.ticks},
            {"wake_rate_hz", w.wake_rate_hz},
            {"wakes", w.wakes},
            {"overruns", w.overruns},
            {"jitter_p50_us", w.jitter_p50_us},
            {"jitter_p99_us", w.jitter_p99_us},
            {"jitter_max_us", w.jitter_max_us}}},
          {"server",
           {{"connections", server.connections},
            {"requests", server.requests},
            {"errors", server.errors},
            {"notifications_sent", server.notifications_sent},
            {"notifications_dropped", server.notifications_dropped},
            {"disconnected_oversize", server.disconnected_oversize},
            {"disconnected_stalled", server.disconnected_stalled},
            {"refused_full", server.refused_full},
            {"closed_idle", server.closed_idle}}},
          {"devices", devices_.status_json()}};
}

std::optional<std::string> DaemonApi::call_text(std::string_view method,
                                                const nlohmann::json& params) {
  if (method != "calibration") return std::nullopt;
  const std::string name = device_param(params, false);
  if (!name.empty()) return filter::to_json_text(devices_.calibration(name));
  std::string all = "[";
  for (const auto& n : devices_.names()) {
    if (all.size() > 1) all += ',';
    all += filter::to_json_text(devices_.calibration(n));
  }
  return all + "]";
}

nlohmann::json DaemonApi::call(std::string_view method, const nlohmann::json& params) {
  if (method == "version")
    return {{"name", "imucald"}, {"version", std::string(program_version())}, {"api", kApiVersion}};
  if (method == "status") return status();
  if (method == "devices") return devices_.devices_json();
  if (method == "calibration") {
    const std::string name = device_param(params, false);
    if (!name.empty()) return filter::to_json(devices_.calibration(name));
    nlohmann::json all = nlohmann::json::array();
    for (const auto& n : devices_.names()) all.push_back(filter::to_json(devices_.calibration(n)));
    return all;
  }
  if (method == "reset") {
    const std::string name = device_param(params, true);
    devices_.reset(name);
    return {{"reset", name}};
  }
  if (method == "apply") {
    const std::string name = device_param(params, true);
    try {
      return devices_.apply(name);
    } catch (const InputError& e) {
      throw RpcError(rpc_code::kServerError, e.what());
    }
  }
  throw unknown_api_method(method);
}

void DaemonApi::call_later(std::string_view method, const nlohmann::json& params,
                           api::LateReply reply) {
  if (method != "save") throw unknown_api_method(method);
  const std::string name = device_param(params, false);
  const auto device = name.empty() ? std::nullopt : std::optional<std::string_view>(name);
  devices_.save_later(device, [reply = std::move(reply)](const DeviceManager::SaveOutcome& outcome) {
    if (outcome.error.empty())
      reply(nlohmann::json{{"files", outcome.files}});
    else
      reply(RpcError(rpc_code::kServerError, outcome.error));
  });
}

}  // namespace imucal::daemon
