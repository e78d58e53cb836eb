// Serial ports: finding one by USB identity (libserialport's enumeration) and opening it with
// the configured line settings through asio::serial_port (termios underneath), which also
// works on pseudo-terminals — libserialport 0.1.1 refuses those, so it is not used to open.
#pragma once

#include <optional>
#include <string>
#include <system_error>

#include "core/asio.hpp"
#include "transport/device_config.hpp"

namespace imucal::transport {

// The device node of the first USB serial port matching `match`, or nullopt.
std::optional<std::string> find_serial_port(const transport::DeviceMatch& match);

// Opens `path` in raw mode with `settings` and exclusive access (TIOCEXCL), so that a second
// program opening the port cannot steal bytes. On failure the port is closed and the error
// returned; `what` says which step failed ("PATH: cannot open: ...").
std::error_code open_serial_port(asio::serial_port& port, const std::string& path,
                                 const transport::SerialSettings& settings, std::string& what);

}  // namespace imucal::transport
