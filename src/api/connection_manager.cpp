#include "connection_manager.hpp"

namespace imucal::api {

void ConnectionManager::start(const std::shared_ptr<RpcConnection>& connection) {
  connections_.insert(connection);
  counters_.clients.store(connections_.size(), std::memory_order_relaxed);
  connection->start();
}

void ConnectionManager::stop(const std::shared_ptr<RpcConnection>& connection) {
  connections_.erase(connection);
  counters_.clients.store(connections_.size(), std::memory_order_relaxed);
  connection->stop();
}

std::shared_ptr<RpcConnection> ConnectionManager::longest_idle(RpcConnection::Clock::time_point since) const {
  std::shared_ptr<RpcConnection> found;
  for (const auto& connection : connections_)
    if (connection->idle_since(since) && (!found || connection->last_request() < found->last_request()))
      found = connection;
  return found;
}

void ConnectionManager::stop_all() {
  for (const auto& connection : connections_) connection->stop();
  connections_.clear();
  counters_.clients.store(0, std::memory_order_relaxed);
}

}  // namespace imucal::api
