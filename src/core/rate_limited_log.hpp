// Logging for errors that can repeat fast (a device that keeps failing, a flood of bad
// frames): the first occurrence is logged, then at most one line per interval carrying the
// number of occurrences suppressed since. Not thread-safe: one per source, used by one thread.
#pragma once

#include <chrono>
#include <cstdint>
#include <spdlog/spdlog.h>
#include <string>

namespace imucal {

class RateLimitedLog {
 public:
  explicit RateLimitedLog(std::chrono::seconds interval = std::chrono::seconds(30))
      : interval_(interval) {}

  void info(const std::string& message) { log(spdlog::level::info, message); }
  void warn(const std::string& message) { log(spdlog::level::warn, message); }
  void error(const std::string& message) { log(spdlog::level::err, message); }

  void log(spdlog::level::level_enum level, const std::string& message) {
    const auto now = std::chrono::steady_clock::now();
    if (logged_once_ && now - last_ < interval_) {
      ++suppressed_;
      return;
    }
    if (suppressed_ > 0)
      spdlog::log(level, "{} (and {} more like it)", message, suppressed_);
    else
      spdlog::log(level, "{}", message);
    logged_once_ = true;
    last_ = now;
    suppressed_ = 0;
  }

  // The condition cleared (e.g. the device is back): the next occurrence logs at once.
  void clear() {
    logged_once_ = false;
    suppressed_ = 0;
  }

 private:
  std::chrono::steady_clock::duration interval_;
  std::chrono::steady_clock::time_point last_{};
  std::uint64_t suppressed_ = 0;
  bool logged_once_ = false;
};

}  // namespace imucal
