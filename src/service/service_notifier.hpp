// Reports the daemon's state to the service manager (sd_notify(3) through libsystemd).
//
// Every call is a no-op returning success when the process was not started by a service
// manager that listens for notifications (NOTIFY_SOCKET unset), so the daemon calls these
// unconditionally, in the foreground and under systemd alike.
//
// Threading: sd_notify() opens, uses and closes its own socket on every call and keeps no
// state, and this class holds only values fixed at construction, so every member may be called
// from any thread, concurrently. In imucald the main thread sends READY/STATUS/STOPPING and the
// worker thread feeds the watchdog (through WatchdogFeeder).
//
// Failure: a message that cannot be delivered returns its std::error_code; nothing throws. The
// service manager treats a missing READY=1 or WATCHDOG=1 as a failure of the service, which is
// the intended consequence, so callers count or log the error and carry on.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace imucal::service {

class ServiceNotifier {
 public:
  // Reads NOTIFY_SOCKET, WATCHDOG_USEC and WATCHDOG_PID once. The environment is left as it is
  // (children the daemon might start are not expected to notify, and none are started).
  ServiceNotifier();

  // True when a service manager listens (NOTIFY_SOCKET was set at construction).
  bool enabled() const noexcept { return enabled_; }

  // The watchdog interval the service manager expects WATCHDOG=1 within (WatchdogSec=), when
  // the watchdog is enabled for this process; nullopt otherwise (or when WATCHDOG_PID names
  // another process).
  std::optional<std::chrono::microseconds> watchdog_interval() const noexcept {
    return watchdog_interval_;
  }

  // READY=1 plus STATUS=: start-up is complete (configured devices set up, socket listening).
  std::error_code ready(std::string_view status_line) const;
  // STATUS=: one human-readable line shown by `systemctl status`. Line breaks are replaced by
  // spaces so that the text can never carry further assignments.
  std::error_code status(std::string_view status_line) const;
  // WATCHDOG=1: the process is alive. Normally sent by WatchdogFeeder, not directly.
  std::error_code watchdog() const;
  // STOPPING=1 plus STATUS=: shutdown has begun.
  std::error_code stopping(std::string_view status_line) const;
  // EXTEND_TIMEOUT_USEC=: start-up or shutdown needs this much longer than the unit allows.
  std::error_code extend_timeout(std::chrono::microseconds extra) const;

  // Sends one raw notification ("KEY=VALUE\nKEY=VALUE"), unchanged.
  std::error_code send(const std::string& assignments) const;

 private:
  bool enabled_ = false;
  std::optional<std::chrono::microseconds> watchdog_interval_;
};

// `status_line` with every CR and LF replaced by a space (one STATUS= value).
std::string single_line(std::string_view status_line);

}  // namespace imucal::service
