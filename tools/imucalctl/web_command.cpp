#include "web_command.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string_view>
#include <vector>

#include "imucal/core/error.hpp"
#include "stop_signals.hpp"

namespace imucal::ctl {
namespace {

using Json = nlohmann::json;

constexpr std::size_t kMaxRequestBytes = 8 * 1024;
constexpr std::size_t kMaxConnections = 32;
// An event stream whose browser reads nothing: dropped once this much waits for it.
constexpr std::size_t kMaxPendingBytes = 4 * 1024 * 1024;

// The only files served, with their types: the built view (web/build.mjs).
struct ServedFile {
  std::string_view name;
  std::string_view type;
};
constexpr std::array<ServedFile, 6> kFiles{{
    {"index.html", "text/html; charset=utf-8"},
    {"app.js", "text/javascript; charset=utf-8"},
    {"style.css", "text/css; charset=utf-8"},
    {"uPlot.iife.min.js", "text/javascript; charset=utf-8"},
    {"uPlot.min.css", "text/css; charset=utf-8"},
    {"uPlot.LICENSE", "text/plain; charset=utf-8"},
}};

constexpr std::string_view kSecurityHeaders =
    "X-Content-Type-Options: nosniff\r\n"
    "Content-Security-Policy: default-src 'self'\r\n"
    "Referrer-Policy: no-referrer\r\n";

std::string socket_error_text(int error) { return std::strerror(error); }

bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

std::string find_root(const WebOptions& options) {
  if (options.root) {
    if (!file_exists(*options.root + "/index.html"))
      throw ConfigError("--root: " + *options.root + " holds no index.html (the built view: node web/build.mjs DIR)");
    return *options.root;
  }
  for (const char* candidate : {IMUCAL_WEB_ROOT, IMUCAL_WEB_BUILD_ROOT})
    if (file_exists(std::string(candidate) + "/index.html")) return candidate;
  throw client::ClientError(std::string("the web view's files are not installed (looked in ") + IMUCAL_WEB_ROOT + " and " +
                    IMUCAL_WEB_BUILD_ROOT + "); build them with npm ci in web/ and a fresh CMake configure");
}

sockaddr_in parse_listen(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos) throw ConfigError("--listen: expected HOST:PORT, got '" + text + "'");
  std::string host = text.substr(0, colon);
  const std::string port_text = text.substr(colon + 1);
  if (host == "localhost") host = "127.0.0.1";
  sockaddr_in address{};
  address.sin_family = AF_INET;
  if (::inet_pton(AF_INET, host.c_str(), &address.sin_addr) != 1)
    throw ConfigError("--listen: '" + host + "' is not an IPv4 address or localhost");
  char* end = nullptr;
  const long port = std::strtol(port_text.c_str(), &end, 10);
  if (port_text.empty() || *end != '\0' || port < 0 || port > 65535)
    throw ConfigError("--listen: port must be 0–65535, got '" + port_text + "'");
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  return address;
}

class Listener {
 public:
  explicit Listener(const sockaddr_in& address) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw client::ClientError("socket: " + socket_error_text(errno));
    const int yes = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0 || ::listen(fd_, 16) != 0) {
      const int error = errno;
      ::close(fd_);
      char host[INET_ADDRSTRLEN] = "?";
      ::inet_ntop(AF_INET, &address.sin_addr, host, sizeof host);
      throw client::ClientError(std::string("cannot listen on ") + host + ":" + std::to_string(ntohs(address.sin_port)) +
                        ": " + socket_error_text(error));
    }
  }
  ~Listener() { ::close(fd_); }
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;
  int fd() const { return fd_; }
  std::string url() const {
    sockaddr_in bound{};
    socklen_t size = sizeof bound;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &size);
    char host[INET_ADDRSTRLEN] = "?";
    ::inet_ntop(AF_INET, &bound.sin_addr, host, sizeof host);
    return std::string("http://") + host + ":" + std::to_string(ntohs(bound.sin_port)) + "/";
  }

 private:
  int fd_ = -1;
};

struct Connection {
  explicit Connection(int descriptor) : fd(descriptor) {}
  ~Connection() { ::close(fd); }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  int fd;
  std::string in;
  std::string out;
  bool events = false;       // an event stream: kept open, fed every calibration
  bool close_after = false;  // a plain response: closed once written
  bool closed = false;       // by the browser, or on an error
};

std::string response(int code, std::string_view reason, std::string_view type, const std::string& body) {
  std::string out = "HTTP/1.1 " + std::to_string(code) + " " + std::string(reason) + "\r\n";
  out += "Content-Type: " + std::string(type) + "\r\n";
  out += "Content-Length: " + std::to_string(body.size()) + "\r\n";
  out += "Cache-Control: no-cache\r\nConnection: close\r\n";
  out += kSecurityHeaders;
  return out + "\r\n" + body;
}

std::string sse_event(const Json& calibration) { return "event: calibration\ndata: " + calibration.dump() + "\n\n"; }

class WebServer {
 public:
  explicit WebServer(std::string root) : root_(std::move(root)) {
    for (const ServedFile& f : kFiles) {
      std::ifstream file(root_ + "/" + std::string(f.name), std::ios::binary);
      if (!file) continue;  // answered with 404, like any other name
      std::ostringstream body;
      body << file.rdbuf();
      files_[std::string(f.name)] = response(200, "OK", f.type, body.str());
    }
  }

