// imucal's client library: a blocking JSON-RPC client on imucald's Unix socket
// (docs/contracts.md §4), for imucalctl and for the programs users write. One request at a
// time; notifications (from `watch`) are read as they come. Typed results: calibration()
// returns the calibration object as imucal::filter::Calibration.
//
//   imucal::client::Client daemon(imucal::client::kDefaultSocketPath);
//   const auto c = daemon.calibration("imu0");
//   std::printf("scale x %.6f +- %.1e\n", c.matrix(0, 0), c.scale_sigma[0]);
//
// Build with `pkg-config --cflags --libs imucal-client` or CMake's find_package(imucal), target
// imucal::client. Failure behaviour: every failure throws ClientError with a one-line message
// for the user.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "imucal/filter/calibration.hpp"

namespace imucal::client {

inline constexpr const char* kDefaultSocketPath = "/run/imucald/imucald.sock";

// A failure to print and exit 1 on (no daemon, no access, connection lost, an RPC error).
class ClientError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Client {
 public:
  // Connects to `socket_path`. ENOENT/ECONNREFUSED: "no daemon at PATH (is imucald running?)";
  // EACCES: names the group that owns the socket (or its directory).
  explicit Client(const std::string& socket_path = kDefaultSocketPath);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Sends a request and waits (at most 10 s) for its reply, setting aside notifications that
  // come first (next_message() returns them later). The result, or ClientError with the
  // server's message.
  nlohmann::json call(const std::string& method, const nlohmann::json& params = nullptr);
  // Sends a request without waiting; returns its id. Its reply comes from next_message().
  long send_request(const std::string& method, const nlohmann::json& params = nullptr);
  // The next message from the server (a notification or a reply), waiting at most
  // `timeout_ms` (negative: forever). Empty on timeout or when a signal interrupted the wait.
  std::optional<nlohmann::json> next_message(int timeout_ms);

  // One device's calibration object, typed; ClientError for an unknown device.
  filter::Calibration calibration(const std::string& device);
  // Asks for notifications of `streams` ("calibration", "sample"; empty: the daemon's default)
  // of `device` (empty: every device) at up to rate_hz (0: the daemon's default). They then
  // come from next_notification() or next_message().
  nlohmann::json watch(const std::string& device = {}, double rate_hz = 0.0,
                       const std::vector<std::string>& streams = {});

  struct Notification {
    std::string method;     // "calibration" or "sample"
    nlohmann::json params;  // the calibration object, or the sample
  };
  // The next notification, waiting at most `timeout_ms` (negative: forever); replies to
  // send_request() that come meanwhile are kept for next_message(). Empty on timeout.
  std::optional<Notification> next_notification(int timeout_ms);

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

}  // namespace imucal::client
