// The server's counters, shared by the acceptors, connections and dispatcher on the io thread
// and read by stats() from any thread (hence atomics; relaxed order suffices for counters).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "api/server_stats.hpp"

namespace imucal::api {

struct ServerCounters {
  std::atomic<std::size_t> clients{0};
  std::atomic<std::uint64_t> connections{0};
  std::atomic<std::uint64_t> requests{0};
  std::atomic<std::uint64_t> errors{0};
  std::atomic<std::uint64_t> notifications_sent{0};
  std::atomic<std::uint64_t> notifications_dropped{0};
  std::atomic<std::uint64_t> disconnected_oversize{0};
  std::atomic<std::uint64_t> disconnected_stalled{0};
  std::atomic<std::uint64_t> refused_full{0};
  std::atomic<std::uint64_t> closed_idle{0};

  ServerStats snapshot() const {
    constexpr auto r = std::memory_order_relaxed;
    return ServerStats{clients.load(r),
                       connections.load(r),
                       requests.load(r),
                       errors.load(r),
                       notifications_sent.load(r),
                       notifications_dropped.load(r),
                       disconnected_oversize.load(r),
                       disconnected_stalled.load(r),
                       refused_full.load(r),
                       closed_idle.load(r)};
  }
};

// Adds one to a counter (relaxed: only the totals matter).
template <typename T>
void count(std::atomic<T>& counter, T n = 1) {
  counter.fetch_add(n, std::memory_order_relaxed);
}

}  // namespace imucal::api
