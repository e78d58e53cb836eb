// Counters of the JSON-RPC server, as `status` reports them. All counts since the server was
// constructed.
#pragma once

#include <cstddef>
#include <cstdint>

namespace imucal::api {

struct ServerStats {
  std::size_t clients = 0;                   // connections open now
  std::uint64_t connections = 0;             // connections accepted (including refused ones)
  std::uint64_t requests = 0;                // request and notification objects received
  std::uint64_t errors = 0;                  // error replies sent (or due, for notifications)
  std::uint64_t notifications_sent = 0;      // watch notifications queued for a client
  std::uint64_t notifications_dropped = 0;   // dropped because a client's queue was full
  std::uint64_t disconnected_oversize = 0;   // closed for a request line over the limit
  std::uint64_t disconnected_stalled = 0;    // closed for not reading within stall_timeout
  std::uint64_t refused_full = 0;            // refused because max_clients were connected
  std::uint64_t closed_idle = 0;             // closed to make room for a new client (idle_yield)
};

}  // namespace imucal::api
