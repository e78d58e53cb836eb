// `imucalctl watch`: subscribes to calibration (and optionally sample) notifications and shows
// them until interrupted. On a terminal the view is redrawn in place (at most 10 times a second)
// with the sample rates and drops of `status`, polled once a second; otherwise one line per
// message. SIGINT/SIGTERM end it with exit 0.
#pragma once

#include <optional>
#include <string>

#include "imucal/client.hpp"

namespace imucal::ctl {

struct WatchOptions {
  std::optional<std::string> device;
  std::optional<double> rate_hz;
  bool samples = false;
  bool json = false;  // each notification as one JSON line
};

// Exit code; throws client::ClientError when the daemon refuses or the connection is lost.
int run_watch(client::Client& client, const WatchOptions& options);

}  // namespace imucal::ctl
