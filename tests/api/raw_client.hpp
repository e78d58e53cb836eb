// A client on raw POSIX sockets, independent of the server's code: writes bytes as given and
// reads LF-terminated lines with a timeout.
#pragma once

#include <errno.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

namespace imucal::test_support {

class RawClient {
 public:
  // Generous: only reached when something is wrong.
  static constexpr int kTimeoutMs = 5000;

  explicit RawClient(const std::string& path, int receive_buffer_bytes = 0) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error("socket");
    if (receive_buffer_bytes > 0)
      ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof(receive_buffer_bytes));
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0)
      throw std::runtime_error(std::string("connect: ") + std::strerror(errno));
  }
  ~RawClient() { ::close(fd_); }
  RawClient(const RawClient&) = delete;
  RawClient& operator=(const RawClient&) = delete;

  // False when the peer has gone.
  bool send(const std::string& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }

  // The next line without its LF; empty on timeout or end of stream (see closed()).
  std::optional<std::string> read_line(int timeout_ms = kTimeoutMs) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      if (const auto lf = input_.find('\n'); lf != std::string::npos) {
        std::string line = input_.substr(0, lf);
        input_.erase(0, lf + 1);
        return line;
      }
      if (closed_) return std::nullopt;
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                            deadline - std::chrono::steady_clock::now()).count();
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left > 0 ? left : 0)) <= 0) {
        if (left <= 0) return std::nullopt;
        continue;
      }
      char buffer[65536];
      const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
      if (n <= 0) {
        closed_ = true;
        continue;
      }
      input_.append(buffer, static_cast<std::size_t>(n));
    }
  }

  nlohmann::json read_json(int timeout_ms = kTimeoutMs) {
    const auto line = read_line(timeout_ms);
    if (!line) throw std::runtime_error("no line from the server");
    return nlohmann::json::parse(*line);
  }

  // A request and its reply (the next line).
  nlohmann::json call(const std::string& request_line) {
    if (!send(request_line + "\n")) throw std::runtime_error("send failed");
    return read_json();
  }

  // Whether the server closes the connection within the timeout (after any remaining lines).
  bool closed_by_peer(int timeout_ms = kTimeoutMs) {
    while (read_line(timeout_ms)) {
    }
    return closed_;
  }

  int fd() const { return fd_; }

 private:
  int fd_ = -1;
  std::string input_;
  bool closed_ = false;
};

}  // namespace imucal::test_support
