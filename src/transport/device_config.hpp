// What one device is (docs/contracts.md §5, `devices[]`): where to find it, how to talk to it,
// what it speaks and the filter it feeds. The daemon's configuration parses these; the readers
// open and decode by them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "imucal/filter/filter_options.hpp"

namespace imucal::transport {

enum class Transport { serial, hidraw, socketcan, replay };
inline constexpr std::array<std::string_view, 4> kTransportNames = {"serial", "hidraw", "socketcan", "replay"};
std::string_view to_string(Transport transport);
std::optional<Transport> transport_from_string(std::string_view name);

// USB identity used to find a device whose node name changes between plugs. Empty fields match
// anything; vid/pid are 4 lower-case hex digits.
struct DeviceMatch {
  std::string vid;
  std::string pid;
  std::string serial;       // USB serial number, exact
  std::string description;  // substring of the product/description string
  bool empty() const { return vid.empty() && pid.empty() && serial.empty() && description.empty(); }
};

struct SerialSettings {
  unsigned baud = 115200;           // bit/s
  unsigned data_bits = 8;           // 5..8
  std::string parity = "none";      // none | odd | even
  unsigned stop_bits = 1;           // 1 | 2
  std::string flow_control = "none";  // none | hardware | software
};

// How the daemon asks a device for the stream calibration needs (docs/device_configuration.md):
// MAVLink autopilots and WitMotion sensors on serial links. Off, the daemon never writes to it.
// (WitMotion's `persist` is a device option: `options.persist`.)
struct ConfigureSettings {
  bool enabled = true;
  double rate_hz = 200.0;  // the IMU rate to ask for
  // MAVLink: the daemon's own system id (default: the autopilot's, heard in its HEARTBEAT)
  // and component id (default MAV_COMP_ID_ONBOARD_COMPUTER4).
  std::optional<std::uint8_t> mavlink_sysid;
  std::uint8_t mavlink_compid = 194;
  // WitMotion: the bit rate to switch the device (and the port) to; empty keeps `baud`.
  std::optional<unsigned> witmotion_baud;
};

struct DeviceConfig {
  std::string name;  // [A-Za-z0-9_.-], unique; names the state file and the API's "device"
  Transport transport = Transport::serial;
  std::string path;     // device node (serial, hidraw) or capture file (replay)
  DeviceMatch match;    // instead of path (serial, hidraw)
  SerialSettings serial;
  std::string interface;  // socketcan: network interface name
  int fd = -1;            // socketcan, hidraw: an inherited, already-open descriptor instead
  bool can_fd = false;    // socketcan: also receive CAN FD frames
  std::string protocol;   // a name of the protocol table (protocol_descriptor.hpp)
  std::string layout;     // hid, can, candump: layout name or file
  nlohmann::json protocol_options = nlohmann::json::object();  // the decoder's own options
  double speed = 1.0;     // replay: capture time × speed; 0 = as fast as possible
  bool loop = false;      // replay: start again at the end
  std::size_t ring_samples = 4096;  // capacity of the reader → worker ring
  ConfigureSettings configure;      // serial mavlink and witmotion devices
  // MAVLink devices the daemon configures: a client's `apply` may set the autopilot's
  // calibration parameters (off unless the configuration says so)
  bool allow_apply = false;
  filter::FilterOptions filter;     // the daemon's filter with this device's overrides

  // options for make_decoder / CapturePlayer: protocol_options plus "layout" when set
  nlohmann::json decoder_options() const;
};

}  // namespace imucal::transport
