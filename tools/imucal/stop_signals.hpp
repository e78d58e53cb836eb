// SIGTERM, SIGINT and SIGHUP as a file descriptor, so that the long-running subcommands
// (emulate, capture) wait for their next event and for a stop request in one ppoll. The signals
// are blocked while an instance lives and consumed when seen, so they never kill the process
// before it has cleaned up. SIGPIPE is ignored (a reader going away is not fatal).
#pragma once

#include <poll.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>

#include "imucal/core/error.hpp"

namespace imucal::cli {

class StopSignals {
 public:
  enum class Wake { kTimeout, kReadable, kStop };

  StopSignals() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGTERM);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGHUP);
    if (::sigprocmask(SIG_BLOCK, &set_, nullptr) != 0) fail("sigprocmask");
    fd_ = ::signalfd(-1, &set_, SFD_CLOEXEC | SFD_NONBLOCK);
    if (fd_ < 0) fail("signalfd");
    ::signal(SIGPIPE, SIG_IGN);
  }
  ~StopSignals() {
    if (fd_ >= 0) ::close(fd_);
    ::sigprocmask(SIG_UNBLOCK, &set_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  // Sleeps until `deadline` (steady clock), a stop signal, or (when fd >= 0) fd readable or
  // hung up. A stop signal wins over a readable fd.
  Wake wait(std::chrono::steady_clock::time_point deadline, int fd = -1) {
    for (;;) {
      const auto now = std::chrono::steady_clock::now();
      timespec timeout{0, 0};
      if (deadline > now) {
        const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now);
        timeout.tv_sec = static_cast<time_t>(left.count() / 1'000'000'000);
        timeout.tv_nsec = static_cast<long>(left.count() % 1'000'000'000);
      }
      pollfd p[2] = {{fd_, POLLIN, 0}, {fd, POLLIN, 0}};
      const int r = ::ppoll(p, fd >= 0 ? 2 : 1, &timeout, nullptr);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return Wake::kTimeout;
      if ((p[0].revents & POLLIN) != 0) {
        take_pending();
        return Wake::kStop;
      }
      return Wake::kReadable;
    }
  }
  // For a caller's own poll over several descriptors: readable once a stop signal is pending;
  // take_pending() then consumes it.
  int fd() const { return fd_; }
  void take_pending() {
    signalfd_siginfo info{};
    while (::read(fd_, &info, sizeof info) == static_cast<ssize_t>(sizeof info)) {
    }
  }
  // Sleeps until `deadline`; true if a stop signal arrived.
  bool wait_until(std::chrono::steady_clock::time_point deadline) {
    return wait(deadline) == Wake::kStop;
  }

 private:
  [[noreturn]] static void fail(const char* what) {
    throw InputError(std::string(what) + ": " + std::strerror(errno));
  }

  sigset_t set_{};
  int fd_ = -1;
};

}  // namespace imucal::cli
