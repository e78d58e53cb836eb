// imucald under a stand-in service manager: started by systemd-socket-activate on the first
// connection to its socket (named fd "unix", as imucald.socket passes it), with NOTIFY_SOCKET
// and WATCHDOG_USEC pointing at a notify listener (as Type=notify and WatchdogSec= do).
// The daemon must report READY=1 with a status line, serve the passed socket instead of binding
// its configured path, feed the watchdog while its worker runs, and report STOPPING=1 and exit
// 0 on SIGTERM. When its worker thread alone stalls (stopped through ptrace while the io thread
// keeps serving), the watchdog pings stop, and they resume when the worker runs again.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/ptrace.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "imucal/client.hpp"
#include "notify_listener.hpp"
#include "support/temp_dir.hpp"

extern char** environ;

namespace {

using imucal::test_support::NotifyListener;
using imucal::test_support::TempDir;
using namespace std::chrono_literals;

// Two seconds of a device at rest, level, at 100 Hz (docs/contracts.md §2), looped by the replay transport.
std::string resting_capture() {
  std::string csv = "time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2,acc_z_mps2\n";
  for (int k = 0; k < 200; ++k) {
    csv += std::to_string(k * 0.01) + ",0.001,-0.002,0.0005,0,0,9.80665\n";
  }
  return csv;
}

// A client of the daemon's socket, once something listens there (nullptr if nothing ever does).
std::unique_ptr<imucal::client::Client> connect_with_retry(const std::string& path) {
  // The activator needs a moment to listen; this bounds a failing test, it times nothing.
  for (int attempt = 0; attempt < 1000; ++attempt) {
    try {
      return std::make_unique<imucal::client::Client>(path);
    } catch (const imucal::client::ClientError&) {
      ::usleep(10'000);
    }
  }
  return nullptr;
}

// The first notification starting with `prefix`, skipping others (STATUS=, WATCHDOG=1, …).
std::optional<std::string> await_notification(NotifyListener& manager, const std::string& prefix,
                                              std::vector<std::string>& seen) {
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto message = manager.receive(1s);
    if (!message) continue;
    seen.push_back(*message);
    if (message->rfind(prefix, 0) == 0) return message;
  }
  return std::nullopt;
}

std::string joined(const std::vector<std::string>& messages) {
  std::string text;
  for (const auto& m : messages) text += "[" + m + "] ";
  return text;
}

// The id of the thread of process `pid` whose name is `name` (0 when there is none).
pid_t find_thread(pid_t pid, const std::string& name) {
  for (const auto& task :
       std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task")) {
    std::ifstream comm(task.path() / "comm");
    std::string thread_name;
    std::getline(comm, thread_name);
    if (thread_name == name) return static_cast<pid_t>(std::stol(task.path().filename()));
  }
  return 0;
}

bool answers_version(const std::string& socket_path) {
  const auto client = connect_with_retry(socket_path);
  if (!client) return false;
  try {
    return client->call("version").value("name", "") == "imucald";
  } catch (const imucal::client::ClientError&) {
    return false;
  }
}

}  // namespace

