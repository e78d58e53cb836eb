// The service manager's end of sd_notify(3) for tests: an AF_UNIX datagram socket in a
// directory of its own, its path put in NOTIFY_SOCKET (as systemd does for Type=notify).
#pragma once

#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

namespace imucal::test_support {

class NotifyListener {
 public:
  explicit NotifyListener(const std::string& path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error("socket(AF_UNIX, SOCK_DGRAM) failed");
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (path.size() >= sizeof(addr.sun_path)) throw std::runtime_error("socket path too long");
    std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
      throw std::runtime_error("bind " + path + ": " + std::strerror(errno));
    }
    ::setenv("NOTIFY_SOCKET", path.c_str(), 1);
  }
  ~NotifyListener() {
    ::unsetenv("NOTIFY_SOCKET");
    ::close(fd_);
  }
  NotifyListener(const NotifyListener&) = delete;
  NotifyListener& operator=(const NotifyListener&) = delete;

  // The next datagram, waiting at most `wait` (sd_notify has returned before any check, so the
  // wait only bounds a failing test).
  std::optional<std::string> receive(std::chrono::milliseconds wait = std::chrono::seconds(5)) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(wait.count())) <= 0) return std::nullopt;
    return take(0);
  }
  // The next datagram if one is queued now.
  std::optional<std::string> take_queued() { return take(MSG_DONTWAIT); }
  // Number of datagrams queued now (all taken).
  int drain() {
    int n = 0;
    while (take_queued()) ++n;
    return n;
  }

 private:
  std::optional<std::string> take(int flags) {
    std::array<char, 4096> buffer{};
    const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), flags);
    if (n < 0) return std::nullopt;
    return std::string(buffer.data(), static_cast<std::size_t>(n));
  }

  int fd_ = -1;
};

}  // namespace imucal::test_support
