#include "daemon/daemon_config.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>
#include <sstream>

#include "filter/filter_config.hpp"
#include "imucal/core/error.hpp"
#include "core/json_text.hpp"
#include "core/option_reader.hpp"
#include "pipeline/input_monitor.hpp"
#include "protocol/protocol_descriptor.hpp"
#include "protocol/witmotion_commands.hpp"

namespace imucal::daemon {
namespace {

using imucal::OptionReader;

// Deeper than any configuration needs (decoder options nest about five levels).
constexpr int kMaxConfigDepth = 32;

bool valid_device_name(std::string_view name) {
  if (name.empty() || name.size() > 64 || name.front() == '.') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

std::string usb_id(OptionReader& reader, std::string_view key) {
  std::string id = reader.get_string(key, "");
  if (id.empty()) return id;
  if (id.size() > 2 && id[0] == '0' && (id[1] == 'x' || id[1] == 'X')) id.erase(0, 2);
  const bool hex = id.size() == 4 && std::all_of(id.begin(), id.end(), [](char c) {
                     return std::isxdigit(static_cast<unsigned char>(c));
                   });
  if (!hex) reader.fail(key, "expected 4 hex digits, e.g. \"054c\"");
  std::transform(id.begin(), id.end(), id.begin(),
                 [](char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); });
  return id;
}

DeviceMatch read_match(const nlohmann::json& object, const std::string& context) {
  OptionReader reader(object, context);
  DeviceMatch match;
  match.vid = usb_id(reader, "vid");
  match.pid = usb_id(reader, "pid");
  match.serial = reader.get_string("serial", "");
  match.description = reader.get_string("description", "");
  reader.finish();
  if (match.empty()) throw ConfigError(context + ": names nothing to match (vid, pid, serial, description)");
  return match;
}

unsigned read_mode(OptionReader& reader, std::string_view key, unsigned fallback) {
  const nlohmann::json* value = reader.raw(key);
  if (value == nullptr) return fallback;
  const auto fail = [&] { reader.fail(key, "expected an octal string such as \"0660\""); };
  if (!value->is_string()) fail();
  const std::string& text = value->get_ref<const std::string&>();
  if (text.empty() || text.size() > 4) fail();
  unsigned mode = 0;
  for (char c : text) {
    if (c < '0' || c > '7') fail();
    mode = mode * 8 + static_cast<unsigned>(c - '0');
  }
  return mode;
}

void check_host_port(OptionReader& reader, std::string_view key, const std::string& text) {
  const std::size_t colon = text.rfind(':');
  const bool ok = colon != std::string::npos && colon > 0 && colon + 1 < text.size() &&
                  text.size() - colon - 1 <= 5 &&
                  std::all_of(text.begin() + static_cast<std::ptrdiff_t>(colon) + 1, text.end(),
                              [](char c) { return c >= '0' && c <= '9'; }) &&
                  std::stoul(text.substr(colon + 1)) <= 65535;
  if (!ok) reader.fail(key, "expected \"host:port\", e.g. \"127.0.0.1:7878\"");
}

bool is_loopback(const std::string& host_port) {
  const std::string host = host_port.substr(0, host_port.rfind(':'));
  return host == "localhost" || host == "[::1]" || host == "::1" || host.rfind("127.", 0) == 0;
}

SocketConfig read_socket(const nlohmann::json* object) {
  SocketConfig socket;
  if (object == nullptr) return socket;
  OptionReader reader(*object, "socket");
  socket.path = reader.get_string("path", socket.path);
  if (socket.path.empty() || socket.path.size() > 107)
    reader.fail("path", "expected a socket path of 1..107 bytes");
  socket.mode = read_mode(reader, "mode", socket.mode);
  socket.tcp = reader.get_string("tcp", "");
  if (!socket.tcp.empty()) check_host_port(reader, "tcp", socket.tcp);
  socket.tcp_any_address = reader.get_bool("tcp_any_address", false);
  if (!socket.tcp.empty() && !is_loopback(socket.tcp) && !socket.tcp_any_address)
    reader.fail("tcp", "is not a loopback address; set socket.tcp_any_address to true to allow it");
  socket.max_clients = static_cast<std::size_t>(reader.get_integer("max_clients", 64, 1, 4096));
  socket.max_queued_messages =
      static_cast<std::size_t>(reader.get_integer("max_queued_messages", 256, 4, 1 << 20));
  socket.stall_timeout_s = reader.get_number("stall_timeout_s", 10.0, 0.01, 3600.0);
  reader.finish();
  return socket;
}

SerialSettings read_serial(OptionReader& reader) {
  SerialSettings s;
  s.baud = static_cast<unsigned>(reader.get_integer("baud", s.baud, 50, 4000000));
  s.data_bits = static_cast<unsigned>(reader.get_integer("data_bits", s.data_bits, 5, 8));
  s.parity = reader.get_choice("parity", s.parity, {"none", "odd", "even"});
  s.stop_bits = static_cast<unsigned>(reader.get_integer("stop_bits", s.stop_bits, 1, 2));
  s.flow_control = reader.get_choice("flow_control", s.flow_control, {"none", "hardware", "software"});
  return s;
}

// Which devices the daemon asks for their stream (transport/device_configurer.hpp).
bool has_configurer(const DeviceConfig& d) {
  return d.transport == Transport::serial && (d.protocol == "mavlink" || d.protocol == "witmotion");
}

// A WitMotion link must carry what is asked: 44 bytes a sample of 10 bits each (8N1), with a
// tenth to spare.
void check_witmotion_bandwidth(OptionReader& reader, const DeviceConfig& d, const ConfigureSettings& c) {
  const double asked_hz = protocol::witmotion::return_rate_for(c.rate_hz)->hz;
  const unsigned baud = c.witmotion_baud.value_or(d.serial.baud);
  const double needed_bps = asked_hz * protocol::witmotion::kCalibrationBytesPerSample * 10.0 / 0.9;
  if (needed_bps <= baud) return;
  const double carried_hz = baud * 0.9 / (protocol::witmotion::kCalibrationBytesPerSample * 10.0);
  reader.fail("rate_hz", std::to_string(static_cast<int>(asked_hz)) +
                             " Hz of time, acceleration, angular velocity and magnetic field needs " +
                             std::to_string(static_cast<long>(needed_bps)) + " bit/s; at " +
                             std::to_string(baud) + " bit/s at most " +
                             std::to_string(static_cast<int>(carried_hz)) +
                             " Hz fit. Set configure.baud (e.g. 115200) or a lower rate_hz");
}

// `configure`: true (the default), false, or an object of settings (docs/contracts.md §5).
ConfigureSettings read_configure(OptionReader& device_reader, const DeviceConfig& d) {
  ConfigureSettings c;
  const nlohmann::json* raw = device_reader.raw("configure");
  if (raw != nullptr && raw->is_boolean()) c.enabled = raw->get<bool>();
  if (raw != nullptr && !raw->is_boolean()) {
    if (!raw->is_object()) device_reader.fail("configure", "expected true, false or an object");
    if (!has_configurer(d))
      device_reader.fail("configure", "settings are for serial \"mavlink\" and \"witmotion\" "
                                      "devices; this one has nothing to configure");
  }
  const bool mavlink = d.protocol == "mavlink";
  const nlohmann::json no_settings = nlohmann::json::object();
  const nlohmann::json& settings = raw != nullptr && raw->is_object() ? *raw : no_settings;
  OptionReader reader(settings, device_reader.key_path("configure"));
  c.enabled = reader.get_bool("enabled", c.enabled);
  c.rate_hz = reader.get_number("rate_hz", c.rate_hz, InputMonitor::kMinGyroRate_hz,
                                mavlink ? 1000.0 : 200.0);
  if (mavlink) {
    if (const auto sysid = reader.get_optional_integer("sysid", 1, 255))
      c.mavlink_sysid = static_cast<std::uint8_t>(*sysid);
    c.mavlink_compid = static_cast<std::uint8_t>(reader.get_integer("compid", c.mavlink_compid, 1, 255));
  } else if (d.protocol == "witmotion") {
    if (const auto baud = reader.get_optional_integer("baud", 4800, 921600)) {
      if (!protocol::witmotion::baud_code(static_cast<unsigned>(*baud)))
        reader.fail("baud", "a WitMotion sensor takes 4800, 9600, 19200, 38400, 57600, 115200, "
                            "230400, 460800 or 921600");
      c.witmotion_baud = static_cast<unsigned>(*baud);
    }
    if (c.enabled && d.transport == Transport::serial) check_witmotion_bandwidth(reader, d, c);
  }
  reader.finish();
  return c;
}

nlohmann::json configure_json(const DeviceConfig& d) {
  const ConfigureSettings& c = d.configure;
  nlohmann::json out = {{"enabled", c.enabled}, {"rate_hz", c.rate_hz}};
  if (d.protocol == "mavlink") {
    out["compid"] = c.mavlink_compid;
    // without a sysid the daemon takes the autopilot's: no number says that, so none is written
    if (c.mavlink_sysid) out["sysid"] = *c.mavlink_sysid;
  } else {
    // without one the sensor stays at the device's `baud`
    if (c.witmotion_baud) out["baud"] = *c.witmotion_baud;
  }
  return out;
}

DeviceConfig read_device(const nlohmann::json& object, const std::string& context,
                         const filter::FilterOptions& filter_defaults) {
  if (!object.is_object()) throw ConfigError(context + ": expected an object");
  OptionReader reader(object, context);
  DeviceConfig d;
  d.name = reader.get_string("name", "");
  if (!valid_device_name(d.name))
    reader.fail("name", "required: 1..64 of A-Z a-z 0-9 _ - . (not starting with .)");
  const std::string transport = reader.get_choice(
      "transport", "", std::vector<std::string>(transport::kTransportNames.begin(), transport::kTransportNames.end()));
  const std::optional<Transport> kind = transport::transport_from_string(transport);
  if (!kind) reader.fail("transport", "required");
  d.transport = *kind;

  d.protocol = reader.get_string("protocol", d.transport == Transport::replay ? "auto" : "");
  const bool auto_protocol = d.transport == Transport::replay && d.protocol == "auto";
  const protocol::ProtocolDescriptor* descriptor =
      auto_protocol ? nullptr : protocol::find_protocol(d.protocol);
  if (!auto_protocol && descriptor == nullptr) {
    std::string known;
    for (const auto& p : protocol::protocol_table()) known += (known.empty() ? "" : ", ") + std::string(p.name);
    reader.fail("protocol", d.protocol.empty() ? "required (one of " + known + ")"
                                               : "unknown \"" + d.protocol + "\" (known: " + known + ")");
  }
  d.layout = reader.get_string("layout", "");
  if (descriptor != nullptr && descriptor->needs_layout && d.layout.empty())
    reader.fail("layout", "required by protocol \"" + d.protocol + "\"");
  if (const nlohmann::json* options = reader.raw("options")) {
    if (!options->is_object()) reader.fail("options", "expected an object");
    d.protocol_options = *options;
  }

  d.path = reader.get_string("path", "");
  if (const nlohmann::json* match = reader.raw("match")) d.match = read_match(*match, reader.key_path("match"));
  d.fd = static_cast<int>(reader.get_integer("fd", -1, -1, 65535));
  switch (d.transport) {
    case Transport::serial:
      if (d.path.empty() == d.match.empty()) reader.fail("path", "a serial device needs exactly one of path and match");
      if (descriptor != nullptr && descriptor->framing != protocol::Framing::kStream)
        reader.fail("protocol", "\"" + d.protocol + "\" is not a byte-stream protocol");
      d.serial = read_serial(reader);
      break;
    case Transport::hidraw:
      if ((d.path.empty() ? 0 : 1) + (d.match.empty() ? 0 : 1) + (d.fd >= 0 ? 1 : 0) != 1)
        reader.fail("path", "a hidraw device needs exactly one of path, match and fd");
      if (d.protocol != "hid") reader.fail("protocol", "a hidraw device speaks \"hid\"");
      break;
    case Transport::socketcan:
      if (!d.path.empty()) reader.fail("path", "a socketcan device is named by interface or fd");
      d.interface = reader.get_string("interface", "");
      if (d.interface.empty() == (d.fd < 0))
        reader.fail("interface", "a socketcan device needs exactly one of interface and fd");
      if (d.interface.size() > 15) reader.fail("interface", "longer than 15 bytes");
      if (d.protocol != "can") reader.fail("protocol", "a socketcan device speaks \"can\"");
      d.can_fd = reader.get_bool("can_fd", false);
      break;
    case Transport::replay:
      if (d.path.empty()) reader.fail("path", "required: the capture file to play");
      d.speed = reader.get_number("speed", 1.0, 0.0, 1e6);
      d.loop = reader.get_bool("loop", false);
      break;
  }
  if (d.transport != Transport::serial && d.transport != Transport::hidraw && !d.match.empty())
    reader.fail("match", "only serial and hidraw devices are matched by USB identity");
  if (d.transport == Transport::serial || d.transport == Transport::replay) {
    if (d.fd >= 0) reader.fail("fd", "only hidraw and socketcan devices take an open descriptor");
  }
  d.ring_samples = static_cast<std::size_t>(reader.get_integer("ring_samples", 4096, 64, 1 << 20));
  d.configure = read_configure(reader, d);
  d.allow_apply = reader.get_bool("allow_apply", false);
  if (d.allow_apply && !(d.transport == Transport::serial && d.protocol == "mavlink" && d.configure.enabled)) {
    reader.fail("allow_apply", "only a serial \"mavlink\" device the daemon configures can be given "
                               "calibration parameters (configure must not be false)");
  }
  d.filter = filter::parse_filter_options(reader.raw("filter") ? *reader.raw("filter") : nlohmann::json(),
                                  filter_defaults, reader.key_path("filter"));
  reader.finish();
  // The decoder checks its own options now, so that a typo fails at start, not at first plug.
  if (descriptor != nullptr) {
    try {
      (void)descriptor->make(d.decoder_options());
    } catch (const ConfigError& e) {
      // The decoder names its options "<protocol>.<key>"; here they are this device's.
      const std::string what = e.what();
      const std::string own = d.protocol + ".";
      if (what.rfind(own + "layout", 0) == 0)
        throw ConfigError(context + "." + what.substr(own.size()));
      if (what.rfind(own, 0) == 0)
        throw ConfigError(reader.key_path("options") + "." + what.substr(own.size()));
      throw ConfigError(reader.key_path(d.layout.empty() ? "options" : "layout") + ": " + what);
    }
  }
  return d;
}

std::string with_source(std::string_view source, const std::string& message) {
  return source.empty() ? message : std::string(source) + ": " + message;
}

}  // namespace

DaemonConfig parse_daemon_config(const nlohmann::json& document, std::string_view source) {
  try {
    if (!document.is_object()) throw ConfigError("expected a JSON object at the top level");
    OptionReader reader(document, "");
    DaemonConfig config;
    config.socket = read_socket(reader.raw("socket"));
    config.state_dir = reader.get_string("state_dir", config.state_dir);
    if (config.state_dir.empty()) reader.fail("state_dir", "must not be empty");
    config.state_save_interval_s = reader.get_number("state_save_interval_s", 60.0, 0.0, 86400.0);
    config.prior_inflation = reader.get_number("prior_inflation", 4.0, 1.0, 1e6);
    config.rate_hz = reader.get_number("rate_hz", 200.0, 10.0, 2000.0);
    config.log_level = reader.get_choice("log_level", "info",
                                         {"trace", "debug", "info", "warn", "error", "critical", "off"});
    config.filter = filter::parse_filter_options(reader.raw("filter") ? *reader.raw("filter") : nlohmann::json(),
                                         filter::FilterOptions{}, "filter");
    const nlohmann::json* devices = reader.raw("devices");
    if (devices != nullptr && !devices->is_array()) reader.fail("devices", "expected an array");
    std::set<std::string, std::less<>> names;
    if (devices != nullptr) {
      for (std::size_t i = 0; i < devices->size(); ++i) {
        const std::string context = "devices[" + std::to_string(i) + "]";
        DeviceConfig device = read_device((*devices)[i], context, config.filter);
        if (!names.insert(device.name).second)
          throw ConfigError(context + ".name: \"" + device.name + "\" is used twice");
        config.devices.push_back(std::move(device));
      }
    }
    reader.finish();
    return config;
  } catch (const ConfigError& e) {
    throw ConfigError(with_source(source, e.what()));
  }
}

DaemonConfig load_daemon_config(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path.string() + ": cannot open");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json document;
  try {
    document = imucal::parse_json_text(text.str(), kMaxConfigDepth);
  } catch (const imucal::JsonTextError& e) {
    throw ConfigError(path.string() + ": " + e.what());
  }
  return parse_daemon_config(document, path.string());
}

