// The daemon's configuration (docs/contracts.md §5): what it reads at start and on SIGHUP, and what
// `imucald --check-config` prints with every default filled in. Units are in the key names
// or stated below; the README table lists each key.
//
// Failure behaviour: parse/load throw ConfigError with one line naming the file and key
// ("devices[1].baud: expected an integer in [50, 4000000]"); main turns it into exit code 2.
#pragma once

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "imucal/filter/filter_options.hpp"
#include "transport/device_config.hpp"

namespace imucal::daemon {

// The devices' own part of the configuration (transport/device_config.hpp).
using transport::DeviceConfig;
using transport::DeviceMatch;
using transport::ConfigureSettings;
using transport::SerialSettings;
using transport::Transport;

struct SocketConfig {
  std::string path = "/run/imucald/imucald.sock";
  unsigned mode = 0660;       // permission bits of the socket file
  std::string tcp;            // "host:port"; empty = no TCP listener
  bool tcp_any_address = false;  // must be true to listen on a non-loopback TCP address
  std::size_t max_clients = 64;
  std::size_t max_queued_messages = 256;  // per client
  double stall_timeout_s = 10.0;  // a client that reads nothing this long is disconnected
};

struct DaemonConfig {
  SocketConfig socket;
  std::string state_dir = "/var/lib/imucald";
  double state_save_interval_s = 60.0;  // periodic state-file writes; 0 = only on save/exit
  double prior_inflation = 4.0;  // a loaded state's covariance is multiplied by this (≥ 1)
  double rate_hz = 200.0;        // worker tick rate
  std::string log_level = "info";  // trace | debug | info | warn | error | critical | off
  filter::FilterOptions filter;    // defaults for every device
  std::vector<DeviceConfig> devices;
};

// `source` names the file in messages ("" for none).
DaemonConfig parse_daemon_config(const nlohmann::json& document, std::string_view source = "");
DaemonConfig load_daemon_config(const std::filesystem::path& path);

// The resolved configuration, every default written out (for --check-config and `devices`).
nlohmann::json to_json(const DaemonConfig& config);
nlohmann::json to_json(const DeviceConfig& device);
nlohmann::json to_json(const SocketConfig& socket);
// What `devices` reports: name, transport, path | match | interface | fd, protocol, layout.
nlohmann::json device_summary(const DeviceConfig& device);

}  // namespace imucal::daemon
