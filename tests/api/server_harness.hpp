// An RpcServer with the fake handler on a Unix socket in a temporary directory, its io_context
// run by a thread of its own. The test thread reaches the server through on_io().
#pragma once

#include <string>
#include <thread>
#include <type_traits>

#include "fake_rpc_handler.hpp"
#include "api/rpc_server.hpp"
#include "core/asio.hpp"
#include "support/run_on_io.hpp"
#include "support/temp_dir.hpp"

namespace imucal::test_support {

class ServerHarness {
 public:
  explicit ServerHarness(api::ServerOptions options = {})
      : server_(io_, handler_, options), socket_path_(dir_.file("imucald.sock")) {
    server_.listen_unix(socket_path_, 0660);
    thread_ = std::thread([this] { io_.run(); });
  }
  ~ServerHarness() {
    on_io([this] { server_.close(); });
    guard_.reset();
    io_.stop();
    thread_.join();
  }
  ServerHarness(const ServerHarness&) = delete;
  ServerHarness& operator=(const ServerHarness&) = delete;

  // Runs `f` on the io thread and waits for its result.
  template <typename F>
  auto on_io(F f) -> std::invoke_result_t<F> {
    return run_on_io(io_, std::move(f));
  }

  void publish(const std::string& stream, const std::string& device, const nlohmann::json& params) {
    on_io([&] { server_.publish(stream, device, params); });
  }

  api::ServerStats stats() const { return server_.stats(); }
  FakeRpcHandler& handler() { return handler_; }
  const std::string& socket_path() const { return socket_path_; }
  const TempDir& dir() const { return dir_; }

 private:
  TempDir dir_;
  asio::io_context io_;
  asio::executor_work_guard<asio::io_context::executor_type> guard_{io_.get_executor()};
  FakeRpcHandler handler_;
  api::RpcServer server_;
  std::string socket_path_;
  std::thread thread_;
};

}  // namespace imucal::test_support
