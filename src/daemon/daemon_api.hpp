// The daemon's side of the socket API (docs/contracts.md §4): version, status, devices, calibration, reset
// and save, answered from the device manager and the worker. `watch` is the server's own.
// `save` is answered later, once the StateWriter's thread has written the files.
// Threading: io thread only, like the server that calls it.
#pragma once

#include <chrono>
#include <functional>

#include "api/rpc_handler.hpp"
#include "api/server_stats.hpp"
#include "daemon/device_manager.hpp"
#include "daemon/worker.hpp"

namespace imucal::daemon {

class DaemonApi final : public api::RpcHandler {
 public:
  using ServerStatsSource = std::function<api::ServerStats()>;

  DaemonApi(DeviceManager& devices, const Worker& worker, ServerStatsSource server_stats);

  nlohmann::json call(std::string_view method, const nlohmann::json& params) override;
  // `calibration`, written without a json tree (the reply clients poll most).
  std::optional<std::string> call_text(std::string_view method,
                                       const nlohmann::json& params) override;
  // `save`: its reply, the files written or the devices that failed, once they are written.
  bool answers_later(std::string_view method) const override { return method == "save"; }
  void call_later(std::string_view method, const nlohmann::json& params,
                  api::LateReply reply) override;
  bool has_device(std::string_view device) const override { return devices_.has(device); }

  nlohmann::json status() const;

 private:
  std::string device_param(const nlohmann::json& params, bool required) const;

  DeviceManager& devices_;
  const Worker& worker_;
  ServerStatsSource server_stats_;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

// The JSON of a `sample` notification for a snapshot (sensors absent from it are left out;
// acc_calibrated_mps2 and mag_calibrated_uT only when the calibration estimates those errors).
nlohmann::json sample_notification(const std::string& device, const DeviceSnapshot& snapshot);

}  // namespace imucal::daemon