namespace {

std::string mode_text(unsigned mode) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "%04o", mode & 07777u);
  return buffer;
}

}  // namespace

nlohmann::json device_summary(const DeviceConfig& d) {
  nlohmann::json out = {{"name", d.name}, {"transport", to_string(d.transport)}};
  if (!d.path.empty()) out["path"] = d.path;
  if (!d.match.empty()) {
    nlohmann::json match = nlohmann::json::object();
    if (!d.match.vid.empty()) match["vid"] = d.match.vid;
    if (!d.match.pid.empty()) match["pid"] = d.match.pid;
    if (!d.match.serial.empty()) match["serial"] = d.match.serial;
    if (!d.match.description.empty()) match["description"] = d.match.description;
    out["match"] = match;
  }
  if (!d.interface.empty()) out["interface"] = d.interface;
  if (d.fd >= 0) out["fd"] = d.fd;
  out["protocol"] = d.protocol;
  if (!d.layout.empty()) out["layout"] = d.layout;
  return out;
}

nlohmann::json to_json(const DeviceConfig& d) {
  nlohmann::json out = device_summary(d);
  if (!d.protocol_options.empty()) out["options"] = d.protocol_options;
  switch (d.transport) {
    case Transport::serial:
      out["baud"] = d.serial.baud;
      out["data_bits"] = d.serial.data_bits;
      out["parity"] = d.serial.parity;
      out["stop_bits"] = d.serial.stop_bits;
      out["flow_control"] = d.serial.flow_control;
      if (has_configurer(d)) out["configure"] = configure_json(d);
      if (d.protocol == "mavlink") out["allow_apply"] = d.allow_apply;
      break;
    case Transport::socketcan: out["can_fd"] = d.can_fd; break;
    case Transport::replay:
      out["speed"] = d.speed;
      out["loop"] = d.loop;
      break;
    case Transport::hidraw: break;
  }
  out["ring_samples"] = d.ring_samples;
  out["filter"] = to_json(d.filter);
  return out;
}

nlohmann::json to_json(const SocketConfig& socket) {
  nlohmann::json out = {{"path", socket.path},
                        {"mode", mode_text(socket.mode)},
                        {"max_clients", socket.max_clients},
                        {"max_queued_messages", socket.max_queued_messages},
                        {"stall_timeout_s", socket.stall_timeout_s},
                        {"tcp_any_address", socket.tcp_any_address}};
  if (!socket.tcp.empty()) out["tcp"] = socket.tcp;
  return out;
}

nlohmann::json to_json(const DaemonConfig& c) {
  nlohmann::json devices = nlohmann::json::array();
  for (const auto& d : c.devices) devices.push_back(to_json(d));
  return {{"socket", to_json(c.socket)},
          {"state_dir", c.state_dir},
          {"state_save_interval_s", c.state_save_interval_s},
          {"prior_inflation", c.prior_inflation},
          {"rate_hz", c.rate_hz},
          {"log_level", c.log_level},
          {"filter", to_json(c.filter)},
          {"devices", devices}};
}

}  // namespace imucal::daemon
