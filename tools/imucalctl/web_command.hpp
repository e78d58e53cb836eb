// `imucalctl web`: serves the live view (web/) over HTTP, as one more client of the daemon's
// socket, so that the daemon itself has no HTTP surface. It listens on loopback unless told
// otherwise, serves only the view's own files and one Server-Sent Events stream (/events) that
// relays the daemon's calibration notifications, and never forwards anything from a browser to
// the daemon. SIGINT/SIGTERM end it with exit 0.
#pragma once

#include <optional>
#include <string>

#include "imucal/client.hpp"

namespace imucal::ctl {

struct WebOptions {
  std::string listen = "127.0.0.1:8642";  // HOST:PORT, an IPv4 address or localhost; port 0: any free
  std::optional<std::string> device;
  std::optional<double> rate_hz;
  std::optional<std::string> root;  // the built view's directory; default: installed, else the build tree's
};

// Prints "imucalctl web: http://HOST:PORT/" once listening. Exit code; throws ConfigError for a
// bad --listen and client::ClientError when the daemon refuses or the connection is lost.
int run_web(client::Client& client, const WebOptions& options);

}  // namespace imucal::ctl