TEST(daemon_service, socket_activated_daemon_notifies_feeds_the_watchdog_and_stops_cleanly) {
  const std::string activator = IMUCAL_SOCKET_ACTIVATE;
  if (activator.empty()) GTEST_SKIP() << "systemd-socket-activate not installed";
  TempDir dir;
  NotifyListener manager(dir.file("notify"));
  const std::string capture = dir.write("rest.csv", resting_capture());
  std::filesystem::create_directory(dir.file("state"));
  const std::string config = dir.write("imucald.json", R"({
    "socket": {"path": ")" + dir.file("configured.sock") + R"(", "mode": "0660"},
    "state_dir": ")" + dir.file("state") + R"(",
    "rate_hz": 200,
    "devices": [{"name": "sim", "transport": "replay", "path": ")" + capture + R"(",
                 "protocol": "csv", "speed": 1.0, "loop": true}]})");
  const std::string socket_path = dir.file("activated.sock");

  // GIVEN the daemon behind socket activation, with a 2 s watchdog
  std::vector<std::string> args = {activator, "-l", socket_path, "--fdname=unix",
                                   "-E", "NOTIFY_SOCKET=" + dir.file("notify"),
                                   "-E", "WATCHDOG_USEC=2000000",
                                   IMUCAL_DAEMON, "--config", config};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(::posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0);

  // WHEN a client connects (the activator then execs the daemon in its own process)
  auto client = connect_with_retry(socket_path);
  ASSERT_NE(client, nullptr) << "the activator never listened";
  std::vector<std::string> seen;
  const auto ready = await_notification(manager, "READY=1", seen);

  // THEN it is ready with a status line, serves the passed socket, and pings the watchdog
  ASSERT_TRUE(ready.has_value()) << "no READY=1; got " << joined(seen);
  EXPECT_NE(ready->find("\nSTATUS="), std::string::npos) << *ready;
  EXPECT_EQ(client->call("version").value("name", ""), "imucald");
  EXPECT_FALSE(std::filesystem::exists(dir.file("configured.sock")))
      << "the daemon bound its configured path although a socket was passed";
  // The first healthy tick pings at once, the next one half the interval (1 s) later.
  for (int ping = 0; ping < 2; ++ping) {
    EXPECT_TRUE(await_notification(manager, "WATCHDOG=1", seen).has_value())
        << "WATCHDOG=1 number " << ping + 1 << " missing; got " << joined(seen);
  }

  // WHEN the service manager stops it
  ::kill(pid, SIGTERM);
  const auto stopping = await_notification(manager, "STOPPING=1", seen);
  int status = 0;
  ::waitpid(pid, &status, 0);
  client.reset();
  // THEN it said so and exited cleanly
  EXPECT_TRUE(stopping.has_value()) << "no STOPPING=1; got " << joined(seen);
  ASSERT_TRUE(WIFEXITED(status)) << "status " << status;
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(daemon_service, a_stalled_worker_stops_the_watchdog_and_a_resumed_one_feeds_it_again) {
  TempDir dir;
  NotifyListener manager(dir.file("notify"));
  const std::string capture = dir.write("rest.csv", resting_capture());
  std::filesystem::create_directory(dir.file("state"));
  const std::string socket_path = dir.file("imucald.sock");
  const std::string config = dir.write("imucald.json", R"({
    "socket": {"path": ")" + socket_path + R"(", "mode": "0660"},
    "state_dir": ")" + dir.file("state") + R"(",
    "rate_hz": 200,
    "devices": [{"name": "sim", "transport": "replay", "path": ")" + capture + R"(",
                 "protocol": "csv", "speed": 1.0, "loop": true}]})");

  // GIVEN the daemon with a 1 s watchdog (pings every 0.5 s while healthy), feeding it
  ::setenv("WATCHDOG_USEC", "1000000", 1);
  ::unsetenv("WATCHDOG_PID");
  std::vector<std::string> args = {IMUCAL_DAEMON, "--config", config};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(::posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0);
  ::unsetenv("WATCHDOG_USEC");
  std::vector<std::string> seen;
  ASSERT_TRUE(await_notification(manager, "READY=1", seen).has_value()) << joined(seen);
  ASSERT_TRUE(await_notification(manager, "WATCHDOG=1", seen).has_value()) << joined(seen);
  const pid_t worker = find_thread(pid, "imucal-worker");
  ASSERT_NE(worker, 0) << "no thread named imucal-worker in imucald";

  // WHEN the worker thread alone is stopped (a tracer interrupts just that thread)
  ASSERT_EQ(::ptrace(PTRACE_SEIZE, worker, nullptr, nullptr), 0) << std::strerror(errno);
  ASSERT_EQ(::ptrace(PTRACE_INTERRUPT, worker, nullptr, nullptr), 0) << std::strerror(errno);
  int stop_status = 0;
  ASSERT_EQ(::waitpid(worker, &stop_status, __WALL), worker);
  ASSERT_TRUE(WIFSTOPPED(stop_status));
  manager.drain();  // pings sent before the stop took effect

  // THEN for six half-intervals no ping arrives, while the daemon still answers requests
  EXPECT_TRUE(answers_version(socket_path)) << "the io thread stalled with the worker";
  const auto stalled_until = std::chrono::steady_clock::now() + 3s;
  int pings_while_stalled = 0;
  while (std::chrono::steady_clock::now() < stalled_until) {
    const auto message = manager.receive(100ms);
    if (message && message->rfind("WATCHDOG=1", 0) == 0) ++pings_while_stalled;
  }
  EXPECT_EQ(pings_while_stalled, 0);
  EXPECT_TRUE(answers_version(socket_path)) << "the io thread stalled with the worker";

  // WHEN the worker runs again THEN the pings resume
  ASSERT_EQ(::ptrace(PTRACE_DETACH, worker, nullptr, nullptr), 0) << std::strerror(errno);
  seen.clear();
  EXPECT_TRUE(await_notification(manager, "WATCHDOG=1", seen).has_value()) << joined(seen);

  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "status " << status;
  EXPECT_EQ(WEXITSTATUS(status), 0);
}
