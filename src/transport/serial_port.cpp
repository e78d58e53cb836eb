#include "transport/serial_port.hpp"

#include <libserialport.h>
#include <sys/ioctl.h>
#include <termios.h>

#include <cstring>

namespace imucal::transport {
namespace {

std::string lower_hex4(int value) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "%04x", value & 0xffff);
  return buffer;
}

bool matches(sp_port* port, const transport::DeviceMatch& match) {
  if (sp_get_port_transport(port) != SP_TRANSPORT_USB) return false;
  int vid = 0, pid = 0;
  if (sp_get_port_usb_vid_pid(port, &vid, &pid) != SP_OK) return false;
  if (!match.vid.empty() && match.vid != lower_hex4(vid)) return false;
  if (!match.pid.empty() && match.pid != lower_hex4(pid)) return false;
  if (!match.serial.empty()) {
    const char* serial = sp_get_port_usb_serial(port);
    if (serial == nullptr || match.serial != serial) return false;
  }
  if (!match.description.empty()) {
    const char* description = sp_get_port_description(port);
    const char* product = sp_get_port_usb_product(port);
    const bool in_description = description && std::strstr(description, match.description.c_str());
    const bool in_product = product && std::strstr(product, match.description.c_str());
    if (!in_description && !in_product) return false;
  }
  return true;
}

}  // namespace

std::optional<std::string> find_serial_port(const transport::DeviceMatch& match) {
  sp_port** ports = nullptr;
  if (sp_list_ports(&ports) != SP_OK) return std::nullopt;
  std::optional<std::string> found;
  for (sp_port** p = ports; *p != nullptr && !found; ++p) {
    if (matches(*p, match)) found = sp_get_port_name(*p);
  }
  sp_free_port_list(ports);
  return found;
}

std::error_code open_serial_port(asio::serial_port& port, const std::string& path,
                                 const transport::SerialSettings& settings, std::string& what) {
  asio_error_code ec;
  const auto fail = [&](const char* step) -> std::error_code {
    what = path + ": " + step + ": " + ec.message();
    asio_error_code ignored;
    port.close(ignored);
    return ec;
  };
  port.open(path, ec);
  if (ec) return fail("cannot open");
  if (::ioctl(port.native_handle(), TIOCEXCL) != 0 && errno != ENOTTY) {
    ec = asio_error_code(errno, boost::system::generic_category());
    return fail("cannot get exclusive access");
  }
  using Port = asio::serial_port;
  port.set_option(Port::baud_rate(settings.baud), ec);
  if (ec) return fail("cannot set the baud rate");
  port.set_option(Port::character_size(settings.data_bits), ec);
  if (ec) return fail("cannot set the data bits");
  const auto parity = settings.parity == "odd"    ? Port::parity::odd
                      : settings.parity == "even" ? Port::parity::even
                                                  : Port::parity::none;
  port.set_option(Port::parity(parity), ec);
  if (ec) return fail("cannot set the parity");
  port.set_option(Port::stop_bits(settings.stop_bits == 2 ? Port::stop_bits::two
                                                          : Port::stop_bits::one),
                  ec);
  if (ec) return fail("cannot set the stop bits");
  const auto flow = settings.flow_control == "hardware"   ? Port::flow_control::hardware
                    : settings.flow_control == "software" ? Port::flow_control::software
                                                          : Port::flow_control::none;
  port.set_option(Port::flow_control(flow), ec);
  if (ec) return fail("cannot set the flow control");
  // Bytes that queued up before we opened belong to no frame we can place in time.
  ::tcflush(port.native_handle(), TCIFLUSH);
  return {};
}

}  // namespace imucal::transport
