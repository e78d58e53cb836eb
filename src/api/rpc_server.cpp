#include "api/rpc_server.hpp"

#include <sys/stat.h>
#include <sys/un.h>

#include <algorithm>
#include <cerrno>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <system_error>
#include <vector>

#include "connection_manager.hpp"
#include "core/rate_limited_log.hpp"
#include "listener.hpp"
#include "request_dispatcher.hpp"
#include "rpc_connection.hpp"
#include "server_counters.hpp"
#include "tcp_address.hpp"
#include "unix_socket_file.hpp"

namespace imucal::api {
namespace {

using ErrorCode = boost::system::error_code;

[[noreturn]] void fail(const ErrorCode& ec, const std::string& what) {
  throw std::system_error(std::error_code(ec.value(), std::generic_category()), what);
}

}  // namespace

class RpcServer::Impl {
 public:
  Impl(asio::io_context& io, RpcHandler& handler, ServerOptions options)
      : io_(io),
        options_(options),
        dispatcher_(handler, options_, counters_),
        manager_(counters_),
        context_{options_, dispatcher_, counters_, manager_} {}

  void listen_unix(const std::filesystem::path& path, unsigned mode) {
    clear_stale_unix_socket(path);
    const std::string name = path.string();
    if (name.size() >= sizeof(sockaddr_un::sun_path))
      throw std::system_error(ENAMETOOLONG, std::generic_category(), name + ": socket path");
    asio::local::stream_protocol::acceptor acceptor(io_);
    ErrorCode ec;
    const asio::local::stream_protocol::endpoint endpoint(name);
    if (acceptor.open(endpoint.protocol(), ec)) fail(ec, name + ": socket");
    if (acceptor.bind(endpoint, ec)) fail(ec, name + ": bind");
    // Nobody can connect before listen(), so the mode is in place before the first client.
    if (::chmod(name.c_str(), static_cast<mode_t>(mode)) != 0) {
      const int error = errno;
      std::error_code ignored;
      std::filesystem::remove(path, ignored);
      throw std::system_error(error, std::generic_category(), name + ": chmod");
    }
    if (acceptor.listen(asio::socket_base::max_listen_connections, ec)) {
      std::error_code ignored;
      std::filesystem::remove(path, ignored);
      fail(ec, name + ": listen");
    }
    struct stat bound {};
    if (::lstat(name.c_str(), &bound) == 0) created_sockets_.push_back({path, bound.st_dev, bound.st_ino});
    add_listener<asio::local::stream_protocol>(std::move(acceptor), name);
  }

  void adopt_unix_listener(int fd) {
    asio::local::stream_protocol::acceptor acceptor(io_);
    ErrorCode ec;
    if (acceptor.assign(asio::local::stream_protocol(), fd, ec))
      fail(ec, "socket-activated listener fd " + std::to_string(fd));
    add_listener<asio::local::stream_protocol>(std::move(acceptor),
                                               "fd " + std::to_string(fd));
  }

  void listen_tcp(const std::string& host_port) {
    const asio::ip::tcp::endpoint endpoint = parse_tcp_address(host_port);
    asio::ip::tcp::acceptor acceptor(io_);
    ErrorCode ec;
    if (acceptor.open(endpoint.protocol(), ec)) fail(ec, host_port + ": socket");
    acceptor.set_option(asio::socket_base::reuse_address(true), ec);
    if (acceptor.bind(endpoint, ec)) fail(ec, host_port + ": bind");
    if (acceptor.listen(asio::socket_base::max_listen_connections, ec))
      fail(ec, host_port + ": listen");
    add_listener<asio::ip::tcp>(std::move(acceptor), host_port);
  }

  // write_params(line) appends the params' JSON text; called once, only when someone watches.
  template <typename WriteParams>
  void publish(std::string_view stream, std::string_view device, const WriteParams& write_params) {
    SharedBytes bytes;
    const auto now = RpcConnection::Clock::now();
    for (const auto& connection : manager_.connections()) {
      if (!connection->wants(stream, device)) continue;
      // Serialised once and spliced as text (wrapping params in another json object would
      // copy it first).
      if (!bytes) {
        std::string line = "{\"jsonrpc\":\"2.0\",\"method\":";
        line += nlohmann::json(stream).dump();
        line += ",\"params\":";
        write_params(line);
        line += "}\n";
        bytes = std::make_shared<const std::string>(std::move(line));
      }
      connection->offer(stream, device, bytes, now);
    }
  }

