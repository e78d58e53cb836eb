// The JSON-RPC 2.0 server of docs/contracts.md §4: Unix (and optionally TCP) stream sockets, one JSON object
// per LF-terminated line, per-client reassembly, the request size cap, a bounded output queue
// per client, the client limit, and the `watch`/`unwatch` subscriptions. Every other method is
// passed to the RpcHandler.
//
// Protocol details beyond docs/contracts.md §4:
// - CRLF line ends are accepted; blank lines are ignored.
// - Batches (a JSON array of requests) are supported as JSON-RPC 2.0 describes: one array reply
//   holding the replies to the batch's requests (none for an all-notification batch); an empty
//   array is an invalid request.
// - `params` must be an object when present (else -32602); absent params reach the handler as
//   null.
// - A method the handler answers later (RpcHandler::call_later, e.g. `save`, which waits for the
//   disk) leaves the io thread free for every other client meanwhile; that client's reply (its
//   whole batch's, as one array) is sent when the call completes, and its further requests are
//   read only then. A client that has gone by then is not answered.
// - A client over the limit receives {"jsonrpc":"2.0","id":null,"error":{"code":-32001,...}}
//   and is closed.
//
// Threading: construct, call and destroy on the thread that runs `io` (the io thread); the
// RpcHandler is called on that thread too. stats() may be called from any thread.
// Failure behaviour: set-up (listen_*) throws; nothing a client sends ever throws out of the
// io_context or closes another client's connection.
#pragma once

#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>

#include "api/rpc_handler.hpp"
#include "api/server_options.hpp"
#include "api/server_stats.hpp"
#include "core/asio.hpp"

namespace imucal::api {

class RpcServer {
 public:
  RpcServer(asio::io_context& io, RpcHandler& handler, ServerOptions options = {});
  ~RpcServer();  // close()
  RpcServer(const RpcServer&) = delete;
  RpcServer& operator=(const RpcServer&) = delete;

  // Listens on a Unix stream socket at `path` with permission bits `mode` (e.g. 0660). A stale
  // socket file (nobody accepting) is replaced; a live one, or a path that is not a socket, is
  // an error. Throws std::system_error whose message names the path.
  void listen_unix(const std::filesystem::path& path, unsigned mode);
  // Accepts on an already-listening Unix stream socket (systemd socket activation). The server
  // owns `fd` from now on and never removes its file. Throws std::system_error.
  void adopt_unix_listener(int fd);
  // Listens on TCP at a numeric "ADDRESS:PORT" ("127.0.0.1:7878", "[::1]:7878"). Throws
  // ConfigError naming the text for a bad address or port, std::system_error when the bind fails.
  void listen_tcp(const std::string& host_port);

  // New data of `stream` ("calibration" or "sample") for `device`. Clients watching that stream
  // and device receive {"jsonrpc":"2.0","method":stream,"params":params} at no more than their
  // rate_hz per (stream, device); in between, the latest value replaces any held one and is sent
  // when the client's period has elapsed. The message is serialised at most once per call and
  // shared between clients. Call on the io thread, at any rate.
  void publish(std::string_view stream, std::string_view device, const nlohmann::json& params);
  // The same with params already written as compact JSON text (see filter::to_json_text).
  void publish_text(std::string_view stream, std::string_view device, std::string_view params);

  // The highest rate (Hz) any client watches (stream, device) at; 0 when nobody does. The
  // daemon polls its worker at that rate and builds notifications only for watched streams.
  double watch_rate_hz(std::string_view stream, std::string_view device) const;

  ServerStats stats() const;

  // Stops accepting and closes every connection; removes the Unix socket file if listen_unix
  // created it. Idempotent.
  void close();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace imucal::api
