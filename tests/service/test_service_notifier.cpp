// ServiceNotifier and WatchdogFeeder against a notify listener standing in for the service
// manager: the exact messages of the sd_notify protocol arrive, nothing is sent outside a
// service manager, and the watchdog pings stop while the worker misses its deadlines.
#include <gtest/gtest.h>

#include <vector>
#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <string>

#include "service/service_notifier.hpp"
#include "service/watchdog_feeder.hpp"
#include "notify_listener.hpp"
#include "support/temp_dir.hpp"

namespace {

using imucal::service::ServiceNotifier;
using imucal::service::WatchdogFeeder;
using imucal::test_support::NotifyListener;
using imucal::test_support::TempDir;
using namespace std::chrono_literals;

constexpr auto kWorkerPeriod = 5ms;  // 200 Hz
const WatchdogFeeder::Clock::time_point kStart{};

// Runs the worker for `duration` of its own time from `from`; `met(k)` says whether tick k
// met its deadline. Returns the number of pings the feeder reported.
template <class Met>
int run_worker(WatchdogFeeder& feeder, WatchdogFeeder::Clock::time_point from,
               std::chrono::milliseconds duration, Met met) {
  int pings = 0;
  const long ticks = duration / kWorkerPeriod;
  for (long k = 0; k < ticks; ++k) {
    if (feeder.tick(met(k), from + k * kWorkerPeriod)) ++pings;
  }
  return pings;
}

}  // namespace

TEST(service_notifier, outside_a_service_manager_every_call_is_a_successful_no_op) {
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
  const ServiceNotifier notifier;
  EXPECT_FALSE(notifier.enabled());
  EXPECT_FALSE(notifier.watchdog_interval().has_value());
  EXPECT_FALSE(notifier.ready("ready"));
  EXPECT_FALSE(notifier.status("status"));
  EXPECT_FALSE(notifier.watchdog());
  EXPECT_FALSE(notifier.stopping("bye"));
}

TEST(service_notifier, ready_status_and_stopping_arrive_as_sd_notify_assignments) {
  TempDir dir;
  NotifyListener manager(dir.file("notify"));
  const ServiceNotifier notifier;
  ASSERT_TRUE(notifier.enabled());

  ASSERT_FALSE(notifier.ready("2 devices, worker 200 Hz"));
  EXPECT_EQ(manager.receive(), "READY=1\nSTATUS=2 devices, worker 200 Hz");
  ASSERT_FALSE(notifier.status("imu0 connected"));
  EXPECT_EQ(manager.receive(), "STATUS=imu0 connected");
  ASSERT_FALSE(notifier.watchdog());
  EXPECT_EQ(manager.receive(), "WATCHDOG=1");
  ASSERT_FALSE(notifier.extend_timeout(20s));
  EXPECT_EQ(manager.receive(), "EXTEND_TIMEOUT_USEC=20000000");
  ASSERT_FALSE(notifier.stopping("stopping on SIGTERM"));
  EXPECT_EQ(manager.receive(), "STOPPING=1\nSTATUS=stopping on SIGTERM");
  EXPECT_EQ(manager.drain(), 0);
}

TEST(service_notifier, a_status_line_cannot_smuggle_further_assignments) {
  TempDir dir;
  NotifyListener manager(dir.file("notify"));
  const ServiceNotifier notifier;
  // GIVEN a device name from the configuration holding a line break
  ASSERT_FALSE(notifier.status("device \"x\nREADY=1\r\nMAINPID=1\" waiting"));
  // THEN the manager receives one STATUS= assignment and nothing else
  EXPECT_EQ(manager.receive(), "STATUS=device \"x READY=1  MAINPID=1\" waiting");
}

TEST(service_notifier, a_vanished_service_manager_is_reported_not_thrown) {
  TempDir dir;
  ::setenv("NOTIFY_SOCKET", dir.file("nobody-listens").c_str(), 1);
  const ServiceNotifier notifier;
  EXPECT_TRUE(notifier.enabled());
  EXPECT_TRUE(notifier.ready("ready"));
  ::unsetenv("NOTIFY_SOCKET");
}

TEST(service_notifier, watchdog_interval_comes_from_watchdog_usec_for_this_process_only) {
  ::setenv("WATCHDOG_USEC", "10000000", 1);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  EXPECT_EQ(ServiceNotifier().watchdog_interval(), std::chrono::microseconds(10s));
  // A watchdog meant for the parent (WATCHDOG_PID of another process) is not ours.
  ::setenv("WATCHDOG_PID", std::to_string(::getppid()).c_str(), 1);
  EXPECT_FALSE(ServiceNotifier().watchdog_interval().has_value());
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
  EXPECT_FALSE(ServiceNotifier().watchdog_interval().has_value());
}

TEST(watchdog_feeder, a_worker_meeting_its_deadlines_pings_at_half_the_interval) {
  TempDir dir;
  NotifyListener manager(dir.file("notify"));
  const ServiceNotifier notifier;
  // GIVEN WatchdogSec=4s and a 200 Hz worker meeting every deadline for 10 s
  WatchdogFeeder feeder(notifier, std::chrono::microseconds(4s), {});
  ASSERT_TRUE(feeder.active());
  const int pings = run_worker(feeder, kStart, 10s, [](long) { return true; });
  // THEN it pings at 0, 2, 4, 6 and 8 s: never more than 2 s (half the interval) apart
  EXPECT_EQ(pings, 5);
  EXPECT_EQ(feeder.pings_sent(), 5u);
  EXPECT_EQ(manager.drain(), 5);
}