  void accept_from(int listen_fd) {
    for (;;) {
      const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) return;
      if (connections_.size() >= kMaxConnections) {
        const std::string busy = response(503, "Service Unavailable", "text/plain", "too many connections\n");
        [[maybe_unused]] const ssize_t n = ::send(fd, busy.data(), busy.size(), MSG_NOSIGNAL);
        ::close(fd);
        continue;
      }
      connections_.push_back(std::make_unique<Connection>(fd));
    }
  }

  void publish(const Json& calibration) {
    if (!calibration.is_object() || !calibration.contains("device") || !calibration["device"].is_string()) return;
    latest_[calibration["device"].get<std::string>()] = calibration;
    const std::string event = sse_event(calibration);
    for (auto& c : connections_)
      if (c->events) c->out += event;
  }

  void add_poll_entries(std::vector<pollfd>& fds) const {
    for (const auto& c : connections_) fds.push_back({c->fd, static_cast<short>(POLLIN | (c->out.empty() ? 0 : POLLOUT)), 0});
  }

  // after a poll whose entries from `first` on are this server's, in the order given
  void serve(const std::vector<pollfd>& fds, std::size_t first) {
    for (std::size_t k = 0; k < connections_.size() && first + k < fds.size(); ++k) {
      Connection& c = *connections_[k];
      const short revents = fds[first + k].revents;
      if ((revents & (POLLIN | POLLHUP | POLLERR)) != 0) read_from(c);
      if (!c.out.empty() && (revents & POLLOUT) != 0) write_to(c);
    }
    // the new events of connections that had none pending are written on the next poll
    connections_.erase(std::remove_if(connections_.begin(), connections_.end(),
                                      [](const auto& c) { return dead(*c); }),
                       connections_.end());
  }

 private:
  static bool dead(const Connection& c) {
    return c.closed || (c.close_after && c.out.empty()) || c.out.size() > kMaxPendingBytes;
  }

  void read_from(Connection& c) {
    char buffer[4096];
    const ssize_t n = ::recv(c.fd, buffer, sizeof buffer, 0);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
      c.closed = true;
      return;
    }
    if (n < 0 || c.events || c.close_after) return;  // nothing more is read from a served request
    c.in.append(buffer, static_cast<std::size_t>(n));
    const auto end = c.in.find("\r\n\r\n");
    if (end == std::string::npos) {
      if (c.in.size() > kMaxRequestBytes) answer(c, response(431, "Request Header Fields Too Large", "text/plain", "request too large\n"));
      return;
    }
    route(c, c.in.substr(0, c.in.find("\r\n")));
  }

  void route(Connection& c, const std::string& request_line) {
    std::istringstream words(request_line);
    std::string method, target, version;
    words >> method >> target >> version;
    if (method != "GET") return answer(c, response(405, "Method Not Allowed", "text/plain", "only GET\n"));
    const std::string path = target.substr(0, target.find('?'));
    if (path == "/events") return start_events(c);
    const std::string name = path == "/" ? "index.html" : path.substr(1);
    const auto file = files_.find(name);
    if (file == files_.end()) return answer(c, response(404, "Not Found", "text/plain", "not found\n"));
    answer(c, file->second);
  }

  static void answer(Connection& c, const std::string& text) {
    c.out = text;
    c.close_after = true;
  }

  void start_events(Connection& c) {
    c.events = true;
    c.out = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-cache\r\nConnection: keep-alive\r\n";
    c.out += kSecurityHeaders;
    c.out += "\r\nretry: 1000\n\n";
    for (const auto& [_, calibration] : latest_) c.out += sse_event(calibration);  // where each device stands now
  }

  static void write_to(Connection& c) {
    const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL);
    if (n > 0) c.out.erase(0, static_cast<std::size_t>(n));
    if (n < 0 && errno != EAGAIN && errno != EINTR) c.closed = true;
  }

  std::string root_;
  std::map<std::string, std::string> files_;  // name -> the whole response
  std::map<std::string, Json> latest_;        // device -> its latest calibration
  std::vector<std::unique_ptr<Connection>> connections_;
};

}  // namespace

int run_web(client::Client& client, const WebOptions& options) {
  // a usage error (exit 2) before anything that depends on the installation
  const sockaddr_in address = parse_listen(options.listen);
  const std::string root = find_root(options);
  Json params = Json::object();
  if (options.device) params["device"] = *options.device;
  if (options.rate_hz) params["rate_hz"] = *options.rate_hz;
  params["streams"] = Json{"calibration"};
  client.call("watch", params);

  cli::StopSignals stop;
  WebServer server(root);
  Listener listener(address);
  std::printf("imucalctl web: %s\n", listener.url().c_str());
  std::fflush(stdout);

  for (;;) {
    // every message already read from the daemon first: poll sees only what is still unread
    while (const auto message = client.next_message(0))
      if (message->value("method", "") == "calibration" && message->contains("params")) server.publish((*message)["params"]);
    std::vector<pollfd> fds{{stop.fd(), POLLIN, 0}, {client.fd(), POLLIN, 0}, {listener.fd(), POLLIN, 0}};
    server.add_poll_entries(fds);
    const int ready = ::poll(fds.data(), fds.size(), 1000);
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) throw client::ClientError("poll: " + socket_error_text(errno));
    if ((fds[0].revents & POLLIN) != 0) {
      stop.take_pending();
      return 0;
    }
    if ((fds[2].revents & POLLIN) != 0) server.accept_from(listener.fd());
    server.serve(fds, 3);
  }
}

}  // namespace imucal::ctl
