// The set of open connections, so that the server can stop them all and reach the watching
// ones. As in the Boost.Asio HTTP server example.
// Threading: io thread only.
#pragma once

#include <memory>
#include <set>

#include "rpc_connection.hpp"
#include "server_counters.hpp"

namespace imucal::api {

class ConnectionManager {
 public:
  explicit ConnectionManager(ServerCounters& counters) : counters_(counters) {}

  void start(const std::shared_ptr<RpcConnection>& connection);
  void stop(const std::shared_ptr<RpcConnection>& connection);
  void stop_all();
  // The connection idle longest, if one has been idle (RpcConnection::idle_since) since `since`.
  std::shared_ptr<RpcConnection> longest_idle(RpcConnection::Clock::time_point since) const;
  std::size_t size() const { return connections_.size(); }
  const std::set<std::shared_ptr<RpcConnection>>& connections() const { return connections_; }

 private:
  ServerCounters& counters_;
  std::set<std::shared_ptr<RpcConnection>> connections_;
};

}  // namespace imucal::api
