#include "tcp_address.hpp"

#include <charconv>
#include <string>

#include "imucal/core/error.hpp"

namespace imucal::api {

asio::ip::tcp::endpoint parse_tcp_address(std::string_view host_port) {
  const auto fail = [host_port](const std::string& why) -> ConfigError {
    return ConfigError("tcp address '" + std::string(host_port) + "': " + why);
  };
  std::string_view host;
  std::string_view port;
  if (host_port.starts_with('[')) {
    const auto close = host_port.find("]:");
    if (close == std::string_view::npos) throw fail("expected [IPv6]:PORT");
    host = host_port.substr(1, close - 1);
    port = host_port.substr(close + 2);
  } else {
    const auto colon = host_port.rfind(':');
    if (colon == std::string_view::npos) throw fail("expected ADDRESS:PORT");
    host = host_port.substr(0, colon);
    port = host_port.substr(colon + 1);
    if (host.find(':') != std::string_view::npos)
      throw fail("an IPv6 address must be in brackets: [ADDRESS]:PORT");
  }
  boost::system::error_code ec;
  const asio::ip::address address = asio::ip::make_address(std::string(host), ec);
  if (ec) throw fail("'" + std::string(host) + "' is not a numeric IPv4 or IPv6 address");
  unsigned number = 0;
  const auto [end, err] = std::from_chars(port.data(), port.data() + port.size(), number);
  if (port.empty() || err != std::errc() || end != port.data() + port.size() || number == 0 ||
      number > 65535)
    throw fail("port must be a number 1..65535");
  return asio::ip::tcp::endpoint(address, static_cast<unsigned short>(number));
}

}  // namespace imucal::api
