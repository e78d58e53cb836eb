// A blocking JSON-RPC client on the daemon's Unix socket, for imucalctl: one request at a time,
// notifications (from `watch`) read as they come.
// Failure behaviour: every failure throws ClientError with a one-line message for the user.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace imucal::ctl {

// A failure to print and exit 1 on (no daemon, no access, connection lost, an RPC error).
class ClientError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RpcClient {
 public:
  // Connects to `socket_path`. ENOENT/ECONNREFUSED: "no daemon at PATH (is imucald running?)";
  // EACCES: names the group that owns the socket (or its directory).
  explicit RpcClient(const std::string& socket_path);
  ~RpcClient();
  RpcClient(const RpcClient&) = delete;
  RpcClient& operator=(const RpcClient&) = delete;

  // Sends a request and waits (at most 10 s) for its reply, setting aside notifications that
  // come first (next_message() returns them later). The result, or ClientError with the
  // server's message.
  nlohmann::json call(const std::string& method, const nlohmann::json& params = nullptr);
  // Sends a request without waiting; returns its id. Its reply comes from next_message().
  long send_request(const std::string& method, const nlohmann::json& params = nullptr);
  // The next message from the server (a notification or a reply), waiting at most
  // `timeout_ms` (negative: forever). Empty on timeout or when a signal interrupted the wait.
  std::optional<nlohmann::json> next_message(int timeout_ms);

  int fd() const { return fd_; }

 private:
  std::optional<nlohmann::json> take_buffered_line();

  std::string path_;
  int fd_ = -1;
  long next_id_ = 1;
  std::string input_;
  std::vector<nlohmann::json> set_aside_;
};

// The result of a reply, or ClientError with the error's message (and code).
nlohmann::json result_of(const nlohmann::json& reply);

}  // namespace imucal::ctl
