#include "service/service_notifier.hpp"

#include <systemd/sd-daemon.h>

#include <cstdint>
#include <cstdlib>

namespace imucal::service {

namespace {

std::error_code from_sd_result(int r) {
  return r < 0 ? std::error_code(-r, std::generic_category()) : std::error_code();
}

}  // namespace

std::string single_line(std::string_view status_line) {
  std::string line(status_line);
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return line;
}

ServiceNotifier::ServiceNotifier() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  enabled_ = socket != nullptr && socket[0] != '\0';
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    watchdog_interval_ = std::chrono::microseconds(static_cast<std::int64_t>(usec));
  }
}

std::error_code ServiceNotifier::send(const std::string& assignments) const {
  if (!enabled_) return {};
  // sd_notify returns 0 when NOTIFY_SOCKET vanished since construction: nothing to do then.
  return from_sd_result(sd_notify(0, assignments.c_str()));
}

std::error_code ServiceNotifier::ready(std::string_view status_line) const {
  return send("READY=1\nSTATUS=" + single_line(status_line));
}

std::error_code ServiceNotifier::status(std::string_view status_line) const {
  return send("STATUS=" + single_line(status_line));
}

std::error_code ServiceNotifier::watchdog() const { return send("WATCHDOG=1"); }

std::error_code ServiceNotifier::stopping(std::string_view status_line) const {
  return send("STOPPING=1\nSTATUS=" + single_line(status_line));
}

std::error_code ServiceNotifier::extend_timeout(std::chrono::microseconds extra) const {
  return send("EXTEND_TIMEOUT_USEC=" + std::to_string(extra.count()));
}

}  // namespace imucal::service
