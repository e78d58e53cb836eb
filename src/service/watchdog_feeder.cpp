#include "service/watchdog_feeder.hpp"

namespace imucal::service {

WatchdogFeeder::WatchdogFeeder(const ServiceNotifier& notifier)
    : WatchdogFeeder(notifier, notifier.watchdog_interval(), Options{}) {}

WatchdogFeeder::WatchdogFeeder(const ServiceNotifier& notifier, Options options)
    : WatchdogFeeder(notifier, notifier.watchdog_interval(), options) {}

WatchdogFeeder::WatchdogFeeder(const ServiceNotifier& notifier,
                               std::optional<std::chrono::microseconds> interval, Options options)
    : notifier_(notifier), options_(options) {
  if (interval && interval->count() > 0) {
    half_interval_ = std::chrono::duration_cast<Clock::duration>(*interval) / 2;
  }
}

bool WatchdogFeeder::tick(bool deadline_met, Clock::time_point now) {
  if (!half_interval_) return false;
  ++window_ticks_;
  if (!deadline_met) ++window_missed_;
  healthy_run_ = deadline_met ? healthy_run_ + 1 : 0;
  // after a withheld ping, the worker shows it keeps up again by a run of met deadlines, and
  // the ping goes out then rather than a whole half interval later
  if (recovering_ && healthy_run_ >= options_.recovery_ticks) return ping(now);
  // The first healthy tick pings at once; later ones once half the interval has passed.
  const bool due = !window_start_ || now - *window_start_ >= *half_interval_;
  if (!due) return false;
  const bool window_healthy = static_cast<double>(window_missed_) <=
                              options_.max_missed_fraction * static_cast<double>(window_ticks_);
  if (window_healthy && !deadline_met) return false;  // an isolated overrun: wait one tick
  if (!window_healthy) {
    window_start_ = now;
    window_ticks_ = 0;
    window_missed_ = 0;
    ++pings_withheld_;
    recovering_ = true;
    return false;
  }
  return ping(now);
}

bool WatchdogFeeder::ping(Clock::time_point now) {
  window_start_ = now;
  window_ticks_ = 0;
  window_missed_ = 0;
  recovering_ = false;
  if (const std::error_code ec = notifier_.watchdog()) {
    last_error_ = ec;
    return false;
  }
  ++pings_sent_;
  return true;
}

}  // namespace imucal::service