  double watch_rate_hz(std::string_view stream, std::string_view device) const {
    double rate = 0.0;
    for (const auto& connection : manager_.connections())
      rate = std::max(rate, connection->watch_rate_hz(stream, device));
    return rate;
  }

  ServerStats stats() const { return counters_.snapshot(); }

  void close() {
    for (const auto& listener : listeners_) listener->close();
    listeners_.clear();
    manager_.stop_all();
    // only the socket this server bound: the path may since be another server's
    for (const auto& created : created_sockets_) {
      struct stat now {};
      if (::lstat(created.path.c_str(), &now) != 0 || !S_ISSOCK(now.st_mode) || now.st_dev != created.device ||
          now.st_ino != created.inode)
        continue;
      std::error_code ignored;
      std::filesystem::remove(created.path, ignored);
    }
    created_sockets_.clear();
  }

 private:
  template <typename Protocol>
  void add_listener(typename Protocol::acceptor acceptor, const std::string& name) {
    auto listener = std::make_shared<BasicListener<Protocol>>(
        std::move(acceptor), name,
        [this](asio::generic::stream_protocol::socket socket) { on_accept(std::move(socket)); });
    listeners_.push_back(listener);
    listener->start();
    spdlog::info("api: listening on {}", name);
  }

  void on_accept(asio::generic::stream_protocol::socket socket) {
    count(counters_.connections);
    if (manager_.size() >= options_.max_clients) {
      const auto idle = manager_.longest_idle(RpcConnection::Clock::now() - options_.idle_yield);
      if (!idle) {
        refuse(socket);
        return;
      }
      count(counters_.closed_idle);
      idle_log_.info("api: closing the longest idle client to make room for a new one");
      manager_.stop(idle);
    }
    manager_.start(std::make_shared<RpcConnection>(std::move(socket), context_));
  }

  // One error line on a fresh socket (its send buffer is empty, so this does not block), then
  // the close.
  void refuse(asio::generic::stream_protocol::socket& socket) {
    count(counters_.refused_full);
    count(counters_.errors);
    // a flood of connections must not flood the log: the first, then one line per 30 s
    refusal_log_.warn("api: refusing a client: " + std::to_string(manager_.size()) + " clients connected");
    const std::string line = to_line(error_reply(
        nullptr, rpc_code::kServerError,
        "too many clients (" + std::to_string(options_.max_clients) + " connected)"));
    ErrorCode ignored;
    socket.non_blocking(true, ignored);
    socket.write_some(asio::buffer(line), ignored);
    socket.shutdown(asio::socket_base::shutdown_both, ignored);
    socket.close(ignored);
  }

  asio::io_context& io_;
  ServerOptions options_;
  ServerCounters counters_;
  RequestDispatcher dispatcher_;
  ConnectionManager manager_;
  ServerContext context_;
  std::vector<std::shared_ptr<Listener>> listeners_;
  struct CreatedSocket {  // a Unix socket this server bound, by path and inode
    std::filesystem::path path;
    dev_t device;
    ino_t inode;
  };
  std::vector<CreatedSocket> created_sockets_;
  RateLimitedLog refusal_log_;
  RateLimitedLog idle_log_;
};

RpcServer::RpcServer(asio::io_context& io, RpcHandler& handler, ServerOptions options)
    : impl_(std::make_unique<Impl>(io, handler, options)) {}

RpcServer::~RpcServer() { impl_->close(); }

void RpcServer::listen_unix(const std::filesystem::path& path, unsigned mode) {
  impl_->listen_unix(path, mode);
}
void RpcServer::adopt_unix_listener(int fd) { impl_->adopt_unix_listener(fd); }
void RpcServer::listen_tcp(const std::string& host_port) { impl_->listen_tcp(host_port); }
void RpcServer::publish(std::string_view stream, std::string_view device,
                        const nlohmann::json& params) {
  impl_->publish(stream, device, [&](std::string& line) {
    line += params.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  });
}
void RpcServer::publish_text(std::string_view stream, std::string_view device,
                             std::string_view params) {
  impl_->publish(stream, device, [&](std::string& line) { line += params; });
}
double RpcServer::watch_rate_hz(std::string_view stream, std::string_view device) const {
  return impl_->watch_rate_hz(stream, device);
}
ServerStats RpcServer::stats() const { return impl_->stats(); }
void RpcServer::close() { impl_->close(); }

}  // namespace imucal::api
