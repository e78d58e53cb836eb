// An RpcHandler with two devices (imu0, imu1) returning the daemon's result shapes, for the
// server and imucalctl tests and the latency measurement.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "api/rpc_handler.hpp"

namespace imucal::test_support {

// imu1 also estimates its accelerometer's and magnetometer's errors.
inline nlohmann::json fake_calibration(const std::string& device, double time_s = 400.0) {
  using Json = nlohmann::json;
  Json c{{"device", device},
                 {"method", "robust"},
                 {"model", "scale_bias"},
                 {"reference", "attitude"},
                 {"scale", {1.00231, 0.9988, 1.0001}},
                 {"scale_sigma", {0.00012, 0.0002, 0.00011}},
                 {"bias_radps", {0.000215, -0.00102, 0.0005}},
                 {"bias_sigma_radps", {7e-6, 8e-6, 6e-6}},
                 {"matrix", {{1.00231, 0, 0}, {0, 0.9988, 0}, {0, 0, 1.0001}}},
                 {"observable", {true, true, false}},
                 {"converged", false},
                 {"progress", {{"gyro_scale", {1.0, 1.0, 0.1}}, {"gyro_offset", {1.0, 1.0, 1.0}}}},
                 {"coverage",
                  {{"rotation_rad", {3.1416, 6.2832, 0.0}},
                   {"static_poses", 4},
                   {"since_rest_s", 1.0},
                   {"field_disturbed", false}}},
                 {"needs", Json::array({{{"code", "rotate_z"},
                                         {"text", "rotate about z by at least 90° and stop (turned 0° so far)"}}})},
                 {"eta_s", 42.0},
                 {"samples", 80000},
                 {"updates", 1200},
                 {"time_s", time_s}};
  c["accel_model"] = "none";
  c["mag_model"] = "none";
  if (device == "imu1") {
    c["accel_model"] = "scale_bias";
    c["accel"] = {{"bias_mps2", {0.0812, -0.0435, 0.1503}},
                  {"bias_sigma_mps2", {0.0021, 0.0023, 0.0019}},
                  {"matrix", {{1.00412, 0, 0}, {0, 0.99731, 0}, {0, 0, 1.00105}}},
                  {"observable", {true, true, true}},
                  {"scale", {1.00412, 0.99731, 1.00105}},
                  {"scale_sigma", {0.00031, 0.00029, 0.00035}}};
    c["mag_model"] = "hard_iron";
    c["mag"] = {{"field_uT", 48.37},
                {"hard_iron_sigma_uT", {0.41, 0.38, 0.52}},
                {"hard_iron_uT", {12.25, -30.5, 4.75}},
                {"observable", {true, true, false}},
                {"soft_iron", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}};
  }
  return c;
}

class FakeRpcHandler : public api::RpcHandler {
 public:
  nlohmann::json call(std::string_view method, const nlohmann::json& params) override {
    if (method == "version") return {{"name", "imucald"}, {"version", "0.1.0"}, {"api", 1}};
    if (method == "status") return status();
    if (method == "devices") {
      return nlohmann::json::array(
          {{{"name", "imu0"}, {"transport", "serial"}, {"path", "/dev/ttyUSB0"},
            {"protocol", "witmotion"}},
           {{"name", "imu1"}, {"transport", "hidraw"}, {"match", {{"vid", "054c"}, {"pid", "0ce6"}}},
            {"protocol", "hid"}, {"layout", "dualsense"}}});
    }
    if (method == "calibration") {
      if (params.is_object() && params.contains("device")) {
        return fake_calibration(device_of(params));
      }
      return nlohmann::json::array({fake_calibration("imu0"), fake_calibration("imu1")});
    }
    if (method == "reset") return {{"reset", device_of(params)}};
    if (method == "save") return {{"files", {"/var/lib/imucald/imu0.json"}}};
    if (method == "explode") throw std::runtime_error("boom");
    throw api::RpcError(api::rpc_code::kMethodNotFound,
                        "unknown method '" + std::string(method) + "'");
  }

  bool has_device(std::string_view device) const override {
    return device == "imu0" || device == "imu1";
  }

  // `slow` is answered later: its replies wait in late_replies until a test completes them (on
  // the io thread, ServerHarness::on_io).
  bool answers_later(std::string_view method) const override { return method == "slow"; }
  void call_later(std::string_view, const nlohmann::json&, api::LateReply reply) override {
    const std::lock_guard lock(late_mutex_);
    late_replies.push_back(std::move(reply));
    late_changed_.notify_all();
  }
  // Whether `count` slow calls have come in (false after a bound that only a broken server
  // reaches).
  bool wait_for_slow_calls(std::size_t count) {
    std::unique_lock lock(late_mutex_);
    return late_changed_.wait_for(lock, std::chrono::seconds(20),
                                  [&] { return late_replies.size() >= count; });
  }
  std::vector<api::LateReply> late_replies;  // io thread, or under late_mutex_

  static nlohmann::json status() {
    auto device = [](const std::string& name) {
      return nlohmann::json{{"name", name},
                            {"transport", "serial"},
                            {"protocol", "witmotion"},
                            {"state", "connected"},
                            {"reconnects", 0},
                            {"counters", {{"bytes", 1}, {"frames", 1}, {"decode_errors", 0}, {"dropped", 0}}},
                            {"rates_hz", {{"gyro", 200.0}, {"accel", 200.0}, {"mag", 50.0}}}};
    };
    return {{"uptime_s", 12.3},
            {"clients", 2},
            {"worker", {{"rate_hz", 199.98}, {"target_rate_hz", 200}, {"ticks", 2460},
                        {"overruns", 0}, {"jitter_p50_us", 12.0}, {"jitter_p99_us", 80.0}}},
            {"devices", {device("imu0"), device("imu1")}}};
  }

 private:
  std::mutex late_mutex_;
  std::condition_variable late_changed_;

  std::string device_of(const nlohmann::json& params) const {
    if (!params.is_object() || !params.contains("device") || !params["device"].is_string())
      throw api::RpcError(api::rpc_code::kInvalidParams, "'device' (string) is required");
    const std::string device = params["device"].get<std::string>();
    if (!has_device(device))
      throw api::RpcError(api::rpc_code::kUnknownDevice, "unknown device '" + device + "'");
    return device;
  }
};

}  // namespace imucal::test_support
