// The TCP listening address of the socket configuration: numeric "ADDRESS:PORT", IPv6 in
// brackets ("127.0.0.1:7878", "[::1]:7878", "0.0.0.0:7878").
#pragma once

#include <string_view>

#include "core/asio.hpp"

namespace imucal::api {

// Throws ConfigError naming the text when it is not a numeric address and a port 1..65535.
asio::ip::tcp::endpoint parse_tcp_address(std::string_view host_port);

}  // namespace imucal::api
