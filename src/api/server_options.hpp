// Limits and rates of the JSON-RPC server (docs/contracts.md §4). The defaults are the daemon's defaults.
#pragma once

#include <chrono>
#include <cstddef>

namespace imucal::api {

struct ServerOptions {
  // A request line longer than this (bytes, without its LF) gets an error reply and its
  // connection is closed.
  std::size_t max_request_bytes = 64 * 1024;
  // Connections beyond this many get one error line and are closed, unless a connection has
  // been idle (no request, no watch) for idle_yield: the longest idle one is then closed to
  // make room, so that idle connections cannot lock every new client out.
  std::size_t max_clients = 64;
  std::chrono::milliseconds idle_yield{5000};
  // Per client. When full, the oldest queued notification is dropped and counted; replies are
  // never dropped (the server stops reading from a client whose queue is full instead).
  std::size_t max_queued_messages = 256;
  // A client whose output queue stays non-empty this long without any write making progress is
  // disconnected.
  std::chrono::milliseconds stall_timeout{10000};
  // The worker rate (Hz): a `watch` rate_hz above it is clamped to it.
  double max_watch_rate_hz = 200.0;
  // `watch` rate (Hz) when the request names none.
  double default_watch_rate_hz = 10.0;
};

}  // namespace imucal::api
