#include "imucal/client.hpp"

#include <errno.h>
#include <grp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace imucal::client {
namespace {

// A daemon that accepts but does not answer is reported rather than waited for forever.
constexpr std::chrono::seconds kReplyTimeout{10};

std::string error_text(int error) { return std::generic_category().message(error); }

// The group owning the socket, or its directory when the socket itself cannot be looked at.
std::string owning_group(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const std::string dir = std::filesystem::path(path).parent_path().string();
    if (::stat(dir.empty() ? "." : dir.c_str(), &st) != 0) return {};
  }
  if (const group* g = ::getgrgid(st.st_gid)) return g->gr_name;
  return std::to_string(st.st_gid);
}

[[noreturn]] void connect_failed(const std::string& path, int error) {
  if (error == ENOENT || error == ECONNREFUSED)
    throw ClientError("no daemon at " + path + " (is imucald running?)");
  if (error == EACCES || error == EPERM) {
    const std::string group = owning_group(path);
    if (group.empty()) throw ClientError("permission denied on " + path);
    throw ClientError("permission denied on " + path + ": join group '" + group +
                      "' (sudo usermod -aG " + group + " $USER, then log in again)");
  }
  throw ClientError("cannot connect to " + path + ": " + error_text(error));
}

}  // namespace

nlohmann::json result_of(const nlohmann::json& reply) {
  if (const auto error = reply.find("error"); error != reply.end()) {
    std::string message = "error";
    if (error->is_object() && error->contains("message") && (*error)["message"].is_string())
      message = (*error)["message"].get<std::string>();
    throw ClientError(message);
  }
  if (!reply.contains("result")) throw ClientError("malformed reply from the daemon: " + reply.dump());
  return reply["result"];
}

Client::Client(const std::string& socket_path) : path_(socket_path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (socket_path.size() >= sizeof(address.sun_path))
    throw ClientError("socket path too long: " + socket_path);
  std::memcpy(address.sun_path, socket_path.c_str(), socket_path.size() + 1);
  fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw ClientError("socket: " + error_text(errno));
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    connect_failed(socket_path, error);
  }
}

Client::~Client() {
  if (fd_ >= 0) ::close(fd_);
}

long Client::send_request(const std::string& method, const nlohmann::json& params) {
  const long id = next_id_++;
  nlohmann::json request{{"jsonrpc", "2.0"}, {"id", id}, {"method", method}};
  if (!params.is_null()) request["params"] = params;
  const std::string line = request.dump() + "\n";
  std::size_t sent = 0;
  while (sent < line.size()) {
    const ssize_t n = ::send(fd_, line.data() + sent, line.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw ClientError("lost the connection to the daemon at " + path_ + ": " + error_text(errno));
    sent += static_cast<std::size_t>(n);
  }
  return id;
}

nlohmann::json Client::call(const std::string& method, const nlohmann::json& params) {
  const long id = send_request(method, params);
  const auto deadline = std::chrono::steady_clock::now() + kReplyTimeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0)
      throw ClientError("no reply from the daemon at " + path_ + " within " +
                        std::to_string(kReplyTimeout.count()) + " s");
    std::optional<nlohmann::json> message = next_message(static_cast<int>(left.count()));
    if (!message) continue;
    if (message->contains("id") && (*message)["id"] == id) return result_of(*message);
    set_aside_.push_back(std::move(*message));
  }
}

std::optional<nlohmann::json> Client::take_buffered_line() {
  const auto lf = input_.find('\n');
  if (lf == std::string::npos) return std::nullopt;
  const std::string line = input_.substr(0, lf);
  input_.erase(0, lf + 1);
  auto message = nlohmann::json::parse(line, nullptr, false);
  if (message.is_discarded()) throw ClientError("malformed line from the daemon: " + line);
  return message;
}

std::optional<nlohmann::json> Client::next_message(int timeout_ms) {
  if (!set_aside_.empty()) {
    nlohmann::json message = std::move(set_aside_.front());
    set_aside_.erase(set_aside_.begin());
    return message;
  }
  for (;;) {
    if (auto message = take_buffered_line()) return message;
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, timeout_ms);
    if (ready < 0 && errno == EINTR) return std::nullopt;
    if (ready < 0) throw ClientError("poll: " + error_text(errno));
    if (ready == 0) return std::nullopt;
    char buffer[8192];
    const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
    if (n < 0 && errno == EINTR) return std::nullopt;
    if (n < 0) throw ClientError("lost the connection to the daemon at " + path_ + ": " + error_text(errno));
    if (n == 0) throw ClientError("the daemon at " + path_ + " closed the connection");
    input_.append(buffer, static_cast<std::size_t>(n));
  }
}

filter::Calibration Client::calibration(const std::string& device) {
  const nlohmann::json object = call("calibration", {{"device", device}});
  try {
    return filter::calibration_from_json(object);
  } catch (const std::exception& e) {
    throw ClientError(std::string("malformed calibration from the daemon: ") + e.what());
  }
}

nlohmann::json Client::watch(const std::string& device, double rate_hz,
                             const std::vector<std::string>& streams) {
  nlohmann::json params = nlohmann::json::object();
  if (!device.empty()) params["device"] = device;
  if (rate_hz > 0.0) params["rate_hz"] = rate_hz;
  if (!streams.empty()) params["streams"] = streams;
  return call("watch", params);
}

std::optional<Client::Notification> Client::next_notification(int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  std::vector<nlohmann::json> replies;
  std::optional<Notification> found;
  for (;;) {
    int left_ms = timeout_ms;
    if (timeout_ms >= 0) {
      left_ms = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                     deadline - std::chrono::steady_clock::now())
                                     .count());
      if (left_ms < 0) left_ms = 0;
    }
    std::optional<nlohmann::json> message = next_message(left_ms);
    if (!message) break;
    if (message->is_object() && message->contains("method") && (*message)["method"].is_string() &&
        !message->contains("id")) {
      found = Notification{(*message)["method"].get<std::string>(),
                           message->value("params", nlohmann::json())};
      break;
    }
    replies.push_back(std::move(*message));
    if (left_ms == 0) break;
  }
  // replies read on the way are handed out by next_message() first, in order
  set_aside_.insert(set_aside_.begin(), replies.begin(), replies.end());
  return found;
}

}  // namespace imucal::client