TEST(watchdog_feeder, isolated_overruns_keep_the_pings_coming) {
  TempDir dir;
  NotifyListener manager(dir.file("notify"));
  const ServiceNotifier notifier;
  // GIVEN one missed deadline in every 1000 ticks (0.1 %), the tick due for a ping among them
  WatchdogFeeder feeder(notifier, std::chrono::microseconds(4s), {});
  const int pings = run_worker(feeder, kStart, 10s, [](long k) { return k % 1000 != 400; });
  // THEN every window still pings (a missed due tick only defers its ping by one tick)
  EXPECT_EQ(pings, 5);
  EXPECT_EQ(feeder.pings_withheld(), 0u);
  EXPECT_EQ(manager.drain(), 5);
}

TEST(watchdog_feeder, pings_stop_while_deadlines_are_missed_and_resume_after) {
  TempDir dir;
  NotifyListener manager(dir.file("notify"));
  const ServiceNotifier notifier;
  WatchdogFeeder feeder(notifier, std::chrono::microseconds(4s), {});
  // GIVEN a healthy first second
  EXPECT_EQ(run_worker(feeder, kStart, 1s, [](long) { return true; }), 1);
  EXPECT_EQ(manager.drain(), 1);
  // WHEN the worker then misses every deadline for 10 s (longer than WatchdogSec)
  EXPECT_EQ(run_worker(feeder, kStart + 1s, 10s, [](long) { return false; }), 0);
  // THEN the service manager hears nothing, so it would restart the daemon
  EXPECT_EQ(manager.drain(), 0);
  EXPECT_GE(feeder.pings_withheld(), 4u);
  // and WHEN it misses "only" every tenth deadline (10 %, above the 1 % tolerance)
  EXPECT_EQ(run_worker(feeder, kStart + 11s, 10s, [](long k) { return k % 10 != 0; }), 0);
  EXPECT_EQ(manager.drain(), 0);
  // WHEN it keeps up again, pings resume within half an interval plus one window
  EXPECT_GE(run_worker(feeder, kStart + 21s, 5s, [](long) { return true; }), 1);
  EXPECT_GE(manager.drain(), 1);
}

TEST(watchdog_feeder, a_short_stall_never_lets_the_pings_lapse) {
  TempDir dir;
  NotifyListener manager(dir.file("notify"));
  const ServiceNotifier notifier;
  // GIVEN WatchdogSec=10s, a healthy worker, then one stall of 150 ms at 3 s: no tick for
  // 150 ms, then the 30 ticks it owes, late
  WatchdogFeeder feeder(notifier, std::chrono::microseconds(10s), {});
  std::vector<WatchdogFeeder::Clock::time_point> pings;
  const long ticks = 20s / kWorkerPeriod;
  const long stall_from = 3s / kWorkerPeriod, stall_ticks = 150ms / kWorkerPeriod;
  for (long k = 0; k < ticks; ++k) {
    const bool late = k >= stall_from && k < stall_from + stall_ticks;
    auto now = kStart + k * kWorkerPeriod;
    if (late) now = kStart + (stall_from + stall_ticks) * kWorkerPeriod;  // served all at once
    if (feeder.tick(!late, now)) pings.push_back(now);
  }
  // THEN the window with the stall withholds its ping, and the next follows within 0.5 s of
  // met deadlines: no two pings are as far apart as WatchdogSec
  EXPECT_EQ(feeder.pings_withheld(), 1u);
  ASSERT_GE(pings.size(), 2u);
  for (std::size_t k = 1; k < pings.size(); ++k) EXPECT_LT(pings[k] - pings[k - 1], 6s) << "ping " << k;
  EXPECT_EQ(manager.drain(), static_cast<int>(pings.size()));
}

TEST(watchdog_feeder, without_a_watchdog_the_feeder_is_inert) {
  TempDir dir;
  NotifyListener manager(dir.file("notify"));
  ::unsetenv("WATCHDOG_USEC");
  const ServiceNotifier notifier;
  WatchdogFeeder feeder(notifier);
  EXPECT_FALSE(feeder.active());
  EXPECT_EQ(run_worker(feeder, kStart, 10s, [](long) { return true; }), 0);
  EXPECT_EQ(manager.drain(), 0);
}

TEST(watchdog_feeder, takes_the_interval_from_the_service_manager) {
  TempDir dir;
  NotifyListener manager(dir.file("notify"));
  ::setenv("WATCHDOG_USEC", "2000000", 1);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  const ServiceNotifier notifier;
  WatchdogFeeder feeder(notifier);
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
  // GIVEN WatchdogSec=2s: pings at 0, 1, 2 and 3 s of a 4 s run
  EXPECT_EQ(run_worker(feeder, kStart, 4s, [](long) { return true; }), 4);
  int received = 0;
  while (const auto message = manager.take_queued()) {
    EXPECT_EQ(*message, "WATCHDOG=1");
    ++received;
  }
  EXPECT_EQ(received, 4);
}
