// Feeds the service manager's watchdog from the worker, and only while the worker keeps up.
//
// The worker calls tick() once per worker tick, saying whether that tick met its deadline.
// WATCHDOG=1 is sent when half the watchdog interval has passed since the last one and the
// ticks since then were healthy: this tick met its deadline and at most `max_missed_fraction`
// of them missed theirs. A worker that stalls calls tick() no more, one that falls behind
// keeps reporting missed deadlines; either way the pings stop, and after WatchdogSec= the
// service manager restarts the daemon (Restart=on-failure). Isolated overruns only delay a
// ping by one tick.
//
// Threading: one thread (the worker) calls tick(); the const observers may be read from that
// thread only. Time comes in as an argument, so the decision is the same at any execution
// speed. tick() makes no system call and allocates nothing except when a ping is due (once per
// half interval). After a window that was not healthy (a stall of 150 ms is 30 missed ticks,
// 3 % of a 5 s window), the next ping goes out once recovery_ticks deadlines in a row were met,
// not a whole half interval later.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <system_error>

#include "service/service_notifier.hpp"

namespace imucal::service {

class WatchdogFeeder {
 public:
  using Clock = std::chrono::steady_clock;

  struct Options {
    // Largest share of ticks per half interval that may miss their deadline while the worker
    // still counts as keeping up (0.01 = 1 %; the reliability target is ≤ 0.1 %).
    double max_missed_fraction = 0.01;
    // After a withheld ping: this many met deadlines in a row send the next one at once
    // (100 ticks: 0.5 s at 200 Hz), so that one short stall never costs a restart.
    std::uint64_t recovery_ticks = 100;
  };

  // Pings through `notifier` at half its watchdog interval; inert when the notifier has no
  // watchdog interval. `notifier` must outlive the feeder.
  explicit WatchdogFeeder(const ServiceNotifier& notifier);
  WatchdogFeeder(const ServiceNotifier& notifier, Options options);
  // As above with an explicit interval (nullopt: inert); for tests and for callers that read
  // the interval themselves.
  WatchdogFeeder(const ServiceNotifier& notifier, std::optional<std::chrono::microseconds> interval,
                 Options options);

  // One worker tick at `now`. `deadline_met`: the tick finished before its deadline.
  // Returns true when a WATCHDOG=1 was sent by this call.
  bool tick(bool deadline_met, Clock::time_point now = Clock::now());

  // True when the watchdog is enabled for this process.
  bool active() const noexcept { return half_interval_.has_value(); }
  // Pings sent, and pings withheld because the window was unhealthy.
  std::uint64_t pings_sent() const noexcept { return pings_sent_; }
  std::uint64_t pings_withheld() const noexcept { return pings_withheld_; }
  // The error of the last ping that could not be delivered (empty when none failed).
  std::error_code last_error() const noexcept { return last_error_; }

 private:
  const ServiceNotifier& notifier_;
  Options options_;
  std::optional<Clock::duration> half_interval_;
  bool ping(Clock::time_point now);  // WATCHDOG=1 now, and a new window

  std::optional<Clock::time_point> window_start_;
  std::uint64_t healthy_run_ = 0;  // met deadlines in a row
  bool recovering_ = false;        // the last ping due was withheld
  std::uint64_t window_ticks_ = 0;
  std::uint64_t window_missed_ = 0;
  std::uint64_t pings_sent_ = 0;
  std::uint64_t pings_withheld_ = 0;
  std::error_code last_error_;
};

}  // namespace imucal::service
