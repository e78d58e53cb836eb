// imucald's lifecycle: modules set up in a fixed order and taken down in exactly the reverse
// order (as chrony does). run() returns the process exit code.
//
//   set up:    service notifier, io context and signals, worker, devices (state files loaded),
//              API server (socket-activated or its own socket), worker thread, readers,
//              timers; then READY=1.
//   take down: STOPPING=1, server closed, readers stopped, worker stopped, final snapshots,
//              state files written.
// SIGTERM/SIGINT take it down and exit 0; SIGHUP re-reads the configuration file and applies
// its device list.
#pragma once

#include <filesystem>
#include <memory>

#include "imucal/daemon/daemon_config.hpp"

namespace imucal::imucald {

class Daemon {
 public:
  Daemon(std::filesystem::path config_path, daemon::DaemonConfig config);
  ~Daemon();
  // Throws ConfigError for a set-up failure that is the configuration's fault (exit 2) and
  // std::system_error for one that is the system's (exit 1).
  int run();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace imucal::imucald
