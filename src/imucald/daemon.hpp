// imucald's lifecycle: modules set up in a fixed order and taken down in exactly the reverse
// order (as chrony does). run() returns the process exit code.
//
//   set up:    1 the state_dir lock; 2 the devices built (state files loaded, readers made, a
//              bad device fails here, before any socket is bound); 3 the API server
//              (socket-activated or its own socket); 4 the watchdog; 5 the worker thread;
//              6 the readers started; 7 signals and timers, then READY=1.
//   take down: 7 STOPPING=1, signals and timers cancelled; 6 readers stopped; 5 worker
//              stopped, final snapshots, state files written; 3 server closed (its socket
//              unlinked); 2 and 1 with the daemon object.
// SIGTERM/SIGINT take it down and exit 0; SIGHUP re-reads the configuration file and applies
// its device list.
#pragma once

#include <filesystem>
#include <memory>

#include "daemon/daemon_config.hpp"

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
